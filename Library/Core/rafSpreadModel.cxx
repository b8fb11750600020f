#include "rafSpreadModel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace raf
{
namespace
{
constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

/// numpy.maximum: NaN if either is NaN (std::max would drop a NaN in the first argument).
inline double npMaximum(double a, double b)
{
  return (std::isnan(a) || std::isnan(b)) ? NaN : (a < b ? b : a);
}

/// numpy.nan_to_num: NaN to 0, infinities to the largest finite doubles.
inline double nanToNum(double v)
{
  if (std::isnan(v))
  {
    return 0.0;
  }
  if (std::isinf(v))
  {
    return v > 0 ? std::numeric_limits<double>::max() : -std::numeric_limits<double>::max();
  }
  return v;
}
}

void spreadExtent(const double* Tau, const double* M1, const double* M2, int n, double* mu,
  double* half)
{
  double scale = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k)
  {
    const double m = Tau[k] > 0 ? M1[k] / Tau[k] : 0.0;
    const double var = Tau[k] > 0 ? M2[k] / Tau[k] - m * m : 0.0;
    mu[k] = m;
    half[k] = std::sqrt(3.0 * npMaximum(nanToNum(var), 0.0));
    scale = npMaximum(scale, std::abs(m) + half[k]);
  }
  const double floor = SpreadMinHalfWidth * (scale > 0 ? scale : 1.0);
  for (int k = 0; k < n; ++k)
  {
    half[k] = npMaximum(half[k], floor);
  }
}

void spreadModelAttenuation(const double* Tau, const double* mu, const double* half,
  const double* s, int n, double* M, SpreadScratch& w)
{
  const int m = 2 * n;
  w.dens.resize(n);
  w.ends.resize(m);
  w.cumG.resize(m);
  w.order.resize(m);
  w.rank.resize(m);
  for (int k = 0; k < n; ++k)
  {
    w.dens[k] = Tau[k] > 0 ? s[k] * Tau[k] / (2.0 * half[k]) : 0.0; // modulated extinction
    w.ends[k] = mu[k] - half[k];
    w.ends[n + k] = mu[k] + half[k];
  }
  std::iota(w.order.begin(), w.order.end(), 0);
  std::stable_sort(
    w.order.begin(), w.order.end(), [&](int a, int b) { return w.ends[a] < w.ends[b]; });
  // The sweep: running sums of the extinctions (and of the bins lit) over the sorted ends; the
  // segment j between ends j and j + 1 has constant extinction e_j.
  double e = 0.0, front = 0.0, G = 0.0;
  long live = 0;
  w.cumG[0] = 0.0;
  for (int j = 0; j < m; ++j)
  {
    const int q = w.order[j];
    w.rank[q] = j;
    const int k = q < n ? q : q - n;
    const double d = q < n ? w.dens[k] : -w.dens[k];
    const int lit = w.dens[k] > 0 ? (q < n ? 1 : -1) : 0;
    e += d;
    live += lit;
    if (j + 1 == m)
    {
      break;
    }
    const double length = w.ends[w.order[j + 1]] - w.ends[q];
    const double ej = live > 0 ? npMaximum(e, 0.0) : 0.0; // no rounding residue
    const double S = ej * length;
    const double g = ej > 0 ? std::exp(-front) * -std::expm1(-S) / ej : std::exp(-front) * length;
    front += S;
    G += g;
    w.cumG[j + 1] = G;
  }
  for (int k = 0; k < n; ++k)
  {
    const double collected = w.cumG[w.rank[n + k]] - w.cumG[w.rank[k]];
    M[k] = npMaximum(w.dens[k] * collected, 0.0);
  }
}

double spreadModulate(const float* F, const float* Tau, const float* M1, const float* M2, int n,
  const double* s, double* Fp, SpreadScratch& w)
{
  double sum = 0.0;
  bool finite = true;
  for (int k = 0; k < n; ++k)
  {
    sum += s[k] == 0.0 ? 0.0 : s[k] * Tau[k]; // 0 * inf = 0: a factor 0 removes even opaque bins
    finite = finite && std::isfinite(Tau[k]) && std::isfinite(M1[k]) && std::isfinite(M2[k]);
  }
  const double Tp = std::exp(-sum);
  if (finite)
  {
    w.tau.assign(Tau, Tau + n);
    w.modelS.assign(M1, M1 + n); // the moments, in double, until the extent is known
    w.modelOne.assign(M2, M2 + n);
    w.mu.resize(n);
    w.half.resize(n);
    spreadExtent(w.tau.data(), w.modelS.data(), w.modelOne.data(), n, w.mu.data(), w.half.data());
    spreadModelAttenuation(w.tau.data(), w.mu.data(), w.half.data(), s, n, w.modelS.data(), w);
    w.unit.assign(static_cast<std::size_t>(n), 1.0);
    spreadModelAttenuation(
      w.tau.data(), w.mu.data(), w.half.data(), w.unit.data(), n, w.modelOne.data(), w);
    for (int k = 0; k < n; ++k)
    {
      const double f = F[k];
      const double M1k = w.modelOne[k];
      const double ratio = (M1k > 0 && f > 0) ? f / M1k : 1.0;
      const double weight = s[k] > 0 ? std::min(s[k], 1.0 / s[k]) : 0.0;
      Fp[k] = w.modelS[k] * std::pow(ratio, weight);
    }
  }
  else
  {
    for (int k = 0; k < n; ++k)
    {
      Fp[k] = s[k] > 0 ? static_cast<double>(F[k]) : 0.0;
    }
  }
  double total = 0.0;
  for (int k = 0; k < n; ++k)
  {
    total += Fp[k];
  }
  const double rescale = total > 0 ? (1.0 - Tp) / total : 0.0;
  for (int k = 0; k < n; ++k)
  {
    Fp[k] *= rescale;
  }
  return Tp;
}
}
