/**
 * The exception of the RAF store library (docs/format.md).
 *
 * A store that does not validate (a bad raf.json or meta.json, a missing or damaged payload, a
 * file system failure) raises raf::StoreError, a std::runtime_error whose message names the file
 * and, once known, the entry ("STORE/t000000_v000/meta.json (entry time step 0, view 0): ..."),
 * so that a caller can show it to a person unchanged. Bad arguments given to the writer (arrays
 * of the wrong size, NaN, bad metadata) raise std::invalid_argument instead: those are the
 * caller's mistakes, not the store's.
 */
#ifndef rafStoreError_h
#define rafStoreError_h

#include <stdexcept>
#include <string>

namespace raf
{
class StoreError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Throws StoreError(message).
[[noreturn]] inline void storeFail(const std::string& message)
{
  throw StoreError(message);
}
}

#endif
