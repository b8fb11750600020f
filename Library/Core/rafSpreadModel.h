// The spread model of one depth interval (Python/raf/spread.py, the reference; Web/src/spread.ts
// is the viewer's port): each bin's optical depth spread uniformly over the mean +- sqrt(3) sd
// of its position, from the optical-depth moments M1 = sum tau_i w_i, M2 = sum tau_i w_i^2.
// The light of every stretch of the ray where the modulated extinction is constant goes to its
// bins in proportion to their modulated optical depth; T' = exp(-sum_k s_k Tau_k) exactly; the
// ratio F / M(1) is carried with weight min(s, 1/s) and the light rescaled to 1 - T' (so s = 1
// gives F). Double precision throughout, the same sweep and tie order as the reference.
#ifndef rafSpreadModel_h
#define rafSpreadModel_h

#include <vector>

namespace raf
{
/// Smallest half-width of a bin's spread, relative to the largest |mean| + half-width of the
/// pixel's bins (raf.spread.MIN_HALF_WIDTH).
constexpr double SpreadMinHalfWidth = 1e-7;

/// Reusable per-thread scratch of spreadModulate() / spreadModelAttenuation().
struct SpreadScratch
{
  std::vector<double> tau, mu, half, unit, dens, ends, cumG, modelS, modelOne;
  std::vector<int> order, rank;
};

/// Mean and half-width (sqrt(3) sd, at least SpreadMinHalfWidth of the pixel's scale) of each of
/// the n bins' optical depth; mean 0 and width 0 (before the floor) where Tau is 0.
void spreadExtent(const double* Tau, const double* M1, const double* M2, int n, double* mu,
  double* half);

/// Per-bin light M_k(s) of the model (n values into M) for factors s: a sweep over the 2n
/// extent ends sorted stably (starts before ends on ties, bin order within each).
void spreadModelAttenuation(const double* Tau, const double* mu, const double* half,
  const double* s, int n, double* M, SpreadScratch& scratch);

/// The modulated interval: F' into Fp (n values), T' returned. Pixels whose Tau or moments are
/// not all finite (an opaque sample) keep the RAF's light of the bins with s > 0, scaled to 1 - T'.
double spreadModulate(const float* F, const float* Tau, const float* M1, const float* M2, int n,
  const double* s, double* Fp, SpreadScratch& scratch);
}

#endif
