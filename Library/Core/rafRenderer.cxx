#include "rafRenderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace raf
{
namespace
{
/// Parameter interval [t0, t1] in which the ray is inside the closed box; false when it misses.
bool clipToBox(const Ray& ray, const Box& box, double& t0, double& t1)
{
  t0 = -std::numeric_limits<double>::infinity();
  t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    const double o = ray.origin[a], d = ray.direction[a];
    if (d == 0.0)
    {
      if (o < box.lo[a] || o > box.hi[a])
      {
        return false;
      }
      continue;
    }
    double ta = (box.lo[a] - o) / d, tb = (box.hi[a] - o) / d;
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 && t1 >= 0.0;
}

/// Calls visit(v, t) for every sample m >= 0 of the ray that the owner box holds, front to back.
/// The interval from clipToBox only narrows the candidates (with one sample of slack each side
/// for rounding); ownership itself is decided from the sample's coordinates.
template <typename T, typename Visit>
std::uint64_t marchRay(const GridView<T>& grid, const OwnerBox& owner, const Ray& ray, double dt,
  Visit& visit)
{
  double t0, t1;
  if (!clipToBox(ray, owner.box, t0, t1))
  {
    return 0;
  }
  const double mFirst = std::max(0.0, std::ceil(t0 / dt) - 1.0);
  const double mLast = std::floor(t1 / dt) + 1.0;
  std::uint64_t taken = 0;
  for (double m = mFirst; m <= mLast; m += 1.0)
  {
    const double t = m * dt;
    const Vec3 p(ray.origin.x + t * ray.direction.x, ray.origin.y + t * ray.direction.y,
      ray.origin.z + t * ray.direction.z);
    if (!owner.contains(p))
    {
      continue;
    }
    ++taken;
    visit.sample(grid.sample(p), t);
  }
  return taken;
}

/// What the integrators need of a sample value: its bin and its corrected, possibly
/// bin-modulated opacity. One place, so RAF and DVR see exactly the same samples.
class SampleClassifier
{
public:
  SampleClassifier(const BinSpec& bins, const OpacityFunction& opacity,
    const OpacityCorrection& correction, const std::vector<double>& binScale)
    : Bins(bins)
    , Opacity(opacity)
    , Correction(correction)
    , Scale(binScale.empty() ? nullptr : binScale.data())
  {
  }

  struct Sample
  {
    SampleOpacity opacity;
    int bin;
  };

  Sample operator()(double v) const
  {
    const int k = this->Bins(v);
    SampleOpacity s = this->Correction(this->Opacity(v));
    if (this->Scale)
    {
      s = scaleOpticalDepth(s, this->Scale[k]);
    }
    return { s, k };
  }

private:
  const BinSpec& Bins;
  const OpacityFunction& Opacity;
  const OpacityCorrection& Correction;
  const double* Scale;
};

/// Accumulates F, T, D, Tau of one pixel in double, then stores them as float.
class RafIntegrator
{
public:
  RafIntegrator(const BinSpec& bins, const SampleClassifier& classify, const RafTarget& target)
    : Classify(classify)
    , Target(target)
    , N(bins.bins())
    , F(static_cast<std::size_t>(N), 0.0)
    , D(target.depthMoment ? static_cast<std::size_t>(N) : 0, 0.0)
    , Tau(target.opticalDepth ? static_cast<std::size_t>(N) : 0, 0.0)
  {
  }

  void begin()
  {
    std::fill(this->F.begin(), this->F.end(), 0.0);
    std::fill(this->D.begin(), this->D.end(), 0.0);
    std::fill(this->Tau.begin(), this->Tau.end(), 0.0);
    this->T = 1.0;
  }

  void sample(double v, double t)
  {
    if (std::isnan(v))
    {
      return; // conventions section 4: a NaN value contributes alpha = 0
    }
    const SampleClassifier::Sample c = this->Classify(v);
    const SampleOpacity& s = c.opacity;
    if (s.alpha == 0.0)
    {
      return;
    }
    const int k = c.bin;
    const double w = s.alpha * this->T;
    this->F[k] += w;
    if (!this->D.empty())
    {
      this->D[k] += w * t;
    }
    if (!this->Tau.empty())
    {
      this->Tau[k] += s.tau;
    }
    this->T *= 1.0 - s.alpha;
  }

  void end(std::int64_t pixel)
  {
    const std::int64_t base = pixel * this->N;
    for (int k = 0; k < this->N; ++k)
    {
      this->Target.attenuation[base + k] = static_cast<float>(this->F[k]);
    }
    this->Target.transmittance[pixel] = static_cast<float>(this->T);
    if (!this->D.empty())
    {
      for (int k = 0; k < this->N; ++k)
      {
        this->Target.depthMoment[base + k] = static_cast<float>(this->D[k]);
      }
    }
    if (!this->Tau.empty())
    {
      for (int k = 0; k < this->N; ++k)
      {
        this->Target.opticalDepth[base + k] = static_cast<float>(this->Tau[k]);
      }
    }
  }

private:
  const SampleClassifier& Classify;
  const RafTarget& Target;
  const int N;
  std::vector<double> F, D, Tau;
  double T = 1.0;
};

/// Front-to-back emission-absorption with premultiplied colour, over the same samples.
class DvrIntegrator
{
public:
  DvrIntegrator(const ColorFunction& color, const SampleClassifier& classify, const DvrTarget& target)
    : Color(color)
    , Classify(classify)
    , Target(target)
  {
  }

  void begin()
  {
    this->C[0] = this->C[1] = this->C[2] = 0.0;
    this->T = 1.0;
  }

  void sample(double v, double)
  {
    if (std::isnan(v))
    {
      return;
    }
    const SampleClassifier::Sample cls = this->Classify(v);
    const SampleOpacity& s = cls.opacity;
    if (s.alpha == 0.0)
    {
      return;
    }
    const ColorFunction::RGB c =
      this->Color.isPerBin() ? this->Color.ofBin(cls.bin) : this->Color.ofValue(v);
    const double w = s.alpha * this->T;
    for (int i = 0; i < 3; ++i)
    {
      this->C[i] += w * c[i];
    }
    this->T *= 1.0 - s.alpha;
  }

  void end(std::int64_t pixel)
  {
    for (int i = 0; i < 3; ++i)
    {
      this->Target.rgb[3 * pixel + i] = static_cast<float>(this->C[i]);
    }
    this->Target.transmittance[pixel] = static_cast<float>(this->T);
  }

private:
  const ColorFunction& Color;
  const SampleClassifier& Classify;
  const DvrTarget& Target;
  double C[3] = { 0, 0, 0 };
  double T = 1.0;
};

template <typename T, typename Integrator>
std::uint64_t marchRows(const RayCamera& camera, const BlockData& block, double dt,
  bool bottomUp, int rowBegin, int rowEnd, int colBegin, int colEnd, Integrator& integrator)
{
  const GridView<T> grid(static_cast<const T*>(block.values), block.grid);
  const int W = camera.width(), H = camera.height();
  std::uint64_t taken = 0;
  for (int y = rowBegin; y < rowEnd; ++y)
  {
    const std::int64_t row = bottomUp ? (H - 1 - y) : y;
    for (int x = colBegin; x < colEnd; ++x)
    {
      integrator.begin();
      taken += marchRay(grid, block.owner, camera.ray(x, y), dt, integrator);
      integrator.end(row * W + x);
    }
  }
  return taken;
}

void checkRows(const RayCamera& camera, int rowBegin, int rowEnd, int colBegin, int& colEnd)
{
  if (rowBegin < 0 || rowEnd > camera.height() || rowBegin > rowEnd)
  {
    std::ostringstream msg;
    msg << "row range [" << rowBegin << ", " << rowEnd << ") is outside the image of "
        << camera.height() << " rows";
    throw std::out_of_range(msg.str());
  }
  if (colEnd < 0)
  {
    colEnd = camera.width();
  }
  if (colBegin < 0 || colEnd > camera.width() || colBegin > colEnd)
  {
    std::ostringstream msg;
    msg << "column range [" << colBegin << ", " << colEnd << ") is outside the image of "
        << camera.width() << " columns";
    throw std::out_of_range(msg.str());
  }
}
}

int scalarSize(ScalarType t)
{
  switch (t)
  {
    case ScalarType::Int8:
    case ScalarType::UInt8:
      return 1;
    case ScalarType::Int16:
    case ScalarType::UInt16:
      return 2;
    case ScalarType::Int32:
    case ScalarType::UInt32:
    case ScalarType::Float32:
      return 4;
    case ScalarType::Int64:
    case ScalarType::UInt64:
    case ScalarType::Float64:
      return 8;
  }
  return 0;
}

Renderer::Renderer(const RayCamera& camera, const BlockData& block,
  const SamplingSettings& sampling, const OpacityFunction& opacity)
  : Camera(camera)
  , Block(block)
  , Sampling(sampling)
  , Opacity(opacity)
{
  if (!(sampling.sampleDistance > 0.0) || !std::isfinite(sampling.sampleDistance))
  {
    throw std::invalid_argument("sample distance must be a positive finite number");
  }
  if (!(sampling.unitDistance > 0.0) || !std::isfinite(sampling.unitDistance))
  {
    throw std::invalid_argument("opacity unit distance must be a positive finite number");
  }
  if (opacity.function().empty())
  {
    throw std::invalid_argument("the opacity transfer function has no control points");
  }
  if (!block.values && block.grid.pointCount() > 0)
  {
    throw std::invalid_argument("the block has no scalar values");
  }
  for (int a = 0; a < 3; ++a)
  {
    if (block.grid.dim(a) < 2)
    {
      std::ostringstream msg;
      msg << "the volume has " << block.grid.dim(a) << " point(s) along axis " << "xyz"[a]
          << ": trilinear sampling needs at least 2 points per axis (a 3D volume)";
      throw std::invalid_argument(msg.str());
    }
    if (!(block.grid.spacing[a] > 0.0) || !std::isfinite(block.grid.spacing[a]))
    {
      throw std::invalid_argument("grid spacing must be positive and finite on every axis");
    }
  }
  const Box b = block.grid.bounds();
  for (int a = 0; a < 3; ++a)
  {
    const double slack = 1e-9 * block.grid.spacing[a];
    if (block.owner.box.lo[a] < b.lo[a] - slack || block.owner.box.hi[a] > b.hi[a] + slack)
    {
      throw std::invalid_argument(
        "the owner box reaches outside the block's points: exchange boundary points first");
    }
  }
}

std::uint64_t Renderer::renderRaf(const BinSpec& bins, const RafTarget& target, int rowBegin,
  int rowEnd, int colBegin, int colEnd) const
{
  checkRows(this->Camera, rowBegin, rowEnd, colBegin, colEnd);
  if (!target.attenuation || !target.transmittance)
  {
    throw std::invalid_argument("the RAF target needs attenuation and transmittance arrays");
  }
  const OpacityCorrection correction(this->Sampling.sampleDistance, this->Sampling.unitDistance);
  this->checkBinScale(bins);
  const SampleClassifier classify(bins, this->Opacity, correction, this->BinScale);
  RafIntegrator integrator(bins, classify, target);
  return this->dispatch(rowBegin, rowEnd,
    [&](auto tag, int r0, int r1) -> std::uint64_t
    {
      using T = decltype(tag);
      return marchRows<T>(this->Camera, this->Block, this->Sampling.sampleDistance,
        target.bottomUp, r0, r1, colBegin, colEnd, integrator);
    });
}

std::uint64_t Renderer::renderDvr(const ColorFunction& color, const BinSpec& bins,
  const DvrTarget& target, int rowBegin, int rowEnd, int colBegin, int colEnd) const
{
  checkRows(this->Camera, rowBegin, rowEnd, colBegin, colEnd);
  if (!target.rgb || !target.transmittance)
  {
    throw std::invalid_argument("the DVR target needs rgb and transmittance arrays");
  }
  if (color.isPerBin() && static_cast<int>(color.binCount()) != bins.bins())
  {
    std::ostringstream msg;
    msg << "per-bin colours: " << color.binCount() << " colours for " << bins.bins() << " bins";
    throw std::invalid_argument(msg.str());
  }
  const OpacityCorrection correction(this->Sampling.sampleDistance, this->Sampling.unitDistance);
  this->checkBinScale(bins);
  const SampleClassifier classify(bins, this->Opacity, correction, this->BinScale);
  DvrIntegrator integrator(color, classify, target);
  return this->dispatch(rowBegin, rowEnd,
    [&](auto tag, int r0, int r1) -> std::uint64_t
    {
      using T = decltype(tag);
      return marchRows<T>(this->Camera, this->Block, this->Sampling.sampleDistance,
        target.bottomUp, r0, r1, colBegin, colEnd, integrator);
    });
}

void Renderer::setBinOpacityScale(std::vector<double> scale)
{
  for (std::size_t k = 0; k < scale.size(); ++k)
  {
    if (!(scale[k] >= 0.0) || !std::isfinite(scale[k]))
    {
      std::ostringstream msg;
      msg << "opacity scale of bin " << k << " is " << scale[k]
          << ": factors must be finite and >= 0";
      throw std::invalid_argument(msg.str());
    }
  }
  this->BinScale = std::move(scale);
}

void Renderer::checkBinScale(const BinSpec& bins) const
{
  if (!this->BinScale.empty() && static_cast<int>(this->BinScale.size()) != bins.bins())
  {
    std::ostringstream msg;
    msg << this->BinScale.size() << " opacity scale factors for " << bins.bins()
        << " bins: give one per bin";
    throw std::invalid_argument(msg.str());
  }
}

// One switch per call picks the instantiation; the per-sample loop then has no indirection.
template <typename Visit>
std::uint64_t Renderer::dispatch(int rowBegin, int rowEnd, Visit&& visit) const
{
  switch (this->Block.type)
  {
    case ScalarType::Int8:
      return visit(std::int8_t{}, rowBegin, rowEnd);
    case ScalarType::UInt8:
      return visit(std::uint8_t{}, rowBegin, rowEnd);
    case ScalarType::Int16:
      return visit(std::int16_t{}, rowBegin, rowEnd);
    case ScalarType::UInt16:
      return visit(std::uint16_t{}, rowBegin, rowEnd);
    case ScalarType::Int32:
      return visit(std::int32_t{}, rowBegin, rowEnd);
    case ScalarType::UInt32:
      return visit(std::uint32_t{}, rowBegin, rowEnd);
    case ScalarType::Int64:
      return visit(std::int64_t{}, rowBegin, rowEnd);
    case ScalarType::UInt64:
      return visit(std::uint64_t{}, rowBegin, rowEnd);
    case ScalarType::Float32:
      return visit(float{}, rowBegin, rowEnd);
    case ScalarType::Float64:
      return visit(double{}, rowBegin, rowEnd);
  }
  throw std::invalid_argument("unknown scalar type");
}
}
