#include "rafClassification.h"

#include <algorithm>
#include <cfloat>
#include <limits>

namespace raf
{
namespace
{
/// sqrt(3) / 216: max over f in [0, 1] of |f (f - 1/2) (f - 1)| / 3!, the factor of the
/// interpolation-error bound of the quadratic through f = 0, 1/2, 1.
constexpr double QuadraticErrorFactor = 0.0080187537387448;

/// How far outside its cell a value can still be mapped to it by the rounding of (v - s0) / h.
double roundingMargin(double s0, double s1, double h)
{
  return 1e-6 * h + 8.0 * DBL_EPSILON * std::max({ std::abs(s0), std::abs(s1), h });
}

/// True when a control point of f lies in [lo, hi].
template <int Dim>
bool controlPointIn(const PiecewiseLinear<Dim>& f, double lo, double hi)
{
  const auto& xs = f.xs();
  const auto it = std::lower_bound(xs.begin(), xs.end(), lo);
  return it != xs.end() && *it <= hi;
}
}

ClassificationTable::ClassificationTable(const OpacityFunction& opacity,
  const OpacityCorrection& correction, const BinSpec& bins, const std::vector<double>& scale)
  : Opacity(opacity)
  , Correction(correction)
  , Bins(bins)
  , Scale(scale)
  , S0(bins.s0())
  , InvH(Cells / (bins.s1() - bins.s0()))
  , Table(Cells)
  , Tau(Cells)
  , NonZeroPrefix(Cells + 1, 0)
{
  const double s0 = bins.s0(), s1 = bins.s1();
  const double h = (s1 - s0) / Cells;
  const double margin = roundingMargin(s0, s1, h);
  const double inf = std::numeric_limits<double>::infinity();
  this->ZeroBelow = this->opacityZeroOn(-inf, s0 + margin) || this->scalesZeroOn(-inf, s0 + margin);
  this->ZeroAbove = this->opacityZeroOn(s1 - margin, inf) || this->scalesZeroOn(s1 - margin, inf);

  for (int j = 0; j < Cells; ++j)
  {
    Cell& c = this->Table[static_cast<std::size_t>(j)];
    TauCell& t = this->Tau[static_cast<std::size_t>(j)];
    c = Cell{ 0.0, 0.0, 0.0, 0, Exact };
    t = TauCell{ 0.0, 0.0, 0.0 };
    const double x0 = s0 + j * h, x1 = s0 + (j + 1) * h, xm = s0 + (j + 0.5) * h;
    const double lo = x0 - margin, hi = x1 + margin;
    NonZeroPrefix[static_cast<std::size_t>(j) + 1] = NonZeroPrefix[static_cast<std::size_t>(j)];
    if (this->opacityZeroOn(lo, hi) || this->scalesZeroOn(lo, hi))
    {
      c.kind = Zero;
      continue;
    }
    ++NonZeroPrefix[static_cast<std::size_t>(j) + 1];
    const int b0 = bins(lo), b1 = bins(hi);
    c.bin = b0;
    bool scalesAgree = true;
    for (int k = b0 + 1; k <= b1 && !this->Scale.empty(); ++k)
    {
      scalesAgree = scalesAgree && this->Scale[static_cast<std::size_t>(k)] == this->Scale[static_cast<std::size_t>(b0)];
    }
    if (controlPointIn(opacity.function(), lo, hi) || !scalesAgree)
    {
      ++this->ExactCount;
      continue;
    }
    // a(v) is linear on the cell: bound the third derivatives of alpha and tau in f.
    const double aLo = opacity(x0), aHi = opacity(x1);
    const double amin = std::min(aLo, aHi), amax = std::max(aLo, aHi);
    const double da3 = std::pow(std::abs(aHi - aLo), 3);
    const double q =
      correction.ratio() * (this->Scale.empty() ? 1.0 : this->Scale[static_cast<std::size_t>(b0)]);
    double bound = inf;
    if (amax < 1.0)
    {
      const double e = q - 3.0;
      const double alpha3 = std::abs(q * (q - 1.0) * (q - 2.0)) *
        std::max(std::pow(1.0 - amin, e), std::pow(1.0 - amax, e)) * da3;
      const double tau3 = 2.0 * q / std::pow(1.0 - amax, 3) * da3;
      bound = QuadraticErrorFactor * std::max(alpha3, tau3);
    }
    if (!(bound <= Tolerance))
    {
      ++this->ExactCount;
      continue;
    }
    this->MaxBound = std::max(this->MaxBound, bound);
    const SampleOpacity g0 = this->exactOpacity(x0, b0), gm = this->exactOpacity(xm, b0),
                        g1 = this->exactOpacity(x1, b0);
    c.a2 = 2.0 * (g1.alpha - 2.0 * gm.alpha + g0.alpha);
    c.a1 = g1.alpha - g0.alpha - c.a2;
    c.a0 = g0.alpha;
    t.t2 = 2.0 * (g1.tau - 2.0 * gm.tau + g0.tau);
    t.t1 = g1.tau - g0.tau - t.t2;
    t.t0 = g0.tau;
    c.kind = b0 == b1 ? Smooth : SmoothExactBin;
  }
}

SampleOpacity ClassificationTable::exactOpacity(double v, int bin) const
{
  SampleOpacity s = this->Correction(this->Opacity(v));
  if (!this->Scale.empty())
  {
    s = scaleOpticalDepth(s, this->Scale[static_cast<std::size_t>(bin)]);
  }
  return s;
}

SampleOpacity ClassificationTable::exact(double v, int& bin) const
{
  bin = this->Bins(v);
  return this->exactOpacity(v, bin);
}

bool ClassificationTable::opacityZeroOn(double lo, double hi) const
{
  if (this->Opacity(lo) != 0.0 || this->Opacity(hi) != 0.0)
  {
    return false;
  }
  const auto& xs = this->Opacity.function().xs();
  const auto& ys = this->Opacity.function().values();
  for (auto it = std::lower_bound(xs.begin(), xs.end(), lo); it != xs.end() && *it <= hi; ++it)
  {
    if (ys[static_cast<std::size_t>(it - xs.begin())][0] != 0.0)
    {
      return false;
    }
  }
  return true;
}

bool ClassificationTable::scalesZeroOn(double lo, double hi) const
{
  if (this->Scale.empty())
  {
    return false;
  }
  for (int k = this->Bins(lo); k <= this->Bins(hi); ++k)
  {
    if (this->Scale[static_cast<std::size_t>(k)] != 0.0)
    {
      return false;
    }
  }
  return true;
}

ColorTable::ColorTable(const PiecewiseLinear<3>& color, const BinSpec& bins)
  : Color(color)
  , S0(bins.s0())
  , InvH(ClassificationTable::Cells / (bins.s1() - bins.s0()))
  , Table(static_cast<std::size_t>(ClassificationTable::Cells))
{
  const double s0 = bins.s0(), s1 = bins.s1();
  const double h = (s1 - s0) / ClassificationTable::Cells;
  const double margin = roundingMargin(s0, s1, h);
  for (int j = 0; j < ClassificationTable::Cells; ++j)
  {
    Cell& c = this->Table[static_cast<std::size_t>(j)];
    const double x0 = s0 + j * h, x1 = s0 + (j + 1) * h;
    c.exact = controlPointIn(color, x0 - margin, x1 + margin) ? 1 : 0;
    const PiecewiseLinear<3>::Value a = color(x0), b = color(x1);
    for (int i = 0; i < 3; ++i)
    {
      c.c0[i] = a[i];
      c.dc[i] = b[i] - a[i];
    }
  }
}
}
