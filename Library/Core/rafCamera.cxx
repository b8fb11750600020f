#include "rafCamera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace raf
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

bool finite(const Vec3& v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Right-handed rotation of v by `degrees` about the unit axis k (Rodrigues' formula), the rotation
// vtkTransform::RotateWXYZ applies, so azimuth and elevation mean what they mean in VTK.
Vec3 rotate(const Vec3& v, const Vec3& k, double degrees)
{
  const double a = degrees * Pi / 180.0;
  const double c = std::cos(a), s = std::sin(a);
  return (c * v) + (s * cross(k, v)) + ((dot(k, v) * (1.0 - c)) * k);
}
}

RayCamera::RayCamera(const CameraSpec& camera, int width, int height)
  : Spec(camera)
  , Width(width)
  , Height(height)
{
  if (width < 1 || height < 1)
  {
    std::ostringstream msg;
    msg << "image size " << width << " x " << height << " is empty: both must be at least 1";
    throw std::invalid_argument(msg.str());
  }
  if (!finite(camera.position) || !finite(camera.focalPoint) || !finite(camera.viewUp))
  {
    throw std::invalid_argument("camera position, focal point and view up must be finite");
  }
  const Vec3 d = camera.focalPoint - camera.position;
  const double dn = norm(d);
  if (!(dn > 0.0))
  {
    throw std::invalid_argument(
      "camera position equals the focal point: the view direction is undefined");
  }
  const double un = norm(camera.viewUp);
  if (!(un > 0.0))
  {
    throw std::invalid_argument("camera view up is the zero vector");
  }
  this->Forward = (1.0 / dn) * d;
  const Vec3 r = cross(this->Forward, camera.viewUp);
  // sin of the angle between view up and view direction; below ~1e-9 rad the right vector
  // is numerically meaningless.
  if (!(norm(r) > 1e-9 * un))
  {
    throw std::invalid_argument(
      "camera view up is parallel to the view direction (focal point - position)");
  }
  this->Right = normalize(r);
  this->Up = cross(this->Right, this->Forward);
  this->Aspect = static_cast<double>(width) / height;
  if (camera.parallelProjection)
  {
    if (!(camera.parallelScale > 0.0) || !std::isfinite(camera.parallelScale))
    {
      throw std::invalid_argument("camera parallel scale must be positive for parallel projection");
    }
    this->TanHalf = 0.0;
  }
  else
  {
    if (!(camera.viewAngle > 0.0 && camera.viewAngle < 180.0))
    {
      throw std::invalid_argument("camera view angle must lie strictly between 0 and 180 degrees");
    }
    this->TanHalf = std::tan(camera.viewAngle * Pi / 360.0);
  }
}

CameraSpec defaultCamera(const Box& bounds, double azimuth, double elevation, double zoom,
  bool parallelProjection, double viewAngle)
{
  if (!(zoom > 0.0) || !std::isfinite(zoom))
  {
    throw std::invalid_argument("zoom must be a positive number");
  }
  const Vec3 lo(bounds.lo), hi(bounds.hi);
  double radius = 0.5 * norm(hi - lo);
  if (!(radius > 0.0))
  {
    radius = 0.5; // a single point: any finite view works
  }
  CameraSpec c;
  c.focalPoint = bounds.center();
  c.viewAngle = viewAngle;
  c.parallelProjection = parallelProjection;
  const double distance = radius / std::sin(viewAngle * Pi / 360.0);
  c.position = c.focalPoint + Vec3(0, 0, distance);
  c.viewUp = Vec3(0, 1, 0);
  c.parallelScale = radius;

  // vtkCamera::Azimuth: rotate the position about the view up through the focal point.
  c.position = c.focalPoint + rotate(c.position - c.focalPoint, normalize(c.viewUp), azimuth);
  // vtkCamera::Elevation: rotate about minus the right vector, then re-orthogonalise view up
  // as ParaView does after an elevation.
  {
    const Vec3 f = normalize(c.focalPoint - c.position);
    const Vec3 right = normalize(cross(f, c.viewUp));
    const Vec3 axis = -1.0 * right;
    c.position = c.focalPoint + rotate(c.position - c.focalPoint, axis, elevation);
    const Vec3 f2 = normalize(c.focalPoint - c.position);
    c.viewUp = normalize(cross(right, f2));
  }
  c.position = c.focalPoint + (1.0 / zoom) * (c.position - c.focalPoint);
  c.parallelScale /= zoom;
  return c;
}

void validateImageSize(int width, int height, double bytesPerPixel, double maxBytes)
{
  if (width < 1 || height < 1 || width > MaxImageDimension || height > MaxImageDimension)
  {
    std::ostringstream msg;
    msg << "image size " << width << " x " << height << " is outside 1.." << MaxImageDimension
        << " per side";
    throw std::invalid_argument(msg.str());
  }
  const double bytes = static_cast<double>(width) * height * bytesPerPixel;
  if (bytes > maxBytes)
  {
    std::ostringstream msg;
    msg << "image size " << width << " x " << height << " would need "
        << bytes / (1024.0 * 1024.0 * 1024.0) << " GiB for its output arrays, more than the limit of "
        << maxBytes / (1024.0 * 1024.0 * 1024.0) << " GiB";
    throw std::invalid_argument(msg.str());
  }
}
}
