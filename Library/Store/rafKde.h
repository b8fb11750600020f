/**
 * Kernel density estimates over the bin axis: the `kde` encoding (docs/format.md, "kde"); the
 * C++ twin of Python/raf/encodings/kde.py.
 *
 * The N bins of a pixel are samples at c_k = k + 0.5 with weights F(k); a Gaussian kernel of
 * bandwidth h (bins) gives M estimates at x_m = (m + 0.5) N / M, and the bins come back by
 * spreading each estimate over the bins with the same kernel:
 *
 *     E_m = sum_k A[m][k] F(k),   A[m][k] = phi(x_m - c_k) / sum_m' phi(x_m' - c_k)
 *     F^(k) = sum_m B[k][m] E_m,  B[k][m] = phi(c_k - x_m) / sum_k' phi(c_k' - x_m)
 *
 * Both matrices have columns summing to 1, so the light of a pixel is kept.
 */
#ifndef rafKde_h
#define rafKde_h

#include <vector>

namespace raf
{
namespace kde
{
/// W (targets x sources, row-major): W[t][s] = phi(t - s) over its column's sum, each column
/// computed relative to its largest term so that no column sum underflows to 0.
std::vector<double> kernelMatrix(
  const std::vector<double>& targets, const std::vector<double>& sources, double bandwidth);
/// A (M x N): estimates from bins.
std::vector<double> encodeMatrix(int bins, int estimates, double bandwidth);
/// B (N x M): bins from estimates.
std::vector<double> decodeMatrix(int bins, int estimates, double bandwidth);
/// M when not given: ceil(N / 2) (the paper's 8 from 16).
int defaultEstimates(int bins);
/// h when not given: 0.3 N / M bins (measured in Benchmarks/compression/report.md).
double defaultBandwidth(int bins, int estimates);
}
}

#endif
