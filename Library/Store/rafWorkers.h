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
void forEachIndex(std::size_t count, const std::function<void(std::size_t)>& body);
}

#endif
