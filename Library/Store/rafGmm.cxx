#include "rafGmm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace raf
{
namespace gmm
{
namespace
{
/// The (at most k) highest peaks of one pixel, ascending: bins with F > 0, F(k) > F(k - 1) (or
/// k = 0) and F(k) >= F(k + 1) (or k = N - 1); ties in height go to the lower bin.
std::vector<int> peaks(const double* f, int n, int k)
{
  std::vector<int> found;
  for (int b = 0; b < n; ++b)
  {
    const bool left = b == 0 || f[b] > f[b - 1];
    const bool right = b == n - 1 || f[b] >= f[b + 1];
    if (left && right && f[b] > 0)
    {
      found.push_back(b);
    }
  }
  std::stable_sort(found.begin(), found.end(), [f](int a, int b) { return f[a] > f[b]; });
  if (static_cast<int>(found.size()) > k)
  {
    found.resize(static_cast<std::size_t>(k));
  }
  std::sort(found.begin(), found.end());
  return found;
}

/// Cluster bounds for N < 64: the lowest bin between neighbouring peaks starts the right cluster.
std::vector<int> valleyBounds(const double* f, int n, const std::vector<int>& pos)
{
  std::vector<int> bounds = { 0 };
  for (std::size_t j = 1; j < pos.size(); ++j)
  {
    int valley = pos[j - 1] + 1;
    for (int b = valley + 1; b <= pos[j]; ++b)
    {
      if (f[b] < f[valley])
      {
        valley = b;
      }
    }
    bounds.push_back(valley);
  }
  bounds.push_back(n);
  return bounds;
}

/// Bins with x_k below the midpoint of two neighbouring centres go left.
std::vector<int> midpointBounds(const std::vector<double>& centres, int n)
{
  std::vector<int> bounds = { 0 };
  for (std::size_t j = 1; j < centres.size(); ++j)
  {
    const double mid = 0.5 * (centres[j - 1] + centres[j]);
    bounds.push_back(static_cast<int>(std::clamp(std::ceil(mid - 0.5), 0.0, double(n))));
  }
  bounds.push_back(n);
  return bounds;
}

/// Cluster bounds for N >= 64: weighted 1-D k-means over the bin coordinates seeded at the peaks
/// (clusters stay runs of bins, so their sums come from prefix sums).
std::vector<int> kmeansBounds(const double* f, int n, const std::vector<int>& pos, int iterations)
{
  std::vector<double> c0(static_cast<std::size_t>(n) + 1, 0.0), c1(c0);
  for (int b = 0; b < n; ++b)
  {
    c0[b + 1] = c0[b] + f[b];
    c1[b + 1] = c1[b] + f[b] * (b + 0.5);
  }
  std::vector<double> centres;
  for (int p : pos)
  {
    centres.push_back(p + 0.5);
  }
  std::vector<int> bounds = midpointBounds(centres, n);
  for (int it = 0; it < iterations; ++it)
  {
    std::vector<double> next(centres.size());
    for (std::size_t j = 0; j < centres.size(); ++j)
    {
      const double mass = c0[bounds[j + 1]] - c0[bounds[j]];
      const double moment = c1[bounds[j + 1]] - c1[bounds[j]];
      next[j] = mass > 0 ? moment / mass : centres[j];
    }
    std::sort(next.begin(), next.end());
    if (next == centres)
    {
      break;
    }
    centres = next;
    bounds = midpointBounds(centres, n);
  }
  return bounds;
}
}

Mixtures fit(const float* f, std::size_t pixels, int bins, int components, int iterations)
{
  Mixtures m;
  m.components = components;
  const auto kk = static_cast<std::size_t>(components);
  m.count.assign(pixels, 0);
  m.weight.assign(pixels * kk, 0.0);
  m.mean.assign(pixels * kk, 0.0);
  m.sigma.assign(pixels * kk, MinSigma);
  const int k = std::min(components, bins);
  std::vector<double> row(static_cast<std::size_t>(bins));
  for (std::size_t p = 0; p < pixels; ++p)
  {
    for (int b = 0; b < bins; ++b)
    {
      row[b] = std::max(static_cast<double>(f[p * bins + b]), 0.0);
    }
    const std::vector<int> pos = peaks(row.data(), bins, k);
    if (pos.empty())
    {
      continue;
    }
    const std::vector<int> bounds = bins >= KMeansBins
      ? kmeansBounds(row.data(), bins, pos, iterations)
      : valleyBounds(row.data(), bins, pos);
    int count = 0;
    for (std::size_t j = 0; j + 1 < bounds.size(); ++j)
    {
      double w = 0.0, moment = 0.0;
      for (int b = bounds[j]; b < bounds[j + 1]; ++b)
      {
        w += row[b];
        moment += row[b] * (b + 0.5);
      }
      if (!(w > 0))
      {
        continue; // an empty cluster (k-means may leave one) carries no light
      }
      const double mu = moment / w;
      double var = 0.0;
      for (int b = bounds[j]; b < bounds[j + 1]; ++b)
      {
        const double d = (b + 0.5) - mu;
        var += row[b] * d * d;
      }
      const double sd = std::sqrt(std::max(var / w, 0.0));
      const std::size_t slot = p * kk + static_cast<std::size_t>(count);
      m.weight[slot] = w;
      m.mean[slot] = mu;
      m.sigma[slot] = std::clamp(sd, MinSigma, static_cast<double>(bins));
      ++count;
    }
    m.count[p] = static_cast<std::uint8_t>(count);
  }
  return m;
}

void evaluatePixel(int count, const double* weight, const double* mean, const double* sigma,
  std::size_t sigmaStride, int bins, double* out)
{
  std::vector<double> g(static_cast<std::size_t>(bins));
  for (int j = 0; j < count; ++j)
  {
    const double s = sigma[static_cast<std::size_t>(j) * sigmaStride];
    const double denom = 2.0 * (s * s);
    double least = std::numeric_limits<double>::infinity();
    for (int b = 0; b < bins; ++b)
    {
      const double d = (b + 0.5) - mean[j];
      g[b] = (d * d) / denom;
      least = std::min(least, g[b]);
    }
    double sum = 0.0;
    for (int b = 0; b < bins; ++b)
    {
      g[b] = std::exp(-(g[b] - least));
      sum += g[b];
    }
    const double scale = weight[j] / sum;
    for (int b = 0; b < bins; ++b)
    {
      out[b] += g[b] * scale;
    }
  }
}

std::vector<double> sigmaGrid(int bins)
{
  const double top = std::max(bins / 4.0, 2 * MinSigma);
  const int n = static_cast<int>(std::floor(std::log(top / MinSigma) / std::log(1.25))) + 1;
  std::vector<double> grid;
  for (int i = 0; i < n; ++i)
  {
    grid.push_back(MinSigma * std::pow(1.25, i));
  }
  return grid;
}

double chooseSigma(
  const float* f, const Mixtures& m, std::size_t pixels, int bins, std::size_t samples)
{
  std::vector<std::size_t> lit;
  for (std::size_t p = 0; p < pixels; ++p)
  {
    if (m.count[p] > 0)
    {
      lit.push_back(p);
    }
  }
  if (lit.empty())
  {
    return 1.0;
  }
  const std::size_t take = std::min(samples, lit.size());
  std::vector<std::size_t> pick(take);
  for (std::size_t i = 0; i < take; ++i)
  {
    // numpy.linspace(0, len - 1, take) truncated to integers, the last one exactly len - 1.
    pick[i] = take == 1 ? 0
      : i + 1 == take   ? lit.size() - 1
                        : static_cast<std::size_t>(
                          static_cast<double>(i) * (static_cast<double>(lit.size() - 1) / (take - 1)));
    pick[i] = lit[pick[i]];
  }
  const auto kk = static_cast<std::size_t>(m.components);
  double best = 1.0, bestErr = std::numeric_limits<double>::infinity();
  std::vector<double> out(static_cast<std::size_t>(bins));
  for (double s : sigmaGrid(bins))
  {
    double err = 0.0;
    for (std::size_t p : pick)
    {
      std::fill(out.begin(), out.end(), 0.0);
      evaluatePixel(m.count[p], &m.weight[p * kk], &m.mean[p * kk], &s, 0, bins, out.data());
      for (int b = 0; b < bins; ++b)
      {
        const double d = out[b] - static_cast<double>(f[p * bins + b]);
        err += d * d;
      }
    }
    if (err < bestErr)
    {
      best = s;
      bestErr = err;
    }
  }
  return best;
}
}
}
