// The interval rule of depth-layered RAFs (docs/conventions.md item 16): per pixel, L intervals
// of the ray closed where log(1 + the optical depth accumulated from the front) reaches l / L of
// the pixel's total (the "log rule": an opaque stretch is spread over intervals instead of
// ending up whole in the last one, which the optical-depth moments need). The ray is
// first cut into K fine view-depth slabs (rafDepthSlabs.h: a rule of the sample's position, so
// every process cuts its samples where the serial render does); each fine slab carries, besides
// its interval RAF, its optical depth as an integer sum over its samples, which is exact and
// associative, so the totals, and with them the choice of intervals, are the same bits whatever
// the decomposition. The fine slabs of each interval are then composed with the contract's
// operator (section 7), so the L layers compose to the pixel's RAF.
#ifndef rafDepthIntervals_h
#define rafDepthIntervals_h

#include "rafDepthSlabs.h"
#include "rafImage.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace raf
{
/// Fine slabs rendered per depth layer (the measured choice, docs/conventions.md item 16).
constexpr int FineSlabsPerLayer = 8;
/// Most fine slabs of one render (L = 64 gets 4 per layer).
constexpr int MaxFineSlabs = MaxDepthSlabs;

/// Fine slabs of a render with L depth layers: L times FineSlabsPerLayer, at most MaxFineSlabs
/// (a multiple of L). 1 for L = 1.
int fineSlabCount(int layers);

/// Units of the fixed-point optical depth: 2^-24.
constexpr double FixedDepthScale = 16777216.0;
/// One sample's optical depth is capped here (alpha = 1 - e^-64: opaque to double precision).
constexpr double MaxSampleDepth = 64.0;

/// One sample's optical depth -ln(1 - alpha) in fixed point (round to nearest of tau 2^24, tau
/// clamped to [0, MaxSampleDepth]; NaN counts 0). Sums of these are integers: exact.
inline std::uint64_t fixedOpticalDepth(double tau)
{
  if (!(tau > 0.0))
  {
    return 0;
  }
  return static_cast<std::uint64_t>(std::llround((tau < MaxSampleDepth ? tau : MaxSampleDepth) *
    FixedDepthScale));
}

/// The interval of each of the K fine slabs of one pixel (front first), from their fixed-point
/// optical depths q_j: with C_j = q_0 + ... + q_j (C_-1 = 0) and G(c) = log(1 + c / 2^24) the
/// compressed accumulated optical depth, slab j goes to interval
///   min(L - 1, floor(L (G(C_{j-1}) + G(C_j)) / (2 G(C_{K-1}))))
/// (the interval holding its middle value of G; all 0 when the pixel is empty). Non-decreasing
/// in j.
void assignIntervals(const std::uint64_t* depth, int K, int L, int* interval);

/// The L layers of an image from its K fine slabs (each `fine[j]` the same W x rows image, front
/// first; `depth` pixel-major, K values per pixel, the fine slabs' fixed-point optical depths):
/// at every pixel the fine slabs of each interval of assignIntervals composed front to back in
/// double (F = F_f + T_f F_b, D = D_f + T_f D_b, T = T_f T_b, Tau = Tau_f + Tau_b and the
/// moments added like Tau), an interval without slabs the identity.
std::vector<RafImage> mergeFineSlabs(const std::vector<const RafImage*>& fine,
  const std::uint64_t* depth, int L);

/// The L + 1 fractions of the pixel's log(1 + optical depth) at which the intervals close:
/// 0, 1/L, ..., 1 (the store's `boundaries`, docs/format.md).
std::vector<double> intervalFractions(int L);
}

#endif
