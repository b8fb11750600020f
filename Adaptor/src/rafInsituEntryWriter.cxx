#include "rafInsituEntryWriter.h"

#include "rafInsituInternal.h"
#include "rafWorkers.h"

#include <chrono>
#include <ctime>

namespace raf
{
namespace insitu
{
namespace
{
double threadCpuSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}

EntryWriter::EntryWriter(std::size_t capacity)
  : Capacity(capacity < 1 ? 1 : capacity)
{
  this->Thread = std::thread([this]() { this->run(); });
}

EntryWriter::~EntryWriter()
{
  this->finish();
}

void EntryWriter::push(Job&& job)
{
  std::unique_lock<std::mutex> lock(this->Lock);
  this->Changed.wait(lock, [this]() { return this->Queue.size() < this->Capacity; });
  this->Queue.push_back(std::move(job));
  this->Changed.notify_all();
}

void EntryWriter::finish()
{
  {
    std::unique_lock<std::mutex> lock(this->Lock);
    this->Changed.wait(lock, [this]() { return this->Queue.empty() && !this->Busy; });
    this->Stop = true;
    this->Changed.notify_all();
  }
  if (this->Thread.joinable())
  {
    this->Thread.join();
  }
}

EntryWriter::Done EntryWriter::collect()
{
  std::lock_guard<std::mutex> lock(this->Lock);
  Done d = std::move(this->Finished);
  this->Finished = Done();
  return d;
}

void EntryWriter::run()
{
  // The encoders' planes one after the other on this thread: it writes behind the simulation,
  // whose ranks own the cores (a second encoder thread on rank 0 competes with them for a core,
  // and every rank then waits for rank 0 in the next collective).
  const WorkersOnThisThreadOnly serial;
  for (;;)
  {
    Job job;
    {
      std::unique_lock<std::mutex> lock(this->Lock);
      this->Changed.wait(lock, [this]() { return this->Stop || !this->Queue.empty(); });
      if (this->Queue.empty())
      {
        return; // stopped, nothing left
      }
      job = std::move(this->Queue.front());
      this->Queue.pop_front();
      this->Busy = true;
      this->Changed.notify_all(); // room in the queue
    }
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = threadCpuSeconds();
    double bytes = 0.0;
    std::string error;
    try
    {
      const std::string dir = appendEntry(job.store, job.entry, job.encoding);
      bytes = directoryBytes(dir);
    }
    catch (const std::exception& e)
    {
      error = "rank 0 could not write view " + std::to_string(job.entry.view) + " of step " +
        std::to_string(job.entry.timeStep) + " to " + job.store + ": " + e.what();
    }
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(this->Lock);
    this->Finished.seconds += seconds;
    this->Finished.cpuSeconds += threadCpuSeconds() - cpu0;
    if (error.empty())
    {
      this->Finished.bytes += bytes;
      this->Finished.entries += 1;
    }
    else if (this->Finished.error.empty())
    {
      this->Finished.error = error;
    }
    this->Busy = false;
    this->Changed.notify_all();
  }
}
}
}
