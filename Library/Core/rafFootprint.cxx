#include "rafFootprint.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace raf
{
PixelRect footprint(const RayCamera& camera, const Box& box)
{
  const int W = camera.width(), H = camera.height();
  const PixelRect whole{ 0, W, 0, H };
  const CameraSpec& spec = camera.spec();
  const Vec3& f = camera.forward();
  const Vec3 r = normalize(cross(f, spec.viewUp));
  const Vec3 u = cross(r, f);
  const double aspect = static_cast<double>(W) / H;
  const double h = spec.parallelProjection ? spec.parallelScale
                                           : std::tan(spec.viewAngle * 3.14159265358979323846 / 360.0);
  double sxMin = std::numeric_limits<double>::infinity(), sxMax = -sxMin;
  double syMin = sxMin, syMax = -sxMin;
  for (int c = 0; c < 8; ++c)
  {
    const Vec3 p(box.lo[0] + (c & 1 ? box.hi[0] - box.lo[0] : 0.0),
      box.lo[1] + (c & 2 ? box.hi[1] - box.lo[1] : 0.0),
      box.lo[2] + (c & 4 ? box.hi[2] - box.lo[2] : 0.0));
    const Vec3 d = p - spec.position;
    double sx = dot(d, r), sy = dot(d, u);
    if (!spec.parallelProjection)
    {
      const double depth = dot(d, f);
      if (!(depth > 1e-12 * (1.0 + norm(d))))
      {
        return whole; // a corner at or behind the eye: rays in every direction may meet the box
      }
      sx /= depth;
      sy /= depth;
    }
    sx /= h;
    sy /= h;
    sxMin = std::min(sxMin, sx);
    sxMax = std::max(sxMax, sx);
    syMin = std::min(syMin, sy);
    syMax = std::max(syMax, sy);
  }
  // Invert sx = (2 (x + 0.5) / W - 1) aspect and sy = 1 - 2 (y + 0.5) / H.
  auto column = [&](double sx) { return (sx / aspect + 1.0) * 0.5 * W - 0.5; };
  auto row = [&](double sy) { return (1.0 - sy) * 0.5 * H - 0.5; };
  const double x0 = std::floor(column(sxMin)) - 1, x1 = std::ceil(column(sxMax)) + 2;
  const double y0 = std::floor(row(syMax)) - 1, y1 = std::ceil(row(syMin)) + 2;
  PixelRect out;
  out.x0 = static_cast<int>(std::max(0.0, std::min<double>(W, x0)));
  out.x1 = static_cast<int>(std::max(0.0, std::min<double>(W, x1)));
  out.y0 = static_cast<int>(std::max(0.0, std::min<double>(H, y0)));
  out.y1 = static_cast<int>(std::max(0.0, std::min<double>(H, y1)));
  return out;
}
}
