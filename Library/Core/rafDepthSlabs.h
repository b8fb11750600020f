// The interval rule of depth-layered RAFs (docs/conventions.md item 16): fixed slabs of view
// depth over the volume's box. A sample's layer depends on its position only, so every process
// puts each of its samples in the same layer as the serial render would, and compositing each
// layer over the processes gives the serial layer.
#ifndef rafDepthSlabs_h
#define rafDepthSlabs_h

#include "rafBox.h"
#include "rafCamera.h"
#include "rafOptions.h"

#include <cstdint>
#include <vector>

namespace raf
{
/// Most depth layers a RAF may have (the options table; raf.depthlayers.MAX_LAYERS in Python).
constexpr int MaxDepthLayers = options::MaxDepthLayers;
/// Most slabs of one render: the fine slabs a layered RAF is merged from (rafDepthIntervals.h).
constexpr int MaxDepthSlabs = 256;

/// The origin of the optical-depth moments of a render (RafTarget::momentOrigin, the store's
/// `moment_origin`): the nearest view depth (p - P) . f of the 8 corners of the whole volume's
/// box, raised to 0 when negative (the eye inside the box); the front boundary of DepthSlabs.
/// Throws std::invalid_argument when the camera position and focal point coincide.
double momentOriginOf(const CameraSpec& camera, const Box& wholeBox);

class DepthSlabs
{
public:
  /// One slab: every sample in layer 0.
  DepthSlabs() = default;
  /// `count` equal slabs of the view depth z(p) = (p - P) . f of `box` (P the camera position, f
  /// the unit view direction): [z_min, z_max] spans the depths of the box's 8 corners, both raised
  /// to 0 when negative. Throws std::invalid_argument unless 1 <= count <= MaxDepthSlabs.
  DepthSlabs(const CameraSpec& camera, const Box& box, int count);

  int count() const { return this->Count; }
  /// The count + 1 view depths bounding the slabs, front first.
  const std::vector<double>& boundaries() const { return this->Bounds; }

  /// Layer of view depth z: clamp(floor((z - z_min) / (z_max - z_min) L), 0, L - 1), 0 when the
  /// slabs have no thickness.
  int layerOf(double z) const;
  /// View depth of the point at parameter t of `ray`: (origin - P) . f + t (direction . f).
  double depthOf(const Ray& ray, double t) const;

  /// Splits the samples [first, last] of `ray` (sample m at t = m dt) by layer: layer l gets
  /// [cut[l], cut[l + 1]), with cut[0] = first and cut[count] = last + 1. Exact: sample m is in
  /// [cut[l], cut[l + 1]) if and only if layerOf(depthOf(ray, m dt)) == l (the depth is monotone
  /// along a ray that looks forward, so a binary search finds each cut).
  void split(const Ray& ray, double dt, std::int64_t first, std::int64_t last,
    std::int64_t* cut) const;

private:
  int Count = 1;
  Vec3 Eye{ 0, 0, 0 };
  Vec3 Forward{ 0, 0, 1 };
  std::vector<double> Bounds{ 0.0, 0.0 };
};
}

#endif
