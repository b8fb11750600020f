// Ray marching of one block: the ray attenuation function (F, T, D, Tau) of section 6 of the
// RAF conventions, or ground-truth DVR, for a range of image rows. The caller decides the
// threading (vtkSMPTools in the VTK filter, plain loops in tests) by splitting rows.
#ifndef rafRenderer_h
#define rafRenderer_h

#include "rafBins.h"
#include "rafBox.h"
#include "rafCamera.h"
#include "rafGrid.h"
#include "rafTransferFunction.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace raf
{
class ClassificationTable;
class ColorTable;
class DepthSlabs;

enum class ScalarType
{
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64
};

/// The block a process samples: its points (x fastest, one scalar per point), their geometry, and
/// the owner box of section 3 (the samples this block is responsible for). Precondition: the
/// owner box lies inside the grid's bounds, so every owned sample has its 8 corner points here.
struct BlockData
{
  ScalarType type = ScalarType::Float32;
  const void* values = nullptr;
  GridGeometry grid;
  OwnerBox owner;
};

struct SamplingSettings
{
  double sampleDistance = 1.0; ///< dt, world units
  double unitDistance = 1.0;   ///< u of the opacity correction
};

/// Where results go: pixel-interleaved float arrays of W x H pixels, `bins` values per pixel for
/// the per-bin channels. Null optional channels are skipped. With bottomUp, image row y (0 = top)
/// is stored at row H - 1 - y, VTK's orientation.
struct RafTarget
{
  float* attenuation = nullptr;   ///< F, W*H*N
  float* transmittance = nullptr; ///< T, W*H
  float* depthMoment = nullptr;   ///< D, W*H*N, optional
  float* opticalDepth = nullptr;  ///< Tau, W*H*N, optional
  /// The optical-depth moments (docs/conventions.md, channel `optical_depth_moments`), W*H*N
  /// each, optional and together: M1 = sum of tau_i w_i and M2 = sum of tau_i w_i^2 over the
  /// bin's samples, tau_i the sample's optical depth (what Tau sums) and w_i = max(0, z_i -
  /// momentOrigin), z_i its view depth (distance along the unit view direction from the camera
  /// position). Accumulated in double; +inf where Tau is +inf.
  float* moment1 = nullptr;
  float* moment2 = nullptr;
  /// The view depth the moments are measured from: momentOriginOf(camera, whole box) (rafDepthSlabs.h) for every
  /// block and process, so that moments of blocks and intervals add like Tau.
  double momentOrigin = 0.0;
  bool bottomUp = false;
  /// Depth layers (docs/conventions.md item 16): with `slabs` of count L > 1, `layers` points to
  /// L targets (the same channels and orientation) that receive the interval RAF of each slab's
  /// samples, T counted from the slab's first sample; the arrays above still receive the RAF of
  /// the whole ray, computed exactly as without layers. A layer a ray does not reach is written
  /// as the identity (F = D = Tau = 0, T = 1), like every touched pixel.
  const DepthSlabs* slabs = nullptr;
  const RafTarget* layers = nullptr;
  /// With slabs: pixel-major, L values per pixel, each slab's optical depth as the sum of its
  /// samples' fixedOpticalDepth (rafDepthIntervals.h; exact, so every decomposition of a ray
  /// gives the same sums). Optional; written for every touched pixel.
  std::uint64_t* slabDepth = nullptr;
};

struct DvrTarget
{
  float* rgb = nullptr;           ///< premultiplied colour, W*H*3
  float* transmittance = nullptr; ///< T, W*H
  bool bottomUp = false;
};

class Renderer
{
public:
  /// Validates everything it is given and throws std::invalid_argument with a message naming the
  /// faulty input.
  Renderer(const RayCamera& camera, const BlockData& block, const SamplingSettings& sampling,
    const OpacityFunction& opacity);

  /// Rows [rowBegin, rowEnd) of the RAF; returns the number of samples taken.
  /// Safe to call concurrently for disjoint row ranges.
  /// Columns [colBegin, colEnd) only (colEnd -1 = the width): pixels outside a block's
  /// footprint are never touched, so the caller keeps them at the identity.
  std::uint64_t renderRaf(const BinSpec& bins, const RafTarget& target, int rowBegin, int rowEnd,
    int colBegin = 0, int colEnd = -1) const;

  /// Rows [rowBegin, rowEnd) of ground-truth DVR with the same samples. A per-bin colour function
  /// needs `bins` with as many bins as it has colours.
  std::uint64_t renderDvr(const ColorFunction& color, const BinSpec& bins, const DvrTarget& target,
    int rowBegin, int rowEnd, int colBegin = 0, int colEnd = -1) const;

  const RayCamera& camera() const { return this->Camera; }

  /// Opacity modulation per bin (contract section 9): the optical depth of every sample of bin k
  /// is multiplied by scale[k] >= 0. Empty (the default) means no modulation; otherwise the
  /// vector needs one factor per bin of the BinSpec given to render*.
  void setBinOpacityScale(std::vector<double> scale);
  const std::vector<double>& binOpacityScale() const { return this->BinScale; }

private:
  struct Shared;
  template <typename Visit>
  std::uint64_t dispatch(int rowBegin, int rowEnd, Visit&& visit) const;
  void checkBinScale(const BinSpec& bins) const;
  std::shared_ptr<const ClassificationTable> table(const BinSpec& bins) const;
  std::shared_ptr<const ColorTable> colorTable(const ColorFunction& color, const BinSpec& bins) const;

  RayCamera Camera;
  BlockData Block;
  SamplingSettings Sampling;
  OpacityFunction Opacity;
  std::vector<double> BinScale;
  /// The block's min-max grid and the classification table of the last BinSpec and opacity
  /// scale, shared by all calls (and copies): built once, not once per chunk of rows.
  std::shared_ptr<Shared> Cache;
};

/// Number of bytes of one value of a scalar type.
int scalarSize(ScalarType t);
}

#endif
