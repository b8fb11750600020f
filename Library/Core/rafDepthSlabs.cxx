#include "rafDepthSlabs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace raf
{
DepthSlabs::DepthSlabs(const CameraSpec& camera, const Box& box, int count)
  : Count(count)
  , Eye(camera.position)
{
  if (count < 1 || count > MaxDepthSlabs)
  {
    std::ostringstream msg;
    msg << "depth slabs " << count << " is outside 1.." << MaxDepthSlabs;
    throw std::invalid_argument(msg.str());
  }
  const Vec3 f = camera.focalPoint - camera.position;
  const double n = norm(f);
  if (!(n > 0.0) || !std::isfinite(n))
  {
    throw std::invalid_argument("depth layers: camera position and focal point coincide");
  }
  this->Forward = (1.0 / n) * f;
  double z0 = std::numeric_limits<double>::infinity(), z1 = -z0;
  for (int c = 0; c < 8; ++c)
  {
    const Vec3 p((c & 1) ? box.hi[0] : box.lo[0], (c & 2) ? box.hi[1] : box.lo[1],
      (c & 4) ? box.hi[2] : box.lo[2]);
    const double z = dot(p - this->Eye, this->Forward);
    z0 = std::min(z0, z);
    z1 = std::max(z1, z);
  }
  // samples lie in front of the eye: an eye inside the box starts the slabs at the eye
  z0 = std::max(0.0, z0);
  z1 = std::max(0.0, z1);
  this->Bounds.resize(static_cast<std::size_t>(count) + 1);
  for (int l = 0; l < count; ++l)
  {
    this->Bounds[static_cast<std::size_t>(l)] = z0 + (z1 - z0) * l / count;
  }
  this->Bounds[static_cast<std::size_t>(count)] = z1;
}

double momentOriginOf(const CameraSpec& camera, const Box& wholeBox)
{
  return DepthSlabs(camera, wholeBox, 1).boundaries().front();
}

int DepthSlabs::layerOf(double z) const
{
  const double z0 = this->Bounds.front(), z1 = this->Bounds.back();
  if (!(z1 > z0))
  {
    return 0;
  }
  const double l = std::floor((z - z0) / (z1 - z0) * this->Count);
  if (!(l > 0.0))
  {
    return 0; // also NaN
  }
  return l >= this->Count - 1 ? this->Count - 1 : static_cast<int>(l);
}

double DepthSlabs::depthOf(const Ray& ray, double t) const
{
  return dot(ray.origin - this->Eye, this->Forward) + t * dot(ray.direction, this->Forward);
}

void DepthSlabs::split(const Ray& ray, double dt, std::int64_t first, std::int64_t last,
  std::int64_t* cut) const
{
  cut[0] = first;
  cut[this->Count] = last + 1;
  if (this->Count == 1)
  {
    return;
  }
  const double a = dot(ray.origin - this->Eye, this->Forward);
  const double b = dot(ray.direction, this->Forward);
  const auto layer = [&](std::int64_t m) { return this->layerOf(a + (static_cast<double>(m) * dt) * b); };
  // layer(m) is non-decreasing in m when b >= 0 (every ray of a camera looks forward); each cut
  // is the first sample whose layer reaches l
  std::int64_t lo = first;
  for (int l = 1; l < this->Count; ++l)
  {
    std::int64_t hi = last + 1;
    while (lo < hi)
    {
      const std::int64_t mid = lo + (hi - lo) / 2;
      if (layer(mid) >= l)
      {
        hi = mid;
      }
      else
      {
        lo = mid + 1;
      }
    }
    cut[l] = lo;
  }
}
}
