// Finite value range of a scalar array (docs/conventions.md item 1).
#ifndef rafScalarRange_h
#define rafScalarRange_h

#include "rafRenderer.h"

#include <cstdint>

namespace raf
{
/// Widens [lo, hi] by the finite values of `count` scalars of type `type`. NaN and +-inf are
/// skipped. Start with lo = +inf, hi = -inf; lo > hi afterwards means no finite value was seen.
void widenFiniteRange(ScalarType type, const void* values, std::int64_t count, double& lo, double& hi);
}

#endif
