// Uniform scalar bins, section 5 of the RAF conventions.
#ifndef rafBins_h
#define rafBins_h

#include "rafOptions.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace raf
{
constexpr int MaxBins = options::MaxBins; ///< the options table

class BinSpec
{
public:
  BinSpec() = default;
  /// Throws std::invalid_argument unless 1 <= bins <= MaxBins and s0 < s1, both finite.
  BinSpec(int bins, double s0, double s1)
    : N(bins)
    , S0(s0)
    , S1(s1)
  {
    if (bins < 1 || bins > MaxBins)
    {
      std::ostringstream msg;
      msg << "number of bins " << bins << " is outside 1.." << MaxBins;
      throw std::invalid_argument(msg.str());
    }
    if (!std::isfinite(s0) || !std::isfinite(s1) || !(s0 < s1))
    {
      std::ostringstream msg;
      msg << "scalar range [" << s0 << ", " << s1 << "] is empty or inverted: it needs s0 < s1";
      throw std::invalid_argument(msg.str());
    }
  }

  /// bin(v) = clamp(floor((v - s0) / (s1 - s0) * N), 0, N - 1), in this operation order so that
  /// values on bin edges land where the contract puts them. v must not be NaN.
  int operator()(double v) const
  {
    const double q = std::floor((v - this->S0) / (this->S1 - this->S0) * this->N);
    if (!(q > 0.0))
    {
      return 0;
    }
    if (q >= this->N - 1)
    {
      return this->N - 1;
    }
    return static_cast<int>(q);
  }

  int bins() const { return this->N; }
  double s0() const { return this->S0; }
  double s1() const { return this->S1; }
  double center(int k) const { return this->S0 + (k + 0.5) * (this->S1 - this->S0) / this->N; }

private:
  int N = 1;
  double S0 = 0.0, S1 = 1.0;
};
}

#endif
