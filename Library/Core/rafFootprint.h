// The screen footprint of a box: the pixels whose rays can meet it. A block renders and sends
// only these; every other pixel of its IAF is the identity (F = 0, T = 1).
#ifndef rafFootprint_h
#define rafFootprint_h

#include "rafBox.h"
#include "rafCamera.h"

namespace raf
{
/// Pixels [x0, x1) x [y0, y1), y = 0 the top row. Empty when x0 >= x1 or y0 >= y1.
struct PixelRect
{
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  long long pixels() const { return empty() ? 0 : static_cast<long long>(x1 - x0) * (y1 - y0); }
};

/// A conservative footprint (the projected corners' bounding rectangle, widened by one pixel
/// for rounding; the whole image when the box reaches behind a perspective eye).
PixelRect footprint(const RayCamera& camera, const Box& box);
}

#endif
