// From one view's image, distributed over the ranks as compositing left it, to a store entry,
// for both paths: the rows gathered to rank 0 (one MPI_Gatherv per channel, no data-object
// serialisation), the one "result -> store entry" step (raf::entryMetaOf of the image's
// fields, rafOutputFields.h), and rank 0's writer thread (rafInsituEntryWriter.h), which
// appends the entry off the simulation's critical path.
#ifndef rafInsituDelivery_h
#define rafInsituDelivery_h

#include "rafInsituInternal.h"

#include "rafOutputFields.h"

#include <memory>

namespace raf
{
namespace insitu
{
class EntryWriter;

/// Collective over the adaptor's ranks. Made by the C API, handed to the path in its Context.
class EntryDelivery : public Delivery
{
public:
  explicit EntryDelivery(const Context& context);
  ~EntryDelivery() override;

  void deliver(std::int64_t step, double time, int view, const PreparedBlock& p,
    const ViewImage& image, const char* path, double generateSeconds, Figures& f, bool& writing,
    std::string& localError, int& localCode) override;

  /// What the writer thread finished since the last call (rank 0); a failed write is returned
  /// in `localError` (code RAF_INSITU_ERROR_WRITE).
  Figures collect(std::string& localError, int& localCode);

  /// Waits for every queued entry and stops the writer thread; then as collect().
  Figures finish(std::string& localError, int& localCode);

private:
  Context Ctx;
  std::unique_ptr<EntryWriter> Writer; ///< rank 0
};
}
}

#endif
