// The fast marcher (classification tables, exact sample ranges, cached corners, empty-space
// skipping over the min-max grid) against a brute-force implementation of the conventions written
// here: every sample m = 0, 1, 2, ... of every ray tested for ownership, GridView trilinear
// sampling, and the contract's formulas (OpacityFunction, OpacityCorrection, scaleOpticalDepth,
// BinSpec) evaluated directly at every sample.
#include "rafClassification.h"
#include "rafTestHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace
{
struct Reference
{
  std::vector<double> F, T, D, Tau, rgb;
  std::uint64_t samples = 0;
};

/// Brute force: no clipping, no tables, no skipping.
Reference bruteForce(const raf::RayCamera& cam, const raftest::Volume& v, const raf::OwnerBox& owner,
  double dt, double u, const raf::OpacityFunction& op, const raf::BinSpec& bins,
  const std::vector<double>& scale, const raf::ColorFunction* color)
{
  const int W = cam.width(), H = cam.height(), N = bins.bins();
  Reference r;
  r.F.assign(static_cast<std::size_t>(W) * H * N, 0.0);
  r.D = r.F;
  r.Tau = r.F;
  r.T.assign(static_cast<std::size_t>(W) * H, 1.0);
  r.rgb.assign(static_cast<std::size_t>(W) * H * 3, 0.0);
  const raf::GridView<float> grid(v.values.data(), v.grid);
  const raf::OpacityCorrection corr(dt, u);
  const raf::Box b = owner.box;
  for (int y = 0; y < H; ++y)
  {
    for (int x = 0; x < W; ++x)
    {
      const raf::Ray ray = cam.ray(x, y);
      double far = 0;
      for (int c = 0; c < 8; ++c)
      {
        const raf::Vec3 corner(c & 1 ? b.hi[0] : b.lo[0], c & 2 ? b.hi[1] : b.lo[1], c & 4 ? b.hi[2] : b.lo[2]);
        far = std::max(far, raf::norm(corner - ray.origin));
      }
      const std::size_t p = static_cast<std::size_t>(y) * W + x;
      double T = 1.0;
      for (double m = 0; m * dt <= far + 2 * dt; m += 1.0)
      {
        const double t = m * dt;
        const raf::Vec3 pt(ray.origin.x + t * ray.direction.x, ray.origin.y + t * ray.direction.y,
          ray.origin.z + t * ray.direction.z);
        if (!owner.contains(pt))
        {
          continue;
        }
        ++r.samples;
        const double val = grid.sample(pt);
        if (std::isnan(val))
        {
          continue;
        }
        const int k = bins(val);
        raf::SampleOpacity s = corr(op(val));
        if (!scale.empty())
        {
          s = raf::scaleOpticalDepth(s, scale[static_cast<std::size_t>(k)]);
        }
        if (s.alpha == 0.0)
        {
          continue;
        }
        const double w = s.alpha * T;
        r.F[p * N + k] += w;
        r.D[p * N + k] += w * t;
        r.Tau[p * N + k] += s.tau;
        if (color)
        {
          const raf::ColorFunction::RGB c = color->isPerBin() ? color->ofBin(k) : color->ofValue(val);
          for (int i = 0; i < 3; ++i)
          {
            r.rgb[3 * p + i] += w * c[i];
          }
        }
        T *= 1.0 - s.alpha;
      }
      r.T[p] = T;
    }
  }
  return r;
}

/// A field with large regions below the opacity function's first non-zero point (so that whole
/// macro-cells are skipped), a NaN pocket, and fine detail elsewhere.
raftest::Volume testVolume()
{
  raftest::Volume v(41, 37, 33, { -1, -1.2, -0.8 }, { 0.05, 0.065, 0.05 });
  v.fill([](double x, double y, double z)
    {
      if (x > 0.6 && y > 0.5 && z > 0.5)
      {
        return std::numeric_limits<double>::quiet_NaN();
      }
      return std::sin(3 * x) * std::cos(2 * y) + 0.8 * z + 0.3 * x * y;
    });
  return v;
}

raf::CameraSpec obliqueCamera()
{
  raf::CameraSpec c;
  c.position = { 2.5, 1.7, 4.0 };
  c.focalPoint = { 0, -0.1, 0.1 };
  c.viewUp = { 0.1, 1, 0 };
  c.viewAngle = 38;
  return c;
}

void expectClose(const std::vector<float>& got, const std::vector<double>& want, double tol, const char* what)
{
  ASSERT_EQ(got.size(), want.size()) << what;
  double worst = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
  {
    worst = std::max(worst, std::abs(double(got[i]) - want[i]) / std::max(1.0, std::abs(want[i])));
  }
  EXPECT_LT(worst, tol) << what;
}

struct Case
{
  std::vector<std::array<double, 2>> opacity;
  int bins;
  double s0, s1, dt, u;
  std::vector<double> scale;
};

class MarcherVsBruteForce : public ::testing::TestWithParam<int>
{
};

Case caseOf(int i)
{
  switch (i)
  {
    case 0: // zero below 0.2, a step at 1.0, range = data-ish
      return { { { -2.0, 0.0 }, { 0.2, 0.0 }, { 0.8, 0.6 }, { 1.0, 0.3 }, { 1.0, 0.9 }, { 2.5, 0.95 } },
        16, -2.0, 2.2, 0.03, 0.4, {} };
    case 1: // narrow range (values outside fall in the end bins), modulation with a zero bin
      return { { { 0.0, 0.0 }, { 0.5, 0.4 }, { 1.5, 1.0 } }, 5, -0.5, 1.0, 0.04, 0.1,
        { 1.0, 0.0, 2.5, 0.5, 1.0 } };
    default: // many bins, small correction exponent, opaque end
      return { { { -0.5, 0.0 }, { 0.3, 0.2 }, { 2.0, 1.0 } }, 64, -2.2, 2.4, 0.02, 1.5, {} };
  }
}

TEST_P(MarcherVsBruteForce, RafAndDvr)
{
  const Case k = caseOf(GetParam());
  const raftest::Volume v = testVolume();
  const raf::RayCamera cam(obliqueCamera(), 29, 23);
  raf::SamplingSettings s;
  s.sampleDistance = k.dt;
  s.unitDistance = k.u;
  const raf::OpacityFunction op(k.opacity);
  const raf::BinSpec bins(k.bins, k.s0, k.s1);
  std::vector<raf::ColorFunction::RGB> binColors;
  for (int b = 0; b < k.bins; ++b)
  {
    binColors.push_back({ (b + 0.5) / k.bins, 1.0 - (b + 0.5) / k.bins, 0.25 });
  }
  const raf::ColorFunction perBin = raf::ColorFunction::perBin(binColors);
  const raf::ColorFunction piecewise =
    raf::ColorFunction::piecewise({ -1.0, 0.1, 0.11, 1.7 }, { { 0, 0, 1 }, { 0, 1, 0 }, { 1, 0, 0 }, { 1, 1, 1 } });

  for (int split = 0; split < 2; ++split)
  {
    // split = 1: the lower half (z < 0.3) as its own block, as a distributed run has it
    raf::BlockData block = v.block();
    raf::OwnerBox owner = block.owner;
    if (split)
    {
      owner = raf::OwnerBox::block(
        raf::Box{ { -1, -1.2, -0.8 }, { 1.0, 1.14, 0.3 } }, v.grid.bounds());
      block.owner = owner;
    }
    raf::Renderer r(cam, block, s, op);
    r.setBinOpacityScale(k.scale);
    const Reference ref = bruteForce(cam, v, owner, k.dt, k.u, op, bins, k.scale, &perBin);
    raf::RafImage img(29, 23, k.bins, true, true);
    // in two calls of disjoint rows and columns, as threads do
    std::uint64_t n = r.renderRaf(bins, img.target(false), 0, 11, 0, 13);
    n += r.renderRaf(bins, img.target(false), 0, 11, 13, -1);
    n += r.renderRaf(bins, img.target(false), 11, 23);
    EXPECT_EQ(n, ref.samples);
    expectClose(img.attenuation, ref.F, 1e-6, "F");
    expectClose(img.transmittance, ref.T, 1e-6, "T");
    expectClose(img.depthMoment, ref.D, 1e-6, "D");
    expectClose(img.opticalDepth, ref.Tau, 1e-6, "Tau");

    std::vector<float> rgb(29 * 23 * 3), T(29 * 23);
    raf::DvrTarget t;
    t.rgb = rgb.data();
    t.transmittance = T.data();
    r.renderDvr(perBin, bins, t, 0, 23);
    expectClose(rgb, ref.rgb, 1e-6, "DVR per-bin colour");
    expectClose(T, ref.T, 1e-6, "DVR T");
    const Reference refPw = bruteForce(cam, v, owner, k.dt, k.u, op, bins, k.scale, &piecewise);
    r.renderDvr(piecewise, bins, t, 0, 23);
    expectClose(rgb, refPw.rgb, 1e-6, "DVR piecewise colour");
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, MarcherVsBruteForce, ::testing::Values(0, 1, 2));

// The table against the formulas at random values and at the bin edges and control points,
// where it must fall back to them.
TEST(ClassificationTable, MatchesFormulas)
{
  std::mt19937 gen(7);
  for (int i = 0; i < 3; ++i)
  {
    const Case k = caseOf(i);
    const raf::OpacityFunction op(k.opacity);
    const raf::OpacityCorrection corr(k.dt, k.u);
    const raf::BinSpec bins(k.bins, k.s0, k.s1);
    const raf::ClassificationTable table(op, corr, bins, k.scale);
    EXPECT_LE(table.maxErrorBound(), raf::ClassificationTable::Tolerance);
    std::vector<double> values;
    std::uniform_real_distribution<double> any(k.s0 - 0.3, k.s1 + 0.3);
    for (int n = 0; n < 200000; ++n)
    {
      values.push_back(any(gen));
    }
    for (int b = 0; b <= k.bins; ++b)
    {
      const double edge = k.s0 + b * (k.s1 - k.s0) / k.bins;
      for (double e : { edge, std::nextafter(edge, -1e300), std::nextafter(edge, 1e300) })
      {
        values.push_back(e);
      }
    }
    for (const auto& p : k.opacity)
    {
      values.push_back(p[0]);
      values.push_back(std::nextafter(p[0], -1e300));
      values.push_back(std::nextafter(p[0], 1e300));
    }
    double worstAlpha = 0, worstTau = 0;
    for (double v : values)
    {
      const int wantBin = bins(v);
      raf::SampleOpacity want = corr(op(v));
      if (!k.scale.empty())
      {
        want = raf::scaleOpticalDepth(want, k.scale[static_cast<std::size_t>(wantBin)]);
      }
      double alpha = 0, tau = 0;
      int bin = -1;
      const bool contributes = table.classify(v, true, alpha, tau, bin);
      if (!contributes || alpha == 0.0)
      {
        // a sample with alpha 0 adds nothing whatever its bin
        EXPECT_LT(want.alpha, 1e-9) << v;
        continue;
      }
      EXPECT_EQ(bin, wantBin) << v;
      worstAlpha = std::max(worstAlpha, std::abs(alpha - want.alpha));
      if (std::isfinite(want.tau))
      {
        worstTau = std::max(worstTau, std::abs(tau - want.tau));
      }
      else
      {
        EXPECT_TRUE(std::isinf(tau));
      }
    }
    EXPECT_LT(worstAlpha, 1e-9) << "case " << i;
    EXPECT_LT(worstTau, 1e-9) << "case " << i;
    double a, t;
    int b;
    EXPECT_FALSE(table.classify(std::numeric_limits<double>::quiet_NaN(), true, a, t, b));
  }
}

// zeroOn may only say "empty" where the formulas give alpha = 0 for every value.
TEST(ClassificationTable, ZeroRangesAreZero)
{
  std::mt19937 gen(11);
  for (int i = 0; i < 3; ++i)
  {
    const Case k = caseOf(i);
    const raf::OpacityFunction op(k.opacity);
    const raf::OpacityCorrection corr(k.dt, k.u);
    const raf::BinSpec bins(k.bins, k.s0, k.s1);
    const raf::ClassificationTable table(op, corr, bins, k.scale);
    std::uniform_real_distribution<double> any(k.s0 - 1.0, k.s1 + 1.0), width(0.0, 0.3);
    int empties = 0;
    for (int n = 0; n < 20000; ++n)
    {
      const double lo = any(gen), hi = lo + width(gen);
      if (!table.zeroOn(lo, hi))
      {
        continue;
      }
      ++empties;
      for (int j = 0; j <= 50; ++j)
      {
        const double v = lo + (hi - lo) * j / 50.0;
        int bin;
        EXPECT_EQ(table.exact(v, bin).alpha, 0.0) << "[" << lo << ", " << hi << "] at " << v;
      }
    }
    EXPECT_GT(empties, 0) << "case " << i << " never found an empty range";
    EXPECT_TRUE(table.zeroOn(1.0, 0.0)); // no values
    EXPECT_FALSE(table.zeroOn(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()));
  }
}
}
