/**
 * @class   vtkSMRAFStoreReaderProxy
 * @brief   proxy of the RAF store reader that names its pipeline source after the store
 *
 * ParaView names a reader after the file it opened, so every store would show as "raf.json"
 * (and every entry as "meta.json") in the pipeline browser. ParaView 5.11 has no reader hint
 * for the name, so this proxy watches its own registration: registered in the sources group
 * under a name ParaView chose by itself (the file's name, or pvpython's "RAFStoreReader1"), it
 * takes the store directory's name instead ("<store>" for raf.json,
 * "<store>/<entry>" for an entry's meta.json), made unique among the sources, exactly as a
 * rename in the pipeline browser does (register under the new name, then unregister the old).
 * A source registered under any other name (a user's choice, a saved state) keeps it.
 */
#ifndef vtkSMRAFStoreReaderProxy_h
#define vtkSMRAFStoreReaderProxy_h

#include "RAFServerManagerModule.h"
#include "vtkSMSourceProxy.h"
#include "vtkWeakPointer.h"

#include <string>

class vtkSMSessionProxyManager;

class RAFSERVERMANAGER_EXPORT vtkSMRAFStoreReaderProxy : public vtkSMSourceProxy
{
public:
  static vtkSMRAFStoreReaderProxy* New();
  vtkTypeMacro(vtkSMRAFStoreReaderProxy, vtkSMSourceProxy);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  void SetPropertyModifiedFlag(const char* name, int flag) override;

  /// The name a store or entry file stands for: the store directory for raf.json, store and
  /// entry directories for meta.json, else the file's own name ("" for an empty path).
  static std::string StoreName(const std::string& fileName);

protected:
  vtkSMRAFStoreReaderProxy();
  ~vtkSMRAFStoreReaderProxy() override;

private:
  vtkSMRAFStoreReaderProxy(const vtkSMRAFStoreReaderProxy&) = delete;
  void operator=(const vtkSMRAFStoreReaderProxy&) = delete;

  void Watch();
  void Registered(vtkObject*, unsigned long, void* callData);

  vtkWeakPointer<vtkSMSessionProxyManager> Watched;
  unsigned long Observer = 0;
  bool Renaming = false;
};

#endif
