/**
 * Gaussian mixtures over the bin axis: the `gmm` and `gmm-fixed` encodings (docs/format.md,
 * "gmm and gmm-fixed"); the C++ twin of Python/raf/encodings/gmm.py.
 *
 * Per pixel F(k) is modelled by at most K Gaussians over the bin coordinate x_k = k + 0.5, each
 * normalised over the N bins so that its weight w_j is the light it carries:
 *
 *     F^(k) = sum_{j < count} w_j g_j(k) / sum_i g_j(i),   g_j(k) = exp(-(x_k - mu_j)^2 / (2 s_j^2))
 *
 * Fitting follows the paper (and the Python package): peaks of F; clusters of bins around them
 * (the valley between neighbouring peaks for N < 64, a weighted 1-D k-means seeded at the peaks
 * for N >= 64); per cluster its light, mean coordinate and standard deviation.
 */
#ifndef rafGmm_h
#define rafGmm_h

#include <cstdint>
#include <vector>

namespace raf
{
namespace gmm
{
/// The smallest sigma (bins): a one-bin cluster has variance 0.
inline constexpr double MinSigma = 0.25;
/// Bin counts from which clusters come from k-means rather than valleys.
inline constexpr int KMeansBins = 64;

/// Mixtures of `pixels` pixels: count (pixels), and w, mu, sigma (pixels x components).
struct Mixtures
{
  int components = 0;
  std::vector<std::uint8_t> count;
  std::vector<double> weight;
  std::vector<double> mean;
  std::vector<double> sigma;
};

/// Fits mixtures of at most `components` Gaussians to F (pixels x bins, row-major). Slots at or
/// after a pixel's count hold w = mu = 0 and sigma = MinSigma; sigma is the cluster's own
/// deviation clamped to [MinSigma, bins].
Mixtures fit(const float* f, std::size_t pixels, int bins, int components, int iterations);

/// The mixture of one pixel at the N bin centres, added to out[0..bins). `sigma` is per
/// component (stride 1) or, with sigmaStride 0, one value for all.
void evaluatePixel(int count, const double* weight, const double* mean, const double* sigma,
  std::size_t sigmaStride, int bins, double* out);

/// The sigma of sigmaGrid(bins) with the least squared error of F over up to `samples` evenly
/// spaced lit pixels (gmm-fixed "auto"); 1.0 when no pixel holds light.
double chooseSigma(const float* f, const Mixtures& m, std::size_t pixels, int bins,
  std::size_t samples = 8192);

/// Candidate sigmas of gmm-fixed "auto": MinSigma * 1.25^i up to bins / 4.
std::vector<double> sigmaGrid(int bins);
}
}

#endif
