// Classification tables for the ray marcher: per scalar value, the sample's corrected (and
// bin-modulated) opacity alpha, its optical depth tau and its bin (sections 4, 5 and 9 of the RAF
// conventions), tabulated once per render so that classifying a sample costs a few multiply-adds
// instead of a search over the opacity function's points, a log and an exp.
//
// Accuracy (docs/conventions.md, "Classification tables"): the value range [s0, s1] of the bins is
// cut into Cells equal cells. Inside a cell that holds no opacity control point, a(v) is linear,
// so alpha(v) = 1 - (1 - a(v))^q and tau(v) = -q ln(1 - a(v)) (q = dt/u times the bin's opacity
// scale) are smooth; they are replaced by the quadratic through their exact values at the cell's
// ends and middle. The interpolation error of that quadratic is at most
//   max|g'''| / 6 * max_f |f (f - 1/2) (f - 1)| = max|g'''| * sqrt(3) / 216
// (g as a function of the position f in the cell), which the table bounds per cell from the
// closed forms of the third derivatives; a cell whose bound exceeds Tolerance (1e-10 per sample,
// for alpha and for tau), or that holds a control point or an opacity of 1, is evaluated with the
// exact formulas instead. The bin comes from the table only where every value that can map to the
// cell has the same bin; near a bin edge it is computed with the contract's formula. Values
// outside [s0, s1], and NaN, take the exact path. A cell on which alpha is 0 for every value is
// marked so: the marcher skips such samples, and the min-max grid skips whole regions of them.
#ifndef rafClassification_h
#define rafClassification_h

#include "rafBins.h"
#include "rafTransferFunction.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

/// The marcher's per-sample helpers must be inlined into its loops (GCC otherwise keeps some out
/// of line once the loops grow, a call per sample).
#if defined(__GNUC__)
#define RAF_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define RAF_ALWAYS_INLINE inline
#endif

namespace raf
{
class ClassificationTable
{
public:
  static constexpr int Cells = 4096;
  static constexpr double Tolerance = 1e-10;

  /// scale: opacity modulation per bin (empty = none), as Renderer::setBinOpacityScale.
  ClassificationTable(const OpacityFunction& opacity, const OpacityCorrection& correction,
    const BinSpec& bins, const std::vector<double>& scale);

  /// Classifies a sample value: its alpha >= 0, its bin and, when wantTau, its optical depth.
  /// Returns false when the sample certainly contributes nothing (NaN, or alpha 0 found on a slow
  /// path); true with alpha = 0 (and tau = 0) is possible and equally harmless.
  RAF_ALWAYS_INLINE bool classify(double v, bool wantTau, double& alpha, double& tau, int& bin) const
  {
    int cell;
    double f;
    return this->classify(v, wantTau, alpha, tau, bin, cell, f);
  }

  /// As classify, also giving the value's cell of the table and its position f in [0, 1) there
  /// (cell -1 for values outside [s0, s1] and NaN), so that a table on the same cells (DVR's
  /// ColorTable) need not locate the value again.
  RAF_ALWAYS_INLINE bool classify(
    double v, bool wantTau, double& alpha, double& tau, int& bin, int& cell, double& f) const
  {
    const double w = (v - this->S0) * this->InvH;
    cell = -1;
    f = 0.0;
    if (w >= 0.0 && w < Cells) // false for NaN and for values outside [s0, s1]
    {
      const int j = static_cast<int>(w);
      cell = j;
      f = w - j;
      const Cell& c = this->Table[static_cast<std::size_t>(j)];
      if (c.kind <= Smooth)
      {
        // also a Zero cell, whose coefficients are 0: alpha = 0 adds nothing and keeps T, so
        // the hot path has no branch on the sample's opacity
        alpha = std::max(0.0, c.a0 + f * (c.a1 + f * c.a2));
        bin = c.bin;
        if (wantTau)
        {
          const TauCell& t = this->Tau[static_cast<std::size_t>(j)];
          tau = t.t0 + f * (t.t1 + f * t.t2);
        }
        return true;
      }
      if (c.kind == SmoothExactBin)
      {
        alpha = std::max(0.0, c.a0 + f * (c.a1 + f * c.a2));
        bin = this->Bins(v);
        if (wantTau)
        {
          const TauCell& t = this->Tau[static_cast<std::size_t>(j)];
          tau = t.t0 + f * (t.t1 + f * t.t2);
        }
        return alpha > 0.0;
      }
    }
    if (std::isnan(v))
    {
      return false; // conventions section 4: a NaN value contributes alpha = 0
    }
    const SampleOpacity s = this->exact(v, bin);
    alpha = s.alpha;
    tau = s.tau;
    return s.alpha > 0.0;
  }

  /// The contract's formulas, evaluated directly (v not NaN).
  SampleOpacity exact(double v, int& bin) const;

  /// True when every value in [lo, hi] (either may be infinite) has alpha = 0, also allowing for
  /// the rounding of trilinear interpolation between values in that range. Conservative: false
  /// means "maybe not". lo > hi (no values) is empty.
  RAF_ALWAYS_INLINE bool zeroOn(double lo, double hi) const
  {
    if (lo > hi)
    {
      return true;
    }
    const double wlo = (lo - this->S0) * this->InvH, whi = (hi - this->S0) * this->InvH;
    if (!(wlo >= 1.0) && !this->ZeroBelow)
    {
      return false;
    }
    if (!(whi < Cells - 1.0) && !this->ZeroAbove)
    {
      return false;
    }
    // one cell of padding on each side covers the rounding of the interpolated values
    const int jlo = wlo >= 1.0 ? static_cast<int>(wlo) - 1 : 0;
    const int jhi = whi < Cells - 1.0 ? static_cast<int>(whi) + 1 : Cells - 1;
    if (jlo > jhi)
    {
      return true;
    }
    return this->NonZeroPrefix[static_cast<std::size_t>(jhi) + 1] ==
      this->NonZeroPrefix[static_cast<std::size_t>(jlo)];
  }

  /// The largest interpolation-error bound of the cells that use the quadratic (<= Tolerance),
  /// and how many cells take the exact path; for the documentation and the tests.
  double maxErrorBound() const { return this->MaxBound; }
  int exactCells() const { return this->ExactCount; }

private:
  enum Kind : std::int32_t
  {
    Zero = 0,           ///< alpha = 0 for every value of the cell
    Smooth = 1,         ///< quadratic alpha (and tau), bin from the table
    SmoothExactBin = 2, ///< quadratic alpha (and tau), bin from the contract's formula
    Exact = 3           ///< everything from the contract's formulas
  };
  struct Cell
  {
    double a0, a1, a2;
    std::int32_t bin;
    std::int32_t kind;
  };
  struct TauCell
  {
    double t0, t1, t2;
  };

  SampleOpacity exactOpacity(double v, int bin) const;
  bool opacityZeroOn(double lo, double hi) const;
  bool scalesZeroOn(double lo, double hi) const;

  OpacityFunction Opacity;
  OpacityCorrection Correction;
  BinSpec Bins;
  std::vector<double> Scale;
  double S0, InvH;
  std::vector<Cell> Table;
  std::vector<TauCell> Tau;
  std::vector<std::int32_t> NonZeroPrefix;
  bool ZeroBelow = false, ZeroAbove = false;
  double MaxBound = 0.0;
  int ExactCount = 0;
};

/// Tabulated piecewise-linear colour for DVR: linear inside each cell that holds no colour control
/// point (there the colour function is linear, so the table is exact up to rounding), the exact
/// function elsewhere and outside [s0, s1].
class ColorTable
{
public:
  ColorTable(const PiecewiseLinear<3>& color, const BinSpec& bins);

  RAF_ALWAYS_INLINE void operator()(double v, double rgb[3]) const
  {
    const double w = (v - this->S0) * this->InvH;
    const bool inside = w >= 0.0 && w < ClassificationTable::Cells; // false for NaN
    const int j = inside ? static_cast<int>(w) : -1;
    this->atCell(j, inside ? w - j : 0.0, v, rgb);
  }

  /// The colour of value v given its cell and position there, as ClassificationTable::classify
  /// found them on the same cells (cell -1: outside the table): the same floats as operator().
  RAF_ALWAYS_INLINE void atCell(int cell, double f, double v, double rgb[3]) const
  {
    if (cell >= 0)
    {
      const Cell& c = this->Table[static_cast<std::size_t>(cell)];
      if (c.exact == 0)
      {
        for (int i = 0; i < 3; ++i)
        {
          rgb[i] = c.c0[i] + f * c.dc[i];
        }
        return;
      }
    }
    const PiecewiseLinear<3>::Value c = this->Color(v);
    rgb[0] = c[0];
    rgb[1] = c[1];
    rgb[2] = c[2];
  }

private:
  struct Cell
  {
    double c0[3];
    double dc[3];
    std::int64_t exact;
  };
  PiecewiseLinear<3> Color;
  double S0, InvH;
  std::vector<Cell> Table;
};
}

#endif
