/**
 * A few worker threads for the independent pieces of one array (its PNG planes): zlib and the
 * quantisation loops are the slow part of writing and reading compact entries, and planes are
 * independent, as in the Python package's pool_map.
 */
#ifndef rafWorkers_h
#define rafWorkers_h

#include <cstddef>
#include <functional>

namespace raf
{
/// Calls body(i) for i in [0, count) on up to min(4, cores) threads. The first exception thrown
/// by any call is rethrown here once every thread has stopped.
/// Within a scope of WorkersOnThisThreadOnly on the calling thread, all on that thread.
void forEachIndex(std::size_t count, const std::function<void(std::size_t)>& body);

/// While it lives, forEachIndex called from this thread runs every piece on this thread. For
/// writers that run behind a simulation (the in-situ adaptor's writer thread): the cores are
/// the simulation's, and a writer that starts more threads competes with its ranks for them.
class WorkersOnThisThreadOnly
{
public:
  WorkersOnThisThreadOnly();
  ~WorkersOnThisThreadOnly();
  WorkersOnThisThreadOnly(const WorkersOnThisThreadOnly&) = delete;
  WorkersOnThisThreadOnly& operator=(const WorkersOnThisThreadOnly&) = delete;

private:
  bool Before;
};
}

#endif
