// Splitting a volume into owner boxes and compositing the blocks' interval attenuation
// functions front to back gives the unsplit result; ground-truth DVR with bin-constant
// colours equals reconstruction from the RAF.
#include "rafTestHelpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace
{
raftest::Volume smoothVolume()
{
  raftest::Volume v(9, 8, 7, { -1, 0.5, 2 }, { 0.25, 0.3, 0.2 });
  v.fill([](double x, double y, double z)
    { return std::sin(1.7 * x) * std::cos(1.3 * y) + 0.6 * (z - 3) + 0.3 * x * y; });
  return v;
}

struct Split
{
  raftest::Volume volume;
  raf::Box box;
  int cell[3]; ///< block index per axis
};

// 2 x 2 x 2 blocks sharing their boundary points (as ParaView pieces do).
std::vector<Split> split(const raftest::Volume& v, const int cut[3])
{
  std::vector<Split> out;
  const raf::Box global = v.grid.bounds();
  for (int bk = 0; bk < 2; ++bk)
    for (int bj = 0; bj < 2; ++bj)
      for (int bi = 0; bi < 2; ++bi)
      {
        const int b[3] = { bi, bj, bk };
        int ext[6];
        for (int a = 0; a < 3; ++a)
        {
          ext[2 * a] = b[a] == 0 ? 0 : cut[a];
          ext[2 * a + 1] = b[a] == 0 ? cut[a] : v.grid.extent[2 * a + 1];
        }
        Split s{ v.sub(ext), {}, { bi, bj, bk } };
        s.box = s.volume.grid.bounds();
        (void)global;
        out.push_back(std::move(s));
      }
  return out;
}

// Front-to-back order of a regular grid of blocks: a k-d traversal, x planes first, visiting
// the side of each plane that holds the eye (perspective) or that the view comes from (parallel).
std::vector<std::size_t> visibilityOrder(const std::vector<Split>& blocks, const raf::CameraSpec& c,
  const double plane[3])
{
  const raf::Vec3 dir = raf::normalize(c.focalPoint - c.position);
  int nearSide[3];
  for (int a = 0; a < 3; ++a)
  {
    nearSide[a] = c.parallelProjection ? (dir[a] > 0 ? 0 : 1) : (c.position[a] < plane[a] ? 0 : 1);
  }
  std::vector<std::size_t> order(blocks.size());
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    order[i] = i;
  }
  auto key = [&](std::size_t i)
  {
    int k = 0;
    for (int a = 0; a < 3; ++a)
    {
      k = 2 * k + (blocks[i].cell[a] == nearSide[a] ? 0 : 1);
    }
    return k;
  };
  std::sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) { return key(l) < key(r); });
  return order;
}

void expectSplitEqualsWhole(const raf::CameraSpec& cam)
{
  const raftest::Volume v = smoothVolume();
  const raf::Box global = v.grid.bounds();
  const int W = 23, H = 17, N = 8;
  raf::SamplingSettings s;
  s.sampleDistance = 0.043;
  s.unitDistance = 0.5;
  const raf::OpacityFunction opacity({ { -2.0, 0.0 }, { 0.0, 0.15 }, { 1.5, 0.6 } });
  const raf::BinSpec bins(N, -2.4, 3.9);
  const raf::RayCamera rays(cam, W, H);

  raf::RafImage whole(W, H, N, true, true);
  const std::uint64_t wholeSamples =
    raftest::renderWhole(raf::Renderer(rays, v.block(), s, opacity), bins, whole);
  ASSERT_GT(wholeSamples, 1000u);

  const int cut[3] = { 4, 3, 4 };
  const double plane[3] = { v.grid.origin[0] + cut[0] * v.grid.spacing[0],
    v.grid.origin[1] + cut[1] * v.grid.spacing[1], v.grid.origin[2] + cut[2] * v.grid.spacing[2] };
  const std::vector<Split> blocks = split(v, cut);
  std::uint64_t splitSamples = 0;
  raf::RafImage composite;
  bool first = true;
  for (std::size_t i : visibilityOrder(blocks, cam, plane))
  {
    raf::BlockData b = blocks[i].volume.block();
    b.owner = raf::OwnerBox::block(blocks[i].box, global);
    raf::RafImage part(W, H, N, true, true);
    splitSamples += raftest::renderWhole(raf::Renderer(rays, b, s, opacity), bins, part);
    if (first)
    {
      composite = std::move(part);
      first = false;
    }
    else
    {
      raf::compositeOver(composite, part);
    }
  }
  // Ownership by coordinates: no sample is lost or counted twice at a seam.
  EXPECT_EQ(splitSamples, wholeSamples);
  double maxF = 0, maxT = 0, maxD = 0, maxTau = 0;
  for (std::size_t i = 0; i < whole.attenuation.size(); ++i)
  {
    maxF = std::max(maxF, double(std::abs(whole.attenuation[i] - composite.attenuation[i])));
    maxD = std::max(maxD, std::abs(double(whole.depthMoment[i]) - composite.depthMoment[i]) / std::max(1.0, double(whole.depthMoment[i])));
    maxTau = std::max(maxTau, double(std::abs(whole.opticalDepth[i] - composite.opticalDepth[i])));
  }
  for (std::size_t i = 0; i < whole.transmittance.size(); ++i)
  {
    maxT = std::max(maxT, double(std::abs(whole.transmittance[i] - composite.transmittance[i])));
  }
  EXPECT_LT(maxF, 2e-6);
  EXPECT_LT(maxT, 2e-6);
  EXPECT_LT(maxD, 2e-6);
  EXPECT_LT(maxTau, 2e-6);
}

TEST(Composite, SplitEqualsWholePerspective)
{
  raf::CameraSpec c;
  c.position = { 3.5, 3.8, 9.0 };
  c.focalPoint = { 0.0, 1.5, 2.6 };
  c.viewUp = { 0, 1, 0 };
  c.viewAngle = 35;
  expectSplitEqualsWhole(c);
}

TEST(Composite, SplitEqualsWholeParallelFromBelow)
{
  raf::CameraSpec c;
  c.position = { 0.2, -6.0, 2.0 };
  c.focalPoint = { 0.0, 1.5, 2.6 };
  c.viewUp = { 0.3, 0, 1 };
  c.parallelProjection = true;
  c.parallelScale = 1.4;
  expectSplitEqualsWhole(c);
}

TEST(Composite, SplitEqualsWholeEyeInside)
{
  raf::CameraSpec c;
  c.position = { 0.1, 1.45, 2.5 };
  c.focalPoint = { 1.0, 2.0, 3.0 };
  c.viewUp = { 0, 0, 1 };
  c.viewAngle = 60;
  expectSplitEqualsWhole(c);
}

// The operator is associative: (A B) C = A (B C), on random intervals.
TEST(Composite, OperatorIsAssociative)
{
  const int N = 5;
  auto interval = [&](unsigned seed)
  {
    raf::RafImage r(3, 2, N, true, true);
    unsigned x = seed;
    auto next = [&]() { x = x * 1664525u + 1013904223u; return (x >> 8) / double(1 << 24); };
    for (std::int64_t p = 0; p < r.pixels(); ++p)
    {
      double left = 1.0;
      for (int k = 0; k < N; ++k)
      {
        const double f = 0.3 * next() * left;
        left -= f;
        r.attenuation[N * p + k] = float(f);
        r.depthMoment[N * p + k] = float(f * (1 + next()));
        r.opticalDepth[N * p + k] = float(next());
      }
      r.transmittance[p] = float(left);
    }
    return r;
  };
  raf::RafImage a = interval(1), b = interval(2), c = interval(3);
  raf::RafImage ab = a;
  raf::compositeOver(ab, b);
  raf::compositeOver(ab, c);
  raf::RafImage bc = b;
  raf::compositeOver(bc, c);
  raf::RafImage a_bc = a;
  raf::compositeOver(a_bc, bc);
  for (std::size_t i = 0; i < ab.attenuation.size(); ++i)
  {
    EXPECT_NEAR(ab.attenuation[i], a_bc.attenuation[i], 1e-6);
    EXPECT_NEAR(ab.depthMoment[i], a_bc.depthMoment[i], 1e-6);
    EXPECT_NEAR(ab.opticalDepth[i], a_bc.opticalDepth[i], 1e-6);
  }
  for (std::size_t i = 0; i < ab.transmittance.size(); ++i)
  {
    EXPECT_NEAR(ab.transmittance[i], a_bc.transmittance[i], 1e-7);
  }
  // ... and not commutative.
  raf::RafImage ba = b;
  raf::compositeOver(ba, a);
  raf::RafImage ab2 = a;
  raf::compositeOver(ab2, b);
  double diff = 0;
  for (std::size_t i = 0; i < ba.attenuation.size(); ++i)
  {
    diff = std::max(diff, double(std::abs(ba.attenuation[i] - ab2.attenuation[i])));
  }
  EXPECT_GT(diff, 1e-3);
}

// The operator's raw-pointer forms, for every bin count its implementation treats differently
// (vectors of 4 floats for 16, 64 and other multiples of 4, a scalar loop otherwise), against the
// contract's formulas element by element (section 7), with all four channels, behind and in front.
TEST(Composite, OperatorMatchesContractForEveryBinCount)
{
  for (int N : { 1, 3, 4, 8, 16, 17, 64 })
  {
    const std::int64_t count = 37;
    unsigned x = 7u + N;
    auto next = [&]() { x = x * 1664525u + 1013904223u; return float((x >> 8) / double(1 << 24)); };
    auto fill = [&](std::vector<float>& v, std::size_t n) { v.resize(n); for (float& e : v) e = next(); };
    std::vector<float> fF, fT, fD, fTau, bF, bT, bD, bTau;
    fill(fF, count * N); fill(fD, count * N); fill(fTau, count * N); fill(fT, count);
    fill(bF, count * N); fill(bD, count * N); fill(bTau, count * N); fill(bT, count);
    // front := front (+) back, written into the front
    std::vector<float> F = fF, T = fT, D = fD, Tau = fTau;
    raf::compositeOver(N, count, F.data(), T.data(), D.data(), Tau.data(), bF.data(), bT.data(),
      bD.data(), bTau.data());
    // back := front (+) back, written into the back
    std::vector<float> uF = bF, uT = bT, uD = bD, uTau = bTau;
    raf::compositeUnder(N, count, uF.data(), uT.data(), uD.data(), uTau.data(), fF.data(),
      fT.data(), fD.data(), fTau.data());
    for (std::int64_t p = 0; p < count; ++p)
    {
      const double tf = fT[p];
      EXPECT_NEAR(T[p], tf * bT[p], 1e-7) << N;
      EXPECT_NEAR(uT[p], tf * bT[p], 1e-7) << N;
      for (int k = 0; k < N; ++k)
      {
        const std::size_t i = static_cast<std::size_t>(p * N + k);
        EXPECT_NEAR(F[i], fF[i] + tf * bF[i], 1e-6) << N;
        EXPECT_NEAR(D[i], fD[i] + tf * bD[i], 1e-6) << N;
        EXPECT_NEAR(Tau[i], double(fTau[i]) + bTau[i], 1e-6) << N;
        EXPECT_NEAR(uF[i], fF[i] + tf * bF[i], 1e-6) << N;
        EXPECT_NEAR(uD[i], fD[i] + tf * bD[i], 1e-6) << N;
        EXPECT_NEAR(uTau[i], double(fTau[i]) + bTau[i], 1e-6) << N;
      }
    }
    // the optional channels absent: F and T only, nothing else touched
    std::vector<float> F2 = fF, T2 = fT;
    raf::compositeOver(N, count, F2.data(), T2.data(), nullptr, nullptr, bF.data(), bT.data(),
      nullptr, nullptr);
    EXPECT_EQ(F2, F) << N;
    EXPECT_EQ(T2, T) << N;
  }
}

// Reconstruction I = sum_k C(k) F(k) + T B equals DVR with the same bin-constant colours.
TEST(Composite, BinColourReconstructionEqualsDvr)
{
  const raftest::Volume v = smoothVolume();
  const int W = 31, H = 22, N = 12;
  raf::CameraSpec c;
  c.position = { -3.0, 5.0, 8.0 };
  c.focalPoint = { 0.0, 1.5, 2.6 };
  c.viewUp = { 0, 1, 0 };
  c.viewAngle = 30;
  raf::SamplingSettings s;
  s.sampleDistance = 0.03;
  const raf::OpacityFunction opacity({ { -2.0, 0.05 }, { 0.0, 0.3 }, { 3.0, 0.8 } });
  const raf::BinSpec bins(N, -2.4, 3.9);
  const raf::Renderer r(raf::RayCamera(c, W, H), v.block(), s, opacity);

  std::vector<raf::ColorFunction::RGB> colors;
  for (int k = 0; k < N; ++k)
  {
    colors.push_back({ k / double(N - 1), 0.5 + 0.5 * std::sin(k), 1.0 - k / double(N) });
  }
  raf::RafImage img(W, H, N, false, false);
  raftest::renderWhole(r, bins, img);
  std::vector<float> rgb(3 * W * H), T(W * H);
  raf::DvrTarget t;
  t.rgb = rgb.data();
  t.transmittance = T.data();
  r.renderDvr(raf::ColorFunction::perBin(colors), bins, t, 0, H);

  const double background[3] = { 0.2, 0.3, 0.4 };
  double worst = 0;
  for (std::int64_t p = 0; p < img.pixels(); ++p)
  {
    for (int ch = 0; ch < 3; ++ch)
    {
      double recon = img.transmittance[p] * background[ch];
      for (int k = 0; k < N; ++k)
      {
        recon += colors[k][ch] * img.attenuation[N * p + k];
      }
      const double dvr = rgb[3 * p + ch] + T[p] * background[ch];
      worst = std::max(worst, std::abs(recon - dvr));
    }
    EXPECT_FLOAT_EQ(T[p], img.transmittance[p]);
  }
  EXPECT_LT(worst, 1e-4);
}
}
