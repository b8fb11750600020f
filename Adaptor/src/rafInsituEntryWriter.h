// Rank 0's store writes off the simulation's critical path. The native path hands each entry
// to a writer thread through a bounded queue and returns to the simulation; the thread appends
// the entries in order, each atomically (raf::appendEntry: temporary name, then rename), so the
// store on disk is valid at every moment and lags the simulation by at most the queue. A full
// queue makes the caller wait (memory stays bounded); finish() drains it before finalize
// reports; a failed write is reported at the next step or at finalize, naming its step.
#ifndef rafInsituEntryWriter_h
#define rafInsituEntryWriter_h

#include "rafStoreTypes.h"
#include "rafStoreWriter.h"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

namespace raf
{
namespace insitu
{
class EntryWriter
{
public:
  /// One entry to append to `store`.
  struct Job
  {
    std::string store;
    EntryData entry;
    Encoding encoding;
  };

  /// What the thread did since the last collect().
  struct Done
  {
    double bytes = 0.0;  ///< on disk, of the entries written
    int entries = 0;      ///< written
    double seconds = 0.0; ///< spent writing (off the critical path)
    double cpuSeconds = 0.0; ///< the writer thread's CPU time for them (taken from the cores the
                             ///< simulation shares, when it has no idle one)
    std::string error;    ///< the first failure ("" when none)
  };

  explicit EntryWriter(std::size_t capacity);
  ~EntryWriter();
  EntryWriter(const EntryWriter&) = delete;
  EntryWriter& operator=(const EntryWriter&) = delete;

  /// Queues `job` (waits while the queue is full).
  void push(Job&& job);

  /// Waits until every queued entry is written and stops the thread.
  void finish();

  /// Moves out what was done since the last call.
  Done collect();

private:
  void run();

  std::size_t Capacity;
  std::mutex Lock;
  std::condition_variable Changed;
  std::deque<Job> Queue;
  bool Busy = false;
  bool Stop = false;
  Done Finished;
  std::thread Thread;
};
}
}

#endif
