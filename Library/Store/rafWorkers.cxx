#include "rafWorkers.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace raf
{
namespace
{
thread_local bool OnThisThreadOnly = false;
}

WorkersOnThisThreadOnly::WorkersOnThisThreadOnly()
  : Before(OnThisThreadOnly)
{
  OnThisThreadOnly = true;
}

WorkersOnThisThreadOnly::~WorkersOnThisThreadOnly()
{
  OnThisThreadOnly = this->Before;
}

void forEachIndex(std::size_t count, const std::function<void(std::size_t)>& body)
{
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers =
    OnThisThreadOnly ? 1 : std::min<std::size_t>({ count, cores, 4 });
  if (workers < 2)
  {
    for (std::size_t i = 0; i < count; ++i)
    {
      body(i);
    }
    return;
  }
  std::atomic<std::size_t> next{ 0 };
  std::atomic<bool> failed{ false };
  std::exception_ptr error;
  std::mutex lock;
  auto work = [&]()
  {
    for (std::size_t i = next++; i < count && !failed; i = next++)
    {
      try
      {
        body(i);
      }
      catch (...)
      {
        std::lock_guard<std::mutex> guard(lock);
        if (!error)
        {
          error = std::current_exception();
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < workers; ++t)
  {
    try
    {
      threads.emplace_back(work);
    }
    catch (const std::system_error&)
    {
      break; // no more threads: the ones there are (and this one) do all the work
    }
  }
  work();
  for (auto& t : threads)
  {
    t.join();
  }
  if (error)
  {
    std::rethrow_exception(error);
  }
}
}
