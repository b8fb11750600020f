#include "rafTransferFunction.h"

#include <cctype>
#include <sstream>
#include <string>
#include <stdexcept>

namespace raf
{
template <int Dim>
PiecewiseLinear<Dim>::PiecewiseLinear(std::vector<double> xs, std::vector<Value> values)
  : X(std::move(xs))
  , Y(std::move(values))
{
  if (this->X.empty() || this->X.size() != this->Y.size())
  {
    throw std::invalid_argument("a transfer function needs at least one control point");
  }
  for (std::size_t i = 0; i < this->X.size(); ++i)
  {
    if (!std::isfinite(this->X[i]))
    {
      throw std::invalid_argument("transfer function control point positions must be finite");
    }
    if (i > 0 && this->X[i] < this->X[i - 1])
    {
      std::ostringstream msg;
      msg << "transfer function control points must be sorted by value: point " << i << " ("
          << this->X[i] << ") comes after " << this->X[i - 1];
      throw std::invalid_argument(msg.str());
    }
    for (int c = 0; c < Dim; ++c)
    {
      if (!(this->Y[i][c] >= 0.0 && this->Y[i][c] <= 1.0))
      {
        std::ostringstream msg;
        msg << "transfer function value " << this->Y[i][c] << " at control point " << i
            << " is outside [0, 1]";
        throw std::invalid_argument(msg.str());
      }
    }
  }
  // Two points at the same position make a step; the evaluator needs x1 > x0 within a segment,
  // which upper_bound guarantees because it never selects a zero-width segment.
}

template class PiecewiseLinear<1>;
template class PiecewiseLinear<3>;

OpacityFunction::OpacityFunction(const std::vector<std::array<double, 2>>& points)
{
  std::vector<double> xs;
  std::vector<PiecewiseLinear<1>::Value> ys;
  for (const auto& p : points)
  {
    xs.push_back(p[0]);
    ys.push_back({ p[1] });
  }
  this->F = PiecewiseLinear<1>(std::move(xs), std::move(ys));
}

std::vector<std::array<double, 2>> OpacityFunction::points() const
{
  std::vector<std::array<double, 2>> out;
  for (std::size_t i = 0; i < this->F.xs().size(); ++i)
  {
    out.push_back({ this->F.xs()[i], this->F.values()[i][0] });
  }
  return out;
}

ColorFunction ColorFunction::piecewise(std::vector<double> xs, std::vector<RGB> rgb)
{
  ColorFunction c;
  c.F = PiecewiseLinear<3>(std::move(xs), std::move(rgb));
  return c;
}

ColorFunction ColorFunction::piecewise(
  std::vector<double> xs, std::vector<RGB> rgb, ColorSpace space, bool hsvWrap)
{
  if (space == ColorSpace::RGB || xs.size() < 2 || xs.size() != rgb.size())
  {
    return piecewise(std::move(xs), std::move(rgb));
  }
  constexpr int Samples = 256;
  std::vector<double> dx{ xs[0] };
  std::vector<RGB> dc{ rgb[0] };
  for (std::size_t i = 0; i + 1 < xs.size(); ++i)
  {
    if (!(xs[i + 1] > xs[i]))
    {
      dx.push_back(xs[i + 1]); // a step stays a step
      dc.push_back(rgb[i + 1]);
      continue;
    }
    for (int j = 1; j <= Samples; ++j)
    {
      const double t = static_cast<double>(j) / Samples;
      dx.push_back(j == Samples ? xs[i + 1] : xs[i] + (xs[i + 1] - xs[i]) * t);
      RGB c = j == Samples ? rgb[i + 1] : interpolateColor(space, rgb[i], rgb[i + 1], t, hsvWrap);
      for (double& v : c)
      {
        v = std::min(1.0, std::max(0.0, v));
      }
      dc.push_back(c);
    }
  }
  return piecewise(std::move(dx), std::move(dc));
}

ColorSpace colorSpaceNamed(const std::string& name)
{
  std::string lower;
  for (char ch : name)
  {
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  }
  if (lower == "rgb")
  {
    return ColorSpace::RGB;
  }
  if (lower == "hsv")
  {
    return ColorSpace::HSV;
  }
  if (lower == "lab")
  {
    return ColorSpace::Lab;
  }
  if (lower == "diverging")
  {
    return ColorSpace::Diverging;
  }
  throw std::invalid_argument("colour space '" + name +
    "' is not supported; use one of RGB, HSV, Lab, Diverging");
}

ColorFunction ColorFunction::perBin(std::vector<RGB> binColors)
{
  if (binColors.empty())
  {
    throw std::invalid_argument("a per-bin colour table needs at least one colour");
  }
  for (const auto& c : binColors)
  {
    for (double v : c)
    {
      if (!(v >= 0.0 && v <= 1.0))
      {
        throw std::invalid_argument("bin colours must lie in [0, 1]");
      }
    }
  }
  ColorFunction c;
  c.BinColors = std::move(binColors);
  return c;
}
}
