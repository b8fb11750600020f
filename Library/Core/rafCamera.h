// Camera and primary rays, exactly as section 2 of the RAF conventions defines them.
#ifndef rafCamera_h
#define rafCamera_h

#include "rafBox.h"
#include "rafOptions.h"
#include "rafVec3.h"

#include <string>

namespace raf
{
/// The VTK camera fields. Angles in degrees.
struct CameraSpec
{
  Vec3 position{ 0, 0, 1 };
  Vec3 focalPoint{ 0, 0, 0 };
  Vec3 viewUp{ 0, 1, 0 };
  double viewAngle = 30.0;
  bool parallelProjection = false;
  double parallelScale = 1.0;
};

/// A ray: origin and unit direction. Sample m lies at origin + (m dt) direction.
struct Ray
{
  Vec3 origin;
  Vec3 direction;
};

/// Generates the primary ray of every pixel. Construction validates the camera and throws
/// std::invalid_argument naming the faulty field, so no image is produced from a degenerate view.
class RayCamera
{
public:
  RayCamera(const CameraSpec& camera, int width, int height);

  /// Pixel (x, y) with x = 0 at the left and y = 0 at the top row.
  Ray ray(int x, int y) const
  {
    const double sx = (2.0 * (x + 0.5) / this->Width - 1.0) * this->Aspect;
    const double sy = 1.0 - 2.0 * (y + 0.5) / this->Height;
    Ray r;
    if (this->Spec.parallelProjection)
    {
      const double s = this->Spec.parallelScale;
      r.origin = this->Spec.position + (sx * s) * this->Right + (sy * s) * this->Up;
      r.direction = this->Forward;
    }
    else
    {
      r.origin = this->Spec.position;
      r.direction = normalize(this->Forward + (sx * this->TanHalf) * this->Right +
        (sy * this->TanHalf) * this->Up);
    }
    return r;
  }

  int width() const { return this->Width; }
  int height() const { return this->Height; }
  const CameraSpec& spec() const { return this->Spec; }
  const Vec3& forward() const { return this->Forward; }

private:
  CameraSpec Spec;
  int Width, Height;
  double Aspect, TanHalf;
  Vec3 Forward, Right, Up;
};

/// ParaView's "reset camera" view of a box, then azimuth, elevation (degrees) and zoom (> 0):
/// the default view of docs/conventions.md item 8.
CameraSpec defaultCamera(const Box& bounds, double azimuth = 0.0, double elevation = 0.0,
  double zoom = 1.0, bool parallelProjection = false, double viewAngle = 30.0);

/// Upper bound of W and H that keeps a request from exhausting memory (the options table);
/// see validateImageSize.
constexpr int MaxImageDimension = options::MaxImageSide;

/// Throws std::invalid_argument when W or H is outside 1..MaxImageDimension, or when the
/// output (bytesPerPixel per pixel) would exceed maxBytes; the message states the memory needed.
void validateImageSize(int width, int height, double bytesPerPixel, double maxBytes);
}

#endif
