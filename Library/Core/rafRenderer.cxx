#include "rafRenderer.h"

#include "rafClassification.h"
#include "rafDepthIntervals.h"
#include "rafDepthSlabs.h"
#include "rafMinMaxGrid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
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

/// The exact index range [first, last] of the samples m >= 0 of the ray that the owner box holds,
/// computed once per ray: clipToBox narrows the candidates (with one sample of slack each side for
/// rounding), then the two ends are moved inwards until the sample's point, computed as
/// origin + (m dt) direction, passes the owner box's test. That test is monotone along the ray
/// (each coordinate is a monotone function of m in floating point too), so the samples it accepts
/// are exactly the ones between the two ends: no per-sample ownership test is needed.
bool sampleRange(const Ray& ray, const OwnerBox& owner, double dt, std::int64_t& first,
  std::int64_t& last)
{
  double t0, t1;
  if (!clipToBox(ray, owner.box, t0, t1))
  {
    return false;
  }
  const auto owned = [&](double m)
  {
    const double t = m * dt;
    return owner.contains(Vec3(ray.origin.x + t * ray.direction.x,
      ray.origin.y + t * ray.direction.y, ray.origin.z + t * ray.direction.z));
  };
  double mFirst = std::max(0.0, std::ceil(t0 / dt) - 1.0);
  double mLast = std::floor(t1 / dt) + 1.0;
  while (mFirst <= mLast && !owned(mFirst))
  {
    mFirst += 1.0;
  }
  while (mLast >= mFirst && !owned(mLast))
  {
    mLast -= 1.0;
  }
  if (mFirst > mLast)
  {
    return false;
  }
  first = static_cast<std::int64_t>(mFirst);
  last = static_cast<std::int64_t>(mLast);
  return true;
}

/// What the marcher needs of the block, in grid-index units.
struct MarchContext
{
  const RayCamera& camera;
  const OwnerBox& owner;
  const ClassificationTable& table;
  const MinMaxGrid& minmax;
  double dt;
  double lo[3];
  double inv[3];
  int maxCell[3]; ///< dim - 2 per axis
  std::int64_t sy, sz;

  MarchContext(const RayCamera& c, const BlockData& b, double sampleDistance,
    const ClassificationTable& t, const MinMaxGrid& g)
    : camera(c)
    , owner(b.owner)
    , table(t)
    , minmax(g)
    , dt(sampleDistance)
  {
    for (int a = 0; a < 3; ++a)
    {
      this->inv[a] = 1.0 / b.grid.spacing[a];
      this->lo[a] = b.grid.origin[a] + b.grid.spacing[a] * b.grid.extent[2 * a];
      this->maxCell[a] = b.grid.dim(a) - 2;
    }
    this->sy = b.grid.dim(0);
    this->sz = static_cast<std::int64_t>(b.grid.dim(0)) * b.grid.dim(1);
  }
};

RAF_ALWAYS_INLINE int cellOf(double u, int maxCell)
{
  // u >= -tiny inside the owner box: truncation is floor there, and the clamps are GridView's
  const int i = static_cast<int>(u);
  return i < 0 ? 0 : (i > maxCell ? maxCell : i);
}

/// Number of samples after the current one (at index position u, in cell i) that surely stay in
/// the same macro-cell, with a margin of 1e-9 cells for the rounding of their positions.
/// invDu[a] = 1 / |du[a]| (infinite where du[a] = 0).
RAF_ALWAYS_INLINE std::int64_t samplesLeftInMacroCell(
  const double u[3], const double du[3], const double invDu[3], const int cell[3])
{
  double steps = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    const int macro = cell[a] >> MinMaxGrid::Shift;
    double dist;
    if (du[a] > 0.0)
    {
      dist = (macro + 1) * MinMaxGrid::Size - u[a];
    }
    else if (du[a] < 0.0)
    {
      dist = u[a] - macro * MinMaxGrid::Size;
    }
    else
    {
      continue;
    }
    steps = std::min(steps, (dist - 1e-9) * invDu[a]);
  }
  if (!(steps >= 1.0))
  {
    return 0;
  }
  return steps > 1e15 ? std::int64_t(1e15) : static_cast<std::int64_t>(steps);
}

/// Samples are interpolated in batches of this many before the integrator classifies and
/// composites them: the samples of a batch are independent, so the processor overlaps their
/// loads and interpolations instead of waiting on one sample's chain of dependent operations
/// (position, cell, corners, interpolation, table, compositing) before it can start the next.
constexpr int Batch = 64;

/// Where the samples of a batch are: the offset of each one's cell (its corner 000) in the
/// block's values, its position inside the cell and its ray parameter t.
struct SampleBatch
{
  std::int64_t offset[Batch];
  double fx[Batch], fy[Batch], fz[Batch];
  double t[Batch];
  int n = 0;
};

/// Locates the sample at parameter t (u0 + t di in grid-index units, the cell index clamped as
/// GridView::sample does) and asks for the cache lines of its cell's four x-pairs of corners,
/// which are loaded when the batch is interpolated: a ray through a volume larger than the
/// caches misses at about every new cell.
template <typename T>
RAF_ALWAYS_INLINE void locate(const MarchContext& ctx, const T* data, const double u0[3], const double di[3],
  double t, SampleBatch& b)
{
  const double u[3] = { u0[0] + t * di[0], u0[1] + t * di[1], u0[2] + t * di[2] };
  const int i = cellOf(u[0], ctx.maxCell[0]), j = cellOf(u[1], ctx.maxCell[1]),
            k = cellOf(u[2], ctx.maxCell[2]);
  const std::int64_t off = i + ctx.sy * j + ctx.sz * k;
  const T* q = data + off;
  __builtin_prefetch(q);
  __builtin_prefetch(q + ctx.sy);
  __builtin_prefetch(q + ctx.sz);
  __builtin_prefetch(q + ctx.sz + ctx.sy);
  const int s = b.n++;
  b.offset[s] = off;
  b.fx[s] = u[0] - i;
  b.fy[s] = u[1] - j;
  b.fz[s] = u[2] - k;
  b.t[s] = t;
}

/// Trilinear interpolation of the batch's samples: GridView::sample's arithmetic.
template <typename T>
RAF_ALWAYS_INLINE void interpolate(const MarchContext& ctx, const T* data, const SampleBatch& b, double* v)
{
  const std::int64_t sy = ctx.sy, sz = ctx.sz;
  for (int s = 0; s < b.n; ++s)
  {
    const T* q = data + b.offset[s];
    const double c000 = q[0], c100 = q[1], c010 = q[sy], c110 = q[sy + 1];
    const double c001 = q[sz], c101 = q[sz + 1], c011 = q[sz + sy], c111 = q[sz + sy + 1];
    const double fx = b.fx[s], fy = b.fy[s], fz = b.fz[s];
    const double c00 = c000 + fx * (c100 - c000);
    const double c10 = c010 + fx * (c110 - c010);
    const double c01 = c001 + fx * (c101 - c001);
    const double c11 = c011 + fx * (c111 - c011);
    const double c0 = c00 + fy * (c10 - c00);
    const double c1 = c01 + fy * (c11 - c01);
    v[s] = c0 + fz * (c1 - c0);
  }
}

/// Marches one ray over its owned samples [first, last], front to back, handing the samples
/// that may contribute to visit.samples(v, t, n) in order, in batches of up to Batch; returns
/// the number of owned samples (skipped ones included). Positions are taken in grid-index units
/// as u0 + (m dt) du, so they do not drift. The samples are walked as runs that surely stay in
/// one macro-cell; a run whose macro-cell has zero opacity for its whole value range is stepped
/// over (the sample index still advances, so t_m is unchanged for the samples after it). Which
/// zero-opacity samples are skipped does not change the result: each adds exactly 0 to F, D and
/// Tau and multiplies T by exactly 1.
template <typename T, typename Visit>
std::uint64_t marchSamples(const MarchContext& ctx, const T* data, const Ray& ray,
  std::int64_t first, std::int64_t last, Visit& visit)
{
  double u0[3], di[3], du[3], invDu[3];
  for (int a = 0; a < 3; ++a)
  {
    u0[a] = (ray.origin[a] - ctx.lo[a]) * ctx.inv[a];
    di[a] = ray.direction[a] * ctx.inv[a];
    du[a] = di[a] * ctx.dt;
    invDu[a] = 1.0 / std::abs(du[a]);
  }
  SampleBatch batch;
  double v[Batch];
  const auto flush = [&]()
  {
    interpolate(ctx, data, batch, v);
    visit.samples(v, batch.t, batch.n);
    batch.n = 0;
  };
  std::int64_t m = first;
  while (m <= last)
  {
    const double t = static_cast<double>(m) * ctx.dt;
    const double u[3] = { u0[0] + t * di[0], u0[1] + t * di[1], u0[2] + t * di[2] };
    const int here[3] = { cellOf(u[0], ctx.maxCell[0]), cellOf(u[1], ctx.maxCell[1]),
      cellOf(u[2], ctx.maxCell[2]) };
    const std::int64_t sure = samplesLeftInMacroCell(u, du, invDu, here);
    double lo, hi;
    if (ctx.minmax.range(here[0], here[1], here[2], lo, hi) && ctx.table.zeroOn(lo, hi))
    {
      m += sure + 1;
      continue;
    }
    const std::int64_t end = std::min(last, m + sure); // the run: samples m..end
    while (m <= end)
    {
      const int take = static_cast<int>(std::min<std::int64_t>(Batch - batch.n, end - m + 1));
      for (int s = 0; s < take; ++s)
      {
        locate(ctx, data, u0, di, static_cast<double>(m + s) * ctx.dt, batch);
      }
      m += take;
      if (batch.n == Batch)
      {
        flush();
      }
    }
  }
  if (batch.n > 0)
  {
    flush();
  }
  return static_cast<std::uint64_t>(last - first + 1);
}

template <typename T, typename Visit>
std::uint64_t marchRay(const MarchContext& ctx, const T* data, const Ray& ray, Visit& visit)
{
  std::int64_t first, last;
  if (!sampleRange(ray, ctx.owner, ctx.dt, first, last))
  {
    return 0;
  }
  return marchSamples(ctx, data, ray, first, last, visit);
}

class LayeredRafIntegrator;

/// A layered RAF: the ray's owned samples split by depth slab (docs/conventions.md item 16), each
/// run of one slab marched as a whole ray is, after telling the integrator which slab it is in.
template <typename T>
std::uint64_t marchRay(const MarchContext& ctx, const T* data, const Ray& ray,
  LayeredRafIntegrator& visit);

/// Where a ray's samples lie for the optical-depth moments: w(t) = max(0, a + t b) with
/// a = (origin - P) . f - momentOrigin and b = direction . f (RafTarget::moment1).
struct MomentFrame
{
  Vec3 eye{ 0, 0, 0 };
  Vec3 forward{ 0, 0, 1 };
  double origin = 0.0;
  double a = 0.0, b = 0.0;

  MomentFrame(const RayCamera& camera, const RafTarget& target)
    : eye(camera.spec().position)
    , forward(camera.forward())
    , origin(target.momentOrigin)
  {
  }
  void begin(const Ray& ray)
  {
    this->a = dot(ray.origin - this->eye, this->forward) - this->origin;
    this->b = dot(ray.direction, this->forward);
  }
  RAF_ALWAYS_INLINE double w(double t) const
  {
    const double z = this->a + t * this->b;
    return z > 0.0 ? z : 0.0;
  }
};

/// Stores one pixel's moments: +inf where the bin's Tau is +inf (an opaque sample, whose
/// tau w may be NaN when w = 0), so they compose like Tau.
void storeMoments(int N, const double* tau, const double* m1, const double* m2, float* o1, float* o2)
{
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < N; ++k)
  {
    const bool opaque = tau[k] == inf;
    o1[k] = static_cast<float>(opaque ? inf : m1[k]);
    o2[k] = static_cast<float>(opaque ? inf : m2[k]);
  }
}

/// Accumulates F, T, D, Tau (and with Moments M1, M2) of one pixel in double, then stores them
/// as float. Moments is a template argument so that the render without them runs the same
/// loop as before the channel existed.
template <bool Moments>
class RafIntegrator
{
public:
  RafIntegrator(const BinSpec& bins, const ClassificationTable& table, const RafTarget& target,
    const RayCamera& camera)
    : Table(table)
    , Target(target)
    , N(bins.bins())
    , WantD(target.depthMoment != nullptr)
    , WantTau(Moments || target.opticalDepth != nullptr)
    , Frame(camera, target)
  {
  }

  void begin(const Ray& ray)
  {
    std::fill(this->F, this->F + this->N, 0.0);
    if (this->WantD)
    {
      std::fill(this->D, this->D + this->N, 0.0);
    }
    if (this->WantTau)
    {
      std::fill(this->Tau, this->Tau + this->N, 0.0);
    }
    if (Moments)
    {
      std::fill(this->M1, this->M1 + this->N, 0.0);
      std::fill(this->M2, this->M2 + this->N, 0.0);
      this->Frame.begin(ray);
    }
    this->T = 1.0;
  }

  /// n <= Batch consecutive samples: all classified first (independent of each other), then
  /// composited in order. A sample that contributes nothing enters the compositing loop as
  /// alpha = tau = 0 in bin 0, which adds exactly 0 and multiplies T by exactly 1: the same
  /// floats as leaving it out, without a branch.
  void samples(const double* v, const double* t, int n)
  {
    double alpha[Batch], tau[Batch];
    int bin[Batch];
    for (int s = 0; s < n; ++s)
    {
      tau[s] = 0.0;
      if (!this->Table.classify(v[s], this->WantTau, alpha[s], tau[s], bin[s]))
      {
        alpha[s] = 0.0;
        tau[s] = 0.0;
        bin[s] = 0;
      }
    }
    double T = this->T;
    for (int s = 0; s < n; ++s)
    {
      const double w = alpha[s] * T;
      const int k = bin[s];
      this->F[k] += w;
      if (this->WantD)
      {
        this->D[k] += w * t[s];
      }
      if (this->WantTau)
      {
        this->Tau[k] += tau[s];
      }
      if (Moments)
      {
        const double z = this->Frame.w(t[s]);
        const double m = tau[s] * z;
        this->M1[k] += m;
        this->M2[k] += m * z;
      }
      T *= 1.0 - alpha[s];
    }
    this->T = T;
  }

  void end(std::int64_t pixel)
  {
    const std::int64_t base = pixel * this->N;
    for (int k = 0; k < this->N; ++k)
    {
      this->Target.attenuation[base + k] = static_cast<float>(this->F[k]);
    }
    this->Target.transmittance[pixel] = static_cast<float>(this->T);
    if (this->WantD)
    {
      for (int k = 0; k < this->N; ++k)
      {
        this->Target.depthMoment[base + k] = static_cast<float>(this->D[k]);
      }
    }
    if (this->WantTau)
    {
      for (int k = 0; k < this->N; ++k)
      {
        this->Target.opticalDepth[base + k] = static_cast<float>(this->Tau[k]);
      }
    }
    if (Moments)
    {
      storeMoments(this->N, this->Tau, this->M1, this->M2, this->Target.moment1 + base,
        this->Target.moment2 + base);
    }
  }

private:
  const ClassificationTable& Table;
  const RafTarget& Target;
  const int N;
  const bool WantD, WantTau;
  MomentFrame Frame;
  double F[MaxBins], D[MaxBins], Tau[MaxBins];
  double M1[Moments ? MaxBins : 1], M2[Moments ? MaxBins : 1];
  double T = 1.0;
};

/// The RafIntegrator's RAF of the whole ray (the same operations in the same order, so the
/// same floats as without layers) and, alongside, the interval RAF of each depth slab.
class LayeredRafIntegrator
{
public:
  LayeredRafIntegrator(const BinSpec& bins, const ClassificationTable& table,
    const RafTarget& target, const RayCamera& camera)
    : Table(table)
    , Target(target)
    , Slabs(*target.slabs)
    , N(bins.bins())
    , L(target.slabs->count())
    , WantD(target.depthMoment != nullptr)
    , WantM(target.moment1 != nullptr)
    , WantTau(WantM || target.opticalDepth != nullptr)
    , LF(static_cast<std::size_t>(L) * N)
    , LD(WantD ? static_cast<std::size_t>(L) * N : 0)
    , LTau(WantTau ? static_cast<std::size_t>(L) * N : 0)
    , LM1(WantM ? static_cast<std::size_t>(L) * N : 0)
    , LM2(WantM ? static_cast<std::size_t>(L) * N : 0)
    , LT(static_cast<std::size_t>(L))
    , LQ(target.slabDepth ? static_cast<std::size_t>(L) : 0)
    , WantQ(target.slabDepth != nullptr)
    , Frame(camera, target)
  {
  }

  const DepthSlabs& slabs() const { return this->Slabs; }

  void begin(const Ray& ray)
  {
    std::fill(this->F, this->F + this->N, 0.0);
    std::fill(this->D, this->D + this->N, 0.0);
    std::fill(this->Tau, this->Tau + this->N, 0.0);
    std::fill(this->M1, this->M1 + this->N, 0.0);
    std::fill(this->M2, this->M2 + this->N, 0.0);
    this->T = 1.0;
    std::fill(this->LF.begin(), this->LF.end(), 0.0);
    std::fill(this->LD.begin(), this->LD.end(), 0.0);
    std::fill(this->LTau.begin(), this->LTau.end(), 0.0);
    std::fill(this->LM1.begin(), this->LM1.end(), 0.0);
    std::fill(this->LM2.begin(), this->LM2.end(), 0.0);
    std::fill(this->LT.begin(), this->LT.end(), 1.0);
    std::fill(this->LQ.begin(), this->LQ.end(), 0);
    this->Frame.begin(ray);
    this->enter(0);
  }

  /// The samples that follow are in slab l.
  void enter(int l)
  {
    const std::size_t base = static_cast<std::size_t>(l) * this->N;
    this->CurF = this->LF.data() + base;
    this->CurD = this->WantD ? this->LD.data() + base : nullptr;
    this->CurTau = this->WantTau ? this->LTau.data() + base : nullptr;
    this->CurM1 = this->WantM ? this->LM1.data() + base : nullptr;
    this->CurM2 = this->WantM ? this->LM2.data() + base : nullptr;
    this->CurT = &this->LT[static_cast<std::size_t>(l)];
    this->CurQ = this->WantQ ? &this->LQ[static_cast<std::size_t>(l)] : nullptr;
  }

  void samples(const double* v, const double* t, int n)
  {
    for (int s = 0; s < n; ++s)
    {
      this->sample(v[s], t[s]);
    }
  }

  void sample(double v, double t)
  {
    double alpha, tau = 0.0;
    int k;
    if (!this->Table.classify(v, this->WantTau || this->WantQ, alpha, tau, k))
    {
      return;
    }
    const double w = alpha * this->T;
    const double wl = alpha * *this->CurT;
    if (this->WantQ)
    {
      *this->CurQ += fixedOpticalDepth(tau);
    }
    this->F[k] += w;
    this->CurF[k] += wl;
    if (this->WantD)
    {
      this->D[k] += w * t;
      this->CurD[k] += wl * t;
    }
    if (this->WantTau)
    {
      this->Tau[k] += tau;
      this->CurTau[k] += tau;
    }
    if (this->WantM)
    {
      const double z = this->Frame.w(t);
      const double m = tau * z;
      this->M1[k] += m;
      this->CurM1[k] += m;
      this->M2[k] += m * z;
      this->CurM2[k] += m * z;
    }
    this->T *= 1.0 - alpha;
    *this->CurT *= 1.0 - alpha;
  }

  void end(std::int64_t pixel)
  {
    store(this->Target, pixel, this->F, this->T, this->D, this->Tau, this->M1, this->M2);
    for (int l = 0; l < this->L; ++l)
    {
      const std::size_t base = static_cast<std::size_t>(l) * this->N;
      store(this->Target.layers[l], pixel, this->LF.data() + base, this->LT[static_cast<std::size_t>(l)],
        this->WantD ? this->LD.data() + base : nullptr,
        this->WantTau ? this->LTau.data() + base : nullptr,
        this->WantM ? this->LM1.data() + base : nullptr,
        this->WantM ? this->LM2.data() + base : nullptr);
    }
    if (this->WantQ)
    {
      std::copy(this->LQ.begin(), this->LQ.end(), this->Target.slabDepth + pixel * this->L);
    }
  }

private:
  void store(const RafTarget& to, std::int64_t pixel, const double* f, double t, const double* d,
    const double* tau, const double* m1, const double* m2) const
  {
    const std::int64_t base = pixel * this->N;
    for (int k = 0; k < this->N; ++k)
    {
      to.attenuation[base + k] = static_cast<float>(f[k]);
    }
    to.transmittance[pixel] = static_cast<float>(t);
    if (this->WantD)
    {
      for (int k = 0; k < this->N; ++k)
      {
        to.depthMoment[base + k] = static_cast<float>(d[k]);
      }
    }
    if (to.opticalDepth)
    {
      for (int k = 0; k < this->N; ++k)
      {
        to.opticalDepth[base + k] = static_cast<float>(tau[k]);
      }
    }
    if (this->WantM)
    {
      storeMoments(this->N, tau, m1, m2, to.moment1 + base, to.moment2 + base);
    }
  }

  const ClassificationTable& Table;
  const RafTarget& Target;
  const DepthSlabs& Slabs;
  const int N, L;
  const bool WantD, WantM, WantTau;
  double F[MaxBins], D[MaxBins], Tau[MaxBins], M1[MaxBins], M2[MaxBins];
  double T = 1.0;
  std::vector<double> LF, LD, LTau, LM1, LM2, LT; ///< L x N per slab (LT: L)
  std::vector<std::uint64_t> LQ;                  ///< fixed-point optical depth per slab
  const bool WantQ;
  MomentFrame Frame;
  double *CurF = nullptr, *CurD = nullptr, *CurTau = nullptr, *CurM1 = nullptr, *CurM2 = nullptr,
         *CurT = nullptr;
  std::uint64_t* CurQ = nullptr;
};

template <typename T>
std::uint64_t marchRay(const MarchContext& ctx, const T* data, const Ray& ray,
  LayeredRafIntegrator& visit)
{
  std::int64_t first, last;
  if (!sampleRange(ray, ctx.owner, ctx.dt, first, last))
  {
    return 0;
  }
  std::int64_t cut[MaxDepthSlabs + 1];
  visit.slabs().split(ray, ctx.dt, first, last, cut);
  for (int l = 0; l < visit.slabs().count(); ++l)
  {
    if (cut[l] < cut[l + 1])
    {
      visit.enter(l);
      marchSamples(ctx, data, ray, cut[l], cut[l + 1] - 1, visit);
    }
  }
  return static_cast<std::uint64_t>(last - first + 1);
}

/// Front-to-back emission-absorption with premultiplied colour, over the same samples.
class DvrIntegrator
{
public:
  DvrIntegrator(const ColorFunction& color, const ColorTable* colorTable,
    const ClassificationTable& table, const DvrTarget& target)
    : Color(color)
    , Colors(colorTable)
    , Table(table)
    , Target(target)
  {
  }

  void begin(const Ray&)
  {
    this->C[0] = this->C[1] = this->C[2] = 0.0;
    this->T = 1.0;
  }

  /// As RafIntegrator::samples: classified and coloured first, then composited in order; a
  /// sample that contributes nothing enters as alpha = 0 with colour 0 (adds exactly 0).
  void samples(const double* v, const double*, int n)
  {
    double alpha[Batch], c[Batch][3];
    for (int s = 0; s < n; ++s)
    {
      double tau = 0.0, f;
      int k, cell;
      if (!this->Table.classify(v[s], false, alpha[s], tau, k, cell, f))
      {
        alpha[s] = 0.0;
        c[s][0] = c[s][1] = c[s][2] = 0.0;
      }
      else if (this->Colors)
      {
        this->Colors->atCell(cell, f, v[s], c[s]); // the colour table has the same cells
      }
      else
      {
        const ColorFunction::RGB& b = this->Color.ofBin(k);
        c[s][0] = b[0];
        c[s][1] = b[1];
        c[s][2] = b[2];
      }
    }
    double T = this->T, C0 = this->C[0], C1 = this->C[1], C2 = this->C[2];
    for (int s = 0; s < n; ++s)
    {
      const double w = alpha[s] * T;
      C0 += w * c[s][0];
      C1 += w * c[s][1];
      C2 += w * c[s][2];
      T *= 1.0 - alpha[s];
    }
    this->T = T;
    this->C[0] = C0;
    this->C[1] = C1;
    this->C[2] = C2;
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
  const ColorTable* Colors;
  const ClassificationTable& Table;
  const DvrTarget& Target;
  double C[3] = { 0, 0, 0 };
  double T = 1.0;
};

/// Rays in tiles of TileWidth columns by the caller's rows: neighbouring rays sample
/// neighbouring voxels, so a tile's voxels stay in cache between its rays.
constexpr int TileWidth = 16;

template <typename T, typename Integrator>
std::uint64_t marchRows(const MarchContext& ctx, const T* data, bool bottomUp, int rowBegin,
  int rowEnd, int colBegin, int colEnd, Integrator& integrator)
{
  const int W = ctx.camera.width(), H = ctx.camera.height();
  std::uint64_t taken = 0;
  for (int x0 = colBegin; x0 < colEnd; x0 += TileWidth)
  {
    const int x1 = std::min(colEnd, x0 + TileWidth);
    for (int y = rowBegin; y < rowEnd; ++y)
    {
      const std::int64_t row = bottomUp ? (H - 1 - y) : y;
      for (int x = x0; x < x1; ++x)
      {
        const Ray ray = ctx.camera.ray(x, y);
        integrator.begin(ray);
        taken += marchRay(ctx, data, ray, integrator);
        integrator.end(row * W + x);
      }
    }
  }
  return taken;
}

void checkLayers(const RafTarget& target)
{
  if (!target.layers)
  {
    throw std::invalid_argument("a layered RAF target needs one target per depth layer");
  }
  for (int l = 0; l < target.slabs->count(); ++l)
  {
    const RafTarget& t = target.layers[l];
    if (!t.attenuation || !t.transmittance || (target.depthMoment && !t.depthMoment) ||
      (target.opticalDepth && !t.opticalDepth) || (target.moment1 && (!t.moment1 || !t.moment2)))
    {
      std::ostringstream msg;
      msg << "depth layer " << l << " of the RAF target lacks an array of the target's channels";
      throw std::invalid_argument(msg.str());
    }
  }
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

struct Renderer::Shared
{
  std::unique_ptr<MinMaxGrid> minmax;
  std::mutex lock;
  int bins = 0;
  double s0 = 0.0, s1 = 0.0;
  std::vector<double> scale;
  std::shared_ptr<const ClassificationTable> table;
  // the colour table of the last piecewise colour function (DVR), keyed by its points
  std::vector<double> colorX;
  std::vector<ColorFunction::RGB> colorY;
  double colorS0 = 0.0, colorS1 = 0.0;
  std::shared_ptr<const ColorTable> colors;
};

std::shared_ptr<const ClassificationTable> Renderer::table(const BinSpec& bins) const
{
  std::lock_guard<std::mutex> guard(this->Cache->lock);
  Shared& c = *this->Cache;
  if (!c.table || c.bins != bins.bins() || c.s0 != bins.s0() || c.s1 != bins.s1() ||
    c.scale != this->BinScale)
  {
    const OpacityCorrection correction(this->Sampling.sampleDistance, this->Sampling.unitDistance);
    c.table = std::make_shared<const ClassificationTable>(this->Opacity, correction, bins, this->BinScale);
    c.bins = bins.bins();
    c.s0 = bins.s0();
    c.s1 = bins.s1();
    c.scale = this->BinScale;
  }
  return c.table;
}

std::shared_ptr<const ColorTable> Renderer::colorTable(const ColorFunction& color, const BinSpec& bins) const
{
  std::lock_guard<std::mutex> guard(this->Cache->lock);
  Shared& c = *this->Cache;
  if (!c.colors || c.colorS0 != bins.s0() || c.colorS1 != bins.s1() ||
    c.colorX != color.function().xs() || c.colorY != color.function().values())
  {
    c.colors = std::make_shared<const ColorTable>(color.function(), bins);
    c.colorX = color.function().xs();
    c.colorY = color.function().values();
    c.colorS0 = bins.s0();
    c.colorS1 = bins.s1();
  }
  return c.colors;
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
  this->Cache = std::make_shared<Shared>();
  this->Cache->minmax.reset(new MinMaxGrid(block.type, block.values, block.grid));
}

std::uint64_t Renderer::renderRaf(const BinSpec& bins, const RafTarget& target, int rowBegin,
  int rowEnd, int colBegin, int colEnd) const
{
  checkRows(this->Camera, rowBegin, rowEnd, colBegin, colEnd);
  if (!target.attenuation || !target.transmittance)
  {
    throw std::invalid_argument("the RAF target needs attenuation and transmittance arrays");
  }
  if ((target.moment1 != nullptr) != (target.moment2 != nullptr) ||
    (target.moment1 && !target.opticalDepth))
  {
    throw std::invalid_argument(
      "the RAF target's optical-depth moments need both moment arrays and the optical depth");
  }
  if (target.moment1 && !std::isfinite(target.momentOrigin))
  {
    throw std::invalid_argument("the RAF target's moment origin must be finite");
  }
  this->checkBinScale(bins);
  const std::shared_ptr<const ClassificationTable> table = this->table(bins);
  const MarchContext ctx(this->Camera, this->Block, this->Sampling.sampleDistance, *table, *this->Cache->minmax);
  if (target.slabs && target.slabs->count() > 1)
  {
    checkLayers(target);
    LayeredRafIntegrator integrator(bins, *table, target, this->Camera);
    return this->dispatch(rowBegin, rowEnd,
      [&](auto tag, int r0, int r1) -> std::uint64_t
      {
        using T = decltype(tag);
        return marchRows(ctx, static_cast<const T*>(this->Block.values), target.bottomUp, r0, r1,
          colBegin, colEnd, integrator);
      });
  }
  const auto render = [&](auto& integrator)
  {
    return this->dispatch(rowBegin, rowEnd,
      [&](auto tag, int r0, int r1) -> std::uint64_t
      {
        using T = decltype(tag);
        return marchRows(ctx, static_cast<const T*>(this->Block.values), target.bottomUp, r0, r1,
          colBegin, colEnd, integrator);
      });
  };
  if (target.moment1)
  {
    RafIntegrator<true> integrator(bins, *table, target, this->Camera);
    return render(integrator);
  }
  RafIntegrator<false> integrator(bins, *table, target, this->Camera);
  return render(integrator);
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
  this->checkBinScale(bins);
  const std::shared_ptr<const ClassificationTable> table = this->table(bins);
  const MarchContext ctx(this->Camera, this->Block, this->Sampling.sampleDistance, *table, *this->Cache->minmax);
  std::shared_ptr<const ColorTable> colors;
  if (!color.isPerBin())
  {
    colors = this->colorTable(color, bins);
  }
  DvrIntegrator integrator(color, colors.get(), *table, target);
  return this->dispatch(rowBegin, rowEnd,
    [&](auto tag, int r0, int r1) -> std::uint64_t
    {
      using T = decltype(tag);
      return marchRows(ctx, static_cast<const T*>(this->Block.values), target.bottomUp, r0, r1,
        colBegin, colEnd, integrator);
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
