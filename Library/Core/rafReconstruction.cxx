#include "rafReconstruction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace raf
{
namespace
{
constexpr double Inf = std::numeric_limits<double>::infinity();
/// Largest opacity turned into an optical depth (raf.modulation.MAX_OPACITY).
constexpr double MaxOpacity = 1.0 - 1e-6;
/// Points per bin for the mean optical depth (raf.modulation._BIN_SAMPLES).
constexpr int BinSamples = 33;

/// s * tau with 0 * inf = 0: a factor 0 makes even an opaque layer transparent.
inline double scaled(double tau, double s)
{
  return s == 0.0 ? 0.0 : s * tau;
}

/// Optical depth -ln(1 - A_p) of each layer of a front-to-back ordered RAF (`Fs` in that order):
/// A_p = F_p / (T + sum_{j >= p} F_j), clamped to [0, 1]; 0 for a layer no light reached.
void layerDepths(const double* Fs, double T, int n, double* tau)
{
  double reach = T;
  for (int p = n - 1; p >= 0; --p)
  {
    reach += Fs[p];
    const double A = reach > 0.0 ? std::min(1.0, std::max(0.0, Fs[p] / reach)) : 0.0;
    tau[p] = -std::log1p(-A);
  }
}

/// Front-to-back composition of layers of optical depth `tau` (n): F_p and the returned T.
double compose(const double* tau, int n, double* F)
{
  double front = 0.0;
  for (int p = 0; p < n; ++p)
  {
    F[p] = std::exp(-front) * -std::expm1(-tau[p]);
    front += tau[p];
  }
  return std::exp(-front);
}

/// Bins sorted by mean depth D/F, bins with F = 0 last, ties in bin order.
void depthOrder(const float* F, const float* D, int n, std::vector<int>& order)
{
  order.resize(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  auto z = [&](int k) { return F[k] > 0.0f ? static_cast<double>(D[k]) / F[k] : Inf; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return z(a) < z(b); });
}

double exactTransmittance(const float* Tau, const double* s, int n)
{
  double sum = 0.0;
  for (int k = 0; k < n; ++k)
  {
    sum += scaled(Tau[k], s[k]);
  }
  return std::exp(-sum);
}

/// The layer model in `order` (methods layers and depth).
double layers(const RafPixel& p, int n, const double* s, const std::vector<int>* order,
  double* Fp, ModulationScratch& w)
{
  w.a.resize(n);
  w.b.resize(n);
  w.c.resize(n);
  for (int q = 0; q < n; ++q)
  {
    w.a[q] = p.F[order ? (*order)[q] : q];
  }
  layerDepths(w.a.data(), p.T, n, w.b.data());
  for (int q = 0; q < n; ++q)
  {
    w.b[q] = scaled(w.b[q], s[order ? (*order)[q] : q]);
  }
  const double T = compose(w.b.data(), n, w.c.data());
  for (int q = 0; q < n; ++q)
  {
    Fp[order ? (*order)[q] : q] = w.c[q];
  }
  return T;
}

/// Method consistent (raf.consistent.modulate), one pixel.
double consistent(const RafPixel& p, int n, const double* s, double* Fp, ModulationScratch& w)
{
  depthOrder(p.F, p.D, n, w.order);
  const std::vector<int>& order = w.order;
  w.a.resize(n);     // F sorted
  w.b.resize(n);     // layer depths, then visible
  w.c.resize(n);     // hidden
  w.d.resize(2 * n); // scaled depths of the model
  w.e.resize(2 * n); // model attenuation
  w.f.resize(n);     // M(s), unsorted
  w.g.resize(n);     // M(1), unsorted
  for (int q = 0; q < n; ++q)
  {
    w.a[q] = p.F[order[q]];
  }
  layerDepths(w.a.data(), p.T, n, w.b.data());
  for (int q = 0; q < n; ++q)
  {
    const double total = p.Tau[order[q]];
    const double visible = std::min(w.b[q], total);
    w.b[q] = visible;
    w.c[q] = visible == total ? 0.0 : total - visible; // inf - inf is 0, not NaN
  }
  auto model = [&](bool unit, std::vector<double>& out)
  {
    for (int q = 0; q < n; ++q)
    {
      const double f = unit ? 1.0 : s[order[q]];
      w.d[q] = scaled(w.b[q], f);
      w.d[n + q] = scaled(w.c[q], f);
    }
    compose(w.d.data(), 2 * n, w.e.data());
    for (int q = 0; q < n; ++q)
    {
      out[order[q]] = w.e[q] + w.e[n + q];
    }
  };
  model(false, w.f);
  model(true, w.g);
  for (int k = 0; k < n; ++k)
  {
    const double tau = p.Tau[k];
    double own = s[k];
    if (tau > 0.0)
    {
      own = std::expm1(-scaled(tau, s[k])) / std::expm1(-tau);
    }
    if (std::isnan(own))
    {
      own = 1.0;
    }
    const double weight = std::min(1.0, own);
    Fp[k] = std::max(0.0, w.f[k] + weight * (p.F[k] - w.g[k]));
  }
  return exactTransmittance(p.Tau, s, n);
}

double opticalDepth(double a)
{
  return -std::log1p(-std::min(MaxOpacity, std::max(0.0, a)));
}

double evaluate(const std::vector<std::array<double, 2>>& pts, double v)
{
  if (!(v > pts.front()[0]))
  {
    return pts.front()[1];
  }
  if (v >= pts.back()[0])
  {
    return pts.back()[1];
  }
  const auto it = std::upper_bound(pts.begin(), pts.end(), v,
    [](double x, const std::array<double, 2>& q) { return x < q[0]; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  return a[1] + (v - a[0]) / (b[0] - a[0]) * (b[1] - a[1]);
}
}

ModulationMethod resolveMethod(ModulationMethod m, bool hasD, bool hasTau)
{
  if (m == ModulationMethod::Auto)
  {
    return hasD && hasTau ? ModulationMethod::Consistent
                          : (hasD ? ModulationMethod::Depth : ModulationMethod::Layers);
  }
  if ((m == ModulationMethod::Depth || m == ModulationMethod::Consistent) && !hasD)
  {
    throw std::invalid_argument(std::string("opacity modulation method '") + methodName(m) +
      "' needs the depth_moment channel, which the RAF does not hold (generate it with "
      "ComputeDepthMoment, or raf_generate.py --channels depth)");
  }
  if (m == ModulationMethod::Consistent && !hasTau)
  {
    throw std::invalid_argument("opacity modulation method 'consistent' needs the optical_depth "
                                "channel, which the RAF does not hold (generate it with "
                                "ComputeOpticalDepth, or raf_generate.py --channels depth,tau)");
  }
  return m;
}

const char* methodName(ModulationMethod m)
{
  switch (m)
  {
    case ModulationMethod::Layers:
      return "layers";
    case ModulationMethod::Depth:
      return "depth";
    case ModulationMethod::Consistent:
      return "consistent";
    case ModulationMethod::Layered:
      return "layered";
    default:
      return "auto";
  }
}

double modulate(const RafPixel& p, int n, const double* s, ModulationMethod method, double* Fp,
  ModulationScratch& scratch)
{
  switch (method)
  {
    case ModulationMethod::Layers:
      return layers(p, n, s, nullptr, Fp, scratch);
    case ModulationMethod::Depth:
    {
      depthOrder(p.F, p.D, n, scratch.order);
      const double T = layers(p, n, s, &scratch.order, Fp, scratch);
      return p.Tau ? exactTransmittance(p.Tau, s, n) : T;
    }
    case ModulationMethod::Consistent:
      return consistent(p, n, s, Fp, scratch);
    default:
      throw std::invalid_argument("modulate: the method must be resolved first");
  }
}

double modulateLayers(const RafPixel* layers, int count, int n, const double* s,
  ModulationMethod inner, double* Fp, double* Fl, ModulationScratch& scratch)
{
  if (inner == ModulationMethod::Auto || inner == ModulationMethod::Layered || count < 1)
  {
    throw std::invalid_argument("modulateLayers: needs layers and a single-interval method");
  }
  auto interval = [&](const RafPixel& p, double* out)
  {
    return p.Tau && p.M1 && p.M2 ? spreadModulate(p.F, p.Tau, p.M1, p.M2, n, s, out, scratch.spread)
                                 : modulate(p, n, s, inner, out, scratch);
  };
  double Tp = interval(layers[0], Fp);
  for (int l = 1; l < count; ++l)
  {
    const double t = interval(layers[l], Fl);
    for (int k = 0; k < n; ++k)
    {
      Fp[k] += Tp * Fl[k];
    }
    Tp *= t;
  }
  return Tp;
}

std::vector<double> opacityScaleFromOpacity(const std::vector<std::array<double, 2>>& oldPoints,
  const std::vector<std::array<double, 2>>& newPoints, int bins, const double range[2])
{
  if (oldPoints.empty() || newPoints.empty())
  {
    throw std::invalid_argument("opacity factors from a new opacity function need the RAF's "
                                "opacity and the new one, each with at least one point");
  }
  std::vector<double> s(static_cast<std::size_t>(bins), 1.0);
  const double s0 = range[0], s1 = range[1];
  const double step = (s1 - s0) / bins;
  for (int k = 0; k < bins; ++k)
  {
    const double c = s0 + (k + 0.5) * step;
    const double tOld = opticalDepth(evaluate(oldPoints, c));
    const double tNew = opticalDepth(evaluate(newPoints, c));
    if (tOld > 0.0)
    {
      s[k] = tNew / tOld;
      continue;
    }
    const double e0 = s0 + k * step, e1 = k + 1 == bins ? s1 : s0 + (k + 1) * step;
    double mOld = 0.0, mNew = 0.0;
    for (int i = 0; i < BinSamples; ++i)
    {
      const double v = e0 + (e1 - e0) * i / (BinSamples - 1.0);
      mOld += opticalDepth(evaluate(oldPoints, v));
      mNew += opticalDepth(evaluate(newPoints, v));
    }
    if (mOld > 0.0)
    {
      s[k] = mNew / mOld; // the means' ratio: the common 1/BinSamples cancels
    }
  }
  return s;
}
}
