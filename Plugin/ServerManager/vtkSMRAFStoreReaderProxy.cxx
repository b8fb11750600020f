#include "vtkSMRAFStoreReaderProxy.h"

#include "vtkCommand.h"
#include "vtkObjectFactory.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMProxyManager.h"
#include "vtkSMSessionProxyManager.h"

#include <cstring>
#include <sstream>

vtkStandardNewMacro(vtkSMRAFStoreReaderProxy);

namespace
{
std::string baseName(const std::string& path)
{
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string dirName(const std::string& path)
{
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}
}

vtkSMRAFStoreReaderProxy::vtkSMRAFStoreReaderProxy() = default;

vtkSMRAFStoreReaderProxy::~vtkSMRAFStoreReaderProxy()
{
  if (this->Watched && this->Observer)
  {
    this->Watched->RemoveObserver(this->Observer);
  }
}

std::string vtkSMRAFStoreReaderProxy::StoreName(const std::string& fileName)
{
  const std::string file = baseName(fileName);
  const std::string dir = baseName(dirName(fileName));
  if (file == "raf.json" && !dir.empty())
  {
    return dir;
  }
  if (file == "meta.json" && !dir.empty())
  {
    const std::string store = baseName(dirName(dirName(fileName)));
    return store.empty() ? dir : store + "/" + dir;
  }
  return file;
}

void vtkSMRAFStoreReaderProxy::SetPropertyModifiedFlag(const char* name, int flag)
{
  // FileName is set before the proxy is registered (File > Open, OpenDataFile, a state file):
  // the time to start watching the registration.
  this->Watch();
  this->Superclass::SetPropertyModifiedFlag(name, flag);
}

void vtkSMRAFStoreReaderProxy::Watch()
{
  vtkSMSessionProxyManager* pxm = this->GetSession() ? this->GetSessionProxyManager() : nullptr;
  if (!pxm || this->Watched == pxm)
  {
    return;
  }
  if (this->Watched && this->Observer)
  {
    this->Watched->RemoveObserver(this->Observer);
  }
  this->Watched = pxm;
  this->Observer =
    pxm->AddObserver(vtkCommand::RegisterEvent, this, &vtkSMRAFStoreReaderProxy::Registered);
}

void vtkSMRAFStoreReaderProxy::Registered(vtkObject*, unsigned long, void* callData)
{
  auto* info = static_cast<vtkSMProxyManager::RegisteredProxyInformation*>(callData);
  if (this->Renaming || !info || info->Proxy != this ||
    info->Type != vtkSMProxyManager::RegisteredProxyInformation::PROXY || !info->GroupName ||
    std::strcmp(info->GroupName, "sources") != 0 || !info->ProxyName || !this->Watched)
  {
    return;
  }
  const char* fileName = this->GetProperty("FileName")
    ? vtkSMPropertyHelper(this, "FileName").GetAsString()
    : nullptr;
  if (!fileName || !*fileName)
  {
    return;
  }
  const std::string given = info->ProxyName;
  const std::string wanted = StoreName(fileName);
  // The names ParaView gives by itself: the file's (File > Open) or the proxy's type and a
  // number (pvpython's OpenDataFile without a registration name).
  bool automatic = given == baseName(fileName);
  const std::string type = this->GetXMLName() ? this->GetXMLName() : "";
  if (!type.empty() && given.size() > type.size() && given.compare(0, type.size(), type) == 0)
  {
    automatic = given.find_first_not_of("0123456789", type.size()) == std::string::npos;
  }
  if (!automatic || wanted.empty() || wanted == given)
  {
    return; // a name of the user's (or a state's) own: kept
  }
  std::string name = wanted;
  for (int n = 2; this->Watched->GetProxy("sources", name.c_str()); ++n)
  {
    std::ostringstream s;
    s << wanted << " (" << n << ")";
    name = s.str();
  }
  this->Renaming = true;
  vtkSMSessionProxyManager* pxm = this->Watched;
  pxm->RegisterProxy("sources", name.c_str(), this);
  pxm->UnRegisterProxy("sources", given.c_str(), this);
  this->Renaming = false;
}

void vtkSMRAFStoreReaderProxy::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Watched: " << this->Watched.GetPointer() << "\n";
}
