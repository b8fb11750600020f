#include "rafScalarRange.h"

#include <cmath>
#include <cstdint>

namespace raf
{
namespace
{
template <typename T>
void widen(const T* v, std::int64_t n, double& lo, double& hi)
{
  for (std::int64_t i = 0; i < n; ++i)
  {
    const double x = static_cast<double>(v[i]);
    if (std::isfinite(x))
    {
      lo = x < lo ? x : lo;
      hi = x > hi ? x : hi;
    }
  }
}
}

void widenFiniteRange(ScalarType type, const void* values, std::int64_t count, double& lo, double& hi)
{
  switch (type)
  {
    case ScalarType::Int8:
      return widen(static_cast<const std::int8_t*>(values), count, lo, hi);
    case ScalarType::UInt8:
      return widen(static_cast<const std::uint8_t*>(values), count, lo, hi);
    case ScalarType::Int16:
      return widen(static_cast<const std::int16_t*>(values), count, lo, hi);
    case ScalarType::UInt16:
      return widen(static_cast<const std::uint16_t*>(values), count, lo, hi);
    case ScalarType::Int32:
      return widen(static_cast<const std::int32_t*>(values), count, lo, hi);
    case ScalarType::UInt32:
      return widen(static_cast<const std::uint32_t*>(values), count, lo, hi);
    case ScalarType::Int64:
      return widen(static_cast<const std::int64_t*>(values), count, lo, hi);
    case ScalarType::UInt64:
      return widen(static_cast<const std::uint64_t*>(values), count, lo, hi);
    case ScalarType::Float32:
      return widen(static_cast<const float*>(values), count, lo, hi);
    case ScalarType::Float64:
      return widen(static_cast<const double*>(values), count, lo, hi);
  }
}
}
