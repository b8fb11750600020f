// Images from a RAF without the volume (contract sections 8 and 9): I = sum_k C(k) F'(k) + T' B,
// where F', T' are the RAF itself or, with opacity factors s_k, a modulated RAF from one of the
// models of Python/raf/modulation.py (`layers`, `depth`, `consistent`), pixel by pixel. The
// Python package is the reference; this is the same mathematics for C++ callers (the VTK recolour
// filter), checked against it by the tests.
#ifndef rafReconstruction_h
#define rafReconstruction_h

#include "rafSpreadModel.h"

#include <array>
#include <string>
#include <vector>

namespace raf
{
enum class ModulationMethod
{
  Auto = 0,       ///< the best the RAF's channels allow: consistent, depth, then layers
  Layers = 1,     ///< bins as layers in ascending scalar order (F and T only)
  Depth = 2,      ///< bins as layers in mean-depth order D/F; exact T' with Tau
  Consistent = 3, ///< mean-depth layers reconciled with Tau (needs D and Tau)
  Layered = 4     ///< each depth layer (interval RAF) modulated on its own, composed exactly
};

/// The method Auto stands for, given the channels present; throws std::invalid_argument when an
/// explicit method needs a channel that is missing (naming it).
ModulationMethod resolveMethod(ModulationMethod m, bool hasDepthMoment, bool hasOpticalDepth);
const char* methodName(ModulationMethod m);

/// One pixel's RAF: N values each, pointers into caller storage (float32, as stores hold them).
struct RafPixel
{
  const float* F = nullptr;
  float T = 1.0f;
  const float* D = nullptr;   ///< depth moment, or null
  const float* Tau = nullptr; ///< optical depth, or null
  const float* M1 = nullptr;  ///< optical-depth moment 1 (sum tau_i w_i), or null
  const float* M2 = nullptr;  ///< optical-depth moment 2 (sum tau_i w_i^2), or null
};

/// Reusable per-thread scratch for modulate().
struct ModulationScratch
{
  std::vector<double> a, b, c, d, e, f, g;
  std::vector<int> order;
  SpreadScratch spread;
};

/// The modulated RAF of one pixel: Fp (N values) and the returned T'. `s` holds N factors >= 0;
/// `method` must be resolved (not Auto).
double modulate(const RafPixel& p, int bins, const double* s, ModulationMethod method,
  double* Fp, ModulationScratch& scratch);

/// Method Layered for one pixel: `layers` holds its interval RAFs front first (count >= 1),
/// each modulated with the spread model (rafSpreadModel.h) where the interval has Tau and both
/// optical-depth moments, else with `inner` (a resolved single-interval method), then composed
/// exactly (raf.modulation's layered):
/// F' = sum_l (prod_{m<l} T'_m) F'_l, T' = prod_l T'_l (raf.depthlayers.modulate_blocks). `Fl`
/// is scratch of N values.
double modulateLayers(const RafPixel* layers, int count, int bins, const double* s,
  ModulationMethod inner, double* Fp, double* Fl, ModulationScratch& scratch);

/// Per-bin factors that turn opacity function `oldPoints` into `newPoints` ((v, a) points,
/// piecewise linear, clamped), as raf.modulation.opacity_scale_from_opacity defines them: the
/// ratio of optical depths -ln(1 - a) at the bin centre, or of their means over the bin where the
/// old opacity is 0 at the centre, 1 where the old opacity is 0 over the whole bin.
std::vector<double> opacityScaleFromOpacity(const std::vector<std::array<double, 2>>& oldPoints,
  const std::vector<std::array<double, 2>>& newPoints, int bins, const double range[2]);
}

#endif
