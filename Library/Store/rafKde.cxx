#include "rafKde.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace raf
{
namespace kde
{
namespace
{
std::vector<double> binCentres(int bins)
{
  std::vector<double> c(static_cast<std::size_t>(bins));
  for (int k = 0; k < bins; ++k)
  {
    c[static_cast<std::size_t>(k)] = k + 0.5;
  }
  return c;
}

std::vector<double> estimatePoints(int bins, int estimates)
{
  std::vector<double> x(static_cast<std::size_t>(estimates));
  const double spacing = static_cast<double>(bins) / estimates;
  for (int m = 0; m < estimates; ++m)
  {
    x[static_cast<std::size_t>(m)] = (m + 0.5) * spacing;
  }
  return x;
}
}

std::vector<double> kernelMatrix(
  const std::vector<double>& targets, const std::vector<double>& sources, double bandwidth)
{
  const std::size_t nt = targets.size(), ns = sources.size();
  std::vector<double> w(nt * ns);
  const double denom = 2.0 * bandwidth * bandwidth;
  for (std::size_t s = 0; s < ns; ++s)
  {
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < nt; ++t)
    {
      const double d = targets[t] - sources[s];
      w[t * ns + s] = (d * d) / denom;
      least = std::min(least, w[t * ns + s]);
    }
    double sum = 0.0;
    for (std::size_t t = 0; t < nt; ++t)
    {
      w[t * ns + s] = std::exp(-(w[t * ns + s] - least));
      sum += w[t * ns + s];
    }
    for (std::size_t t = 0; t < nt; ++t)
    {
      w[t * ns + s] /= sum;
    }
  }
  return w;
}

std::vector<double> encodeMatrix(int bins, int estimates, double bandwidth)
{
  return kernelMatrix(estimatePoints(bins, estimates), binCentres(bins), bandwidth);
}

std::vector<double> decodeMatrix(int bins, int estimates, double bandwidth)
{
  return kernelMatrix(binCentres(bins), estimatePoints(bins, estimates), bandwidth);
}

int defaultEstimates(int bins)
{
  return std::max(1, (bins + 1) / 2);
}

double defaultBandwidth(int bins, int estimates)
{
  return 0.3 * bins / estimates;
}
}
}
