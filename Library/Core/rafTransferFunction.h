// Transfer functions of the RAF conventions: piecewise-linear opacity a(v) clamped outside its
// control points (section 4), its correction for the sample distance, and colour functions for
// ground-truth DVR.
#ifndef rafTransferFunction_h
#define rafTransferFunction_h

#include "rafColorSpace.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace raf
{
/// Piecewise-linear function of one scalar through control points (x, y...), with Dim values per
/// point, constant beyond the first and last point. Throws std::invalid_argument on no points,
/// unsorted or non-finite x, or values outside [0, 1].
template <int Dim>
class PiecewiseLinear
{
public:
  using Value = std::array<double, Dim>;
  PiecewiseLinear() = default;
  PiecewiseLinear(std::vector<double> xs, std::vector<Value> values);

  Value operator()(double v) const
  {
    const std::size_t n = this->X.size();
    if (!(v > this->X[0])) // also takes -inf; NaN is filtered by the caller
    {
      return this->Y[0];
    }
    if (v >= this->X[n - 1])
    {
      return this->Y[n - 1];
    }
    // first control point strictly greater than v: segment [i-1, i]
    const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(this->X.begin(), this->X.end(), v) - this->X.begin());
    const double x0 = this->X[i - 1], x1 = this->X[i];
    const double w = (v - x0) / (x1 - x0);
    Value out;
    for (int c = 0; c < Dim; ++c)
    {
      out[c] = this->Y[i - 1][c] + w * (this->Y[i][c] - this->Y[i - 1][c]);
    }
    return out;
  }

  const std::vector<double>& xs() const { return this->X; }
  const std::vector<Value>& values() const { return this->Y; }
  bool empty() const { return this->X.empty(); }

private:
  std::vector<double> X;
  std::vector<Value> Y;
};

/// a(v) of the conventions, with the opacity correction for the sample distance.
class OpacityFunction
{
public:
  OpacityFunction() = default;
  /// points: (v, a) pairs.
  explicit OpacityFunction(const std::vector<std::array<double, 2>>& points);

  double operator()(double v) const { return this->F(v)[0]; }
  const PiecewiseLinear<1>& function() const { return this->F; }
  std::vector<std::array<double, 2>> points() const;

private:
  PiecewiseLinear<1> F;
};

/// Opacity and optical depth of one sample: alpha = 1 - (1 - a)^(dt/u), tau = -ln(1 - alpha).
struct SampleOpacity
{
  double alpha;
  double tau;
};

/// The correction exponent dt / u is fixed per render; precomputing it keeps the per-sample work
/// to one log and one exp.
class OpacityCorrection
{
public:
  OpacityCorrection(double sampleDistance, double unitDistance)
    : Ratio(sampleDistance / unitDistance)
  {
  }
  SampleOpacity operator()(double a) const
  {
    if (!(a > 0.0))
    {
      return { 0.0, 0.0 };
    }
    if (a >= 1.0)
    {
      return { 1.0, std::numeric_limits<double>::infinity() };
    }
    const double tau = -this->Ratio * std::log1p(-a);
    return { -std::expm1(-tau), tau };
  }
  double ratio() const { return this->Ratio; }

private:
  double Ratio;
};

/// Opacity modulation (contract section 9): the optical depth of a sample scaled by s >= 0, so
/// alpha' = 1 - (1 - alpha)^s. s = 0 removes the sample, and an opaque sample stays opaque for
/// any s > 0.
inline SampleOpacity scaleOpticalDepth(const SampleOpacity& o, double s)
{
  if (s == 1.0)
  {
    return o;
  }
  if (!(s > 0.0) || o.tau == 0.0)
  {
    return { 0.0, 0.0 };
  }
  if (o.tau == std::numeric_limits<double>::infinity())
  {
    return o;
  }
  const double tau = s * o.tau;
  return { -std::expm1(-tau), tau };
}

/// Colour for ground-truth DVR: a piecewise-linear RGB function of the value, or one constant
/// colour per bin (with which reconstruction from the RAF equals DVR exactly).
class ColorFunction
{
public:
  using RGB = std::array<double, 3>;
  static ColorFunction piecewise(std::vector<double> xs, std::vector<RGB> rgb);
  /// Points interpolated in `space` as vtkColorTransferFunction does (a ParaView preset's
  /// ColorSpace): for any space but RGB the function is sampled 256 times per interval into
  /// RGB points, so evaluation stays one piecewise-linear lookup (error far below 1/255).
  static ColorFunction piecewise(
    std::vector<double> xs, std::vector<RGB> rgb, ColorSpace space, bool hsvWrap = false);
  static ColorFunction perBin(std::vector<RGB> binColors);

  bool isPerBin() const { return !this->BinColors.empty(); }
  RGB ofValue(double v) const { return this->F(v); }
  const RGB& ofBin(int k) const { return this->BinColors[static_cast<std::size_t>(k)]; }
  std::size_t binCount() const { return this->BinColors.size(); }
  const PiecewiseLinear<3>& function() const { return this->F; }

private:
  PiecewiseLinear<3> F;
  std::vector<RGB> BinColors;
};
}

#endif
