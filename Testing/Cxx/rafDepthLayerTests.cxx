// Depth layers (docs/conventions.md item 16) against analytic cases: the slab boundaries of a box
// seen along an axis, the split of a ray's samples at exactly the samples the rule puts in the
// next slab, and the interval RAFs of a constant volume, whose samples per slab are counted by
// hand. The whole ray's RAF of a layered render is the unlayered render, bit for bit. The
// per-pixel intervals closed at equal steps of log(1 + accumulated optical depth): the interval
// of each fine slab for slabs of hand-picked optical depth, and a ray through a volume of
// constant optical depth per sample, whose interval boundaries and optical-depth moments are
// worked out by hand.
#include "rafDepthIntervals.h"
#include "rafDepthSlabs.h"
#include "rafImage.h"
#include "rafRenderer.h"
#include "rafTestHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace
{
raf::CameraSpec lookDownZ(double height, bool parallel)
{
  raf::CameraSpec c;
  c.position = { 0.0, 0.0, height };
  c.focalPoint = { 0.0, 0.0, 0.0 };
  c.viewUp = { 0.0, 1.0, 0.0 };
  c.parallelProjection = parallel;
  c.parallelScale = 0.5;
  c.viewAngle = 10.0;
  return c;
}

raf::Box unitBox()
{
  raf::Box b;
  for (int a = 0; a < 3; ++a)
  {
    b.lo[a] = -1.0;
    b.hi[a] = 1.0;
  }
  return b;
}
}

TEST(DepthSlabs, BoundariesSpanTheBoxAlongTheView)
{
  const raf::DepthSlabs s(lookDownZ(10.0, false), unitBox(), 4);
  const std::vector<double> want{ 9.0, 9.5, 10.0, 10.5, 11.0 };
  ASSERT_EQ(s.boundaries().size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
  {
    EXPECT_DOUBLE_EQ(s.boundaries()[i], want[i]);
  }
  // A diagonal view: the box's corners lie at +-sqrt(3) from the centre along the view.
  raf::CameraSpec d = lookDownZ(0.0, false);
  d.position = { 5.0, 5.0, 5.0 };
  d.viewUp = { 0.0, 0.0, 1.0 };
  const raf::DepthSlabs diag(d, unitBox(), 2);
  const double c = std::sqrt(75.0);
  EXPECT_NEAR(diag.boundaries()[0], c - std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(diag.boundaries()[1], c, 1e-12);
  EXPECT_NEAR(diag.boundaries()[2], c + std::sqrt(3.0), 1e-12);
  // An eye inside the box: the slabs start at the eye.
  const raf::DepthSlabs inside(lookDownZ(0.5, false), unitBox(), 3);
  EXPECT_DOUBLE_EQ(inside.boundaries().front(), 0.0);
  EXPECT_DOUBLE_EQ(inside.boundaries().back(), 1.5);
  EXPECT_THROW(raf::DepthSlabs(lookDownZ(10.0, false), unitBox(), 0), std::invalid_argument);
  EXPECT_THROW(raf::DepthSlabs(lookDownZ(10.0, false), unitBox(), raf::MaxDepthSlabs + 1),
    std::invalid_argument);
}

TEST(DepthSlabs, LayerOfDepthClampsAndFloors)
{
  const raf::DepthSlabs s(lookDownZ(10.0, false), unitBox(), 4);
  EXPECT_EQ(s.layerOf(8.0), 0);
  EXPECT_EQ(s.layerOf(9.0), 0);
  EXPECT_EQ(s.layerOf(9.49), 0);
  EXPECT_EQ(s.layerOf(9.5), 1);
  EXPECT_EQ(s.layerOf(10.75), 3);
  EXPECT_EQ(s.layerOf(11.0), 3);
  EXPECT_EQ(s.layerOf(40.0), 3);
  EXPECT_EQ(s.layerOf(std::nan("")), 0);
}

TEST(DepthSlabs, SplitCutsAtTheFirstSampleOfEachSlab)
{
  // Parallel view down z from z = 10: the view depth of sample m is t = m dt. With dt = 1/8 and
  // slabs [9, 9.5, 10, 10.5, 11], sample m is in slab floor((m - 72) / 4): cuts at 76, 80, 84.
  const raf::CameraSpec cam = lookDownZ(10.0, true);
  const raf::DepthSlabs s(cam, unitBox(), 4);
  const raf::RayCamera rays(cam, 4, 4);
  const raf::Ray ray = rays.ray(1, 2);
  std::int64_t cut[5];
  s.split(ray, 0.125, 72, 88, cut);
  const std::int64_t want[5] = { 72, 76, 80, 84, 89 };
  for (int l = 0; l < 5; ++l)
  {
    EXPECT_EQ(cut[l], want[l]) << "cut " << l;
  }
  // Samples outside the slabs go to the first and last one; empty slabs give empty ranges.
  s.split(ray, 0.125, 78, 79, cut);
  EXPECT_EQ(cut[0], 78);
  EXPECT_EQ(cut[1], 78);
  EXPECT_EQ(cut[2], 80);
  EXPECT_EQ(cut[3], 80);
  EXPECT_EQ(cut[4], 80);
  // Perspective rays: every sample lies in the range of the layer of its own view depth,
  // (p - P) . f computed from the point itself.
  const raf::CameraSpec pc = lookDownZ(6.0, false);
  const raf::DepthSlabs ps(pc, unitBox(), 7);
  const raf::RayCamera prays(pc, 9, 9);
  for (int x = 0; x < 9; ++x)
  {
    const raf::Ray r = prays.ray(x, (x * 5) % 9);
    const double dt = 0.0173;
    const std::int64_t first = 280, last = 410;
    std::int64_t c[8];
    ps.split(r, dt, first, last, c);
    for (std::int64_t m = first; m <= last; ++m)
    {
      const double t = m * dt;
      const raf::Vec3 p = r.origin + t * r.direction;
      const double z = (p - pc.position).z * -1.0; // f = (0, 0, -1)
      EXPECT_NEAR(ps.depthOf(r, t), z, 1e-12);
      const int l = ps.layerOf(ps.depthOf(r, t));
      EXPECT_TRUE(c[l] <= m && m < c[l + 1]) << "sample " << m << " of layer " << l;
    }
  }
}

TEST(DepthLayers, IntervalRafsOfAConstantVolumeCountTheirSamples)
{
  // Value 1 everywhere in [-1, 1]^3, opacity 0.3 for every value, 2 bins over [0, 2] (so bin 1),
  // a parallel view down z from z = 10 and dt = 1/8: every ray takes samples m = 72..88
  // (t = 9..11), and the 4 slabs hold 4, 4, 4 and 5 of them (conventions item 16).
  raftest::Volume vol(9, 9, 9, { -1.0, -1.0, -1.0 }, { 0.25, 0.25, 0.25 });
  vol.fill([](double, double, double) { return 1.0; });
  const raf::CameraSpec cam = lookDownZ(10.0, true);
  const raf::RayCamera camera(cam, 5, 4);
  raf::SamplingSettings sampling;
  sampling.sampleDistance = 0.125;
  sampling.unitDistance = 0.5;
  const raf::OpacityFunction opacity({ { 0.0, 0.3 }, { 2.0, 0.3 } });
  const raf::Renderer renderer(camera, vol.block(), sampling, opacity);
  const raf::BinSpec bins(2, 0.0, 2.0);
  const raf::DepthSlabs slabs(cam, vol.grid.bounds(), 4);

  raf::RafImage plain(5, 4, 2, true, true);
  const std::uint64_t plainSamples = raftest::renderWhole(renderer, bins, plain);
  raf::RafImage whole(5, 4, 2, true, true);
  std::vector<raf::RafImage> layers(4, raf::RafImage(5, 4, 2, true, true));
  std::vector<raf::RafTarget> targets;
  for (raf::RafImage& l : layers)
  {
    targets.push_back(l.target(false));
  }
  raf::RafTarget target = whole.target(false);
  target.slabs = &slabs;
  target.layers = targets.data();
  EXPECT_EQ(renderer.renderRaf(bins, target, 0, 4), plainSamples);
  EXPECT_EQ(plainSamples, 17u * 20u);

  const double alpha = 1.0 - std::pow(1.0 - 0.3, 0.125 / 0.5);
  const int counts[4] = { 4, 4, 4, 5 };
  const int firstSample[4] = { 72, 76, 80, 84 };
  for (int p = 0; p < 20; ++p)
  {
    // the whole ray's RAF is the unlayered one, bit for bit
    for (int k = 0; k < 2; ++k)
    {
      EXPECT_EQ(whole.attenuation[2 * p + k], plain.attenuation[2 * p + k]);
      EXPECT_EQ(whole.depthMoment[2 * p + k], plain.depthMoment[2 * p + k]);
      EXPECT_EQ(whole.opticalDepth[2 * p + k], plain.opticalDepth[2 * p + k]);
    }
    EXPECT_EQ(whole.transmittance[p], plain.transmittance[p]);
    for (int l = 0; l < 4; ++l)
    {
      double F = 0.0, D = 0.0, T = 1.0;
      for (int i = 0; i < counts[l]; ++i)
      {
        F += alpha * T;
        D += alpha * T * (firstSample[l] + i) * 0.125;
        T *= 1.0 - alpha;
      }
      const raf::RafImage& img = layers[static_cast<std::size_t>(l)];
      EXPECT_NEAR(img.attenuation[2 * p + 0], 0.0, 0.0);
      EXPECT_NEAR(img.attenuation[2 * p + 1], F, 1e-6) << "layer " << l;
      EXPECT_NEAR(img.transmittance[p], T, 1e-6) << "layer " << l;
      EXPECT_NEAR(img.depthMoment[2 * p + 1], D, 1e-5) << "layer " << l;
      EXPECT_NEAR(img.opticalDepth[2 * p + 1], -counts[l] * std::log(1.0 - alpha), 1e-6)
        << "layer " << l;
    }
    // composing the layers front to back gives the ray's RAF
    raf::RafImage c(1, 1, 2, true, true);
    for (int l = 0; l < 4; ++l)
    {
      const raf::RafImage& img = layers[static_cast<std::size_t>(l)];
      raf::compositeOver(2, 1, c.attenuation.data(), c.transmittance.data(), c.depthMoment.data(),
        c.opticalDepth.data(), &img.attenuation[2 * p], &img.transmittance[p],
        &img.depthMoment[2 * p], &img.opticalDepth[2 * p]);
    }
    EXPECT_NEAR(c.attenuation[1], plain.attenuation[2 * p + 1], 1e-6);
    EXPECT_NEAR(c.transmittance[0], plain.transmittance[p], 1e-6);
    EXPECT_NEAR(c.depthMoment[1], plain.depthMoment[2 * p + 1], 1e-5);
    EXPECT_NEAR(c.opticalDepth[1], plain.opticalDepth[2 * p + 1], 1e-6);
  }
}

TEST(DepthLayers, TargetWithoutLayerArraysIsRefused)
{
  raftest::Volume vol(3, 3, 3, { 0.0, 0.0, 0.0 }, { 1.0, 1.0, 1.0 });
  const raf::CameraSpec cam = lookDownZ(10.0, true);
  const raf::Renderer renderer(raf::RayCamera(cam, 2, 2), vol.block(), raf::SamplingSettings{},
    raf::OpacityFunction({ { 0.0, 0.5 }, { 1.0, 0.5 } }));
  const raf::DepthSlabs slabs(cam, vol.grid.bounds(), 2);
  raf::RafImage whole(2, 2, 1, true, false);
  raf::RafTarget target = whole.target(false);
  target.slabs = &slabs;
  EXPECT_THROW(renderer.renderRaf(raf::BinSpec(1, 0.0, 1.0), target, 0, 2), std::invalid_argument);
  std::vector<raf::RafImage> layers(2, raf::RafImage(2, 2, 1, false, false)); // no D
  std::vector<raf::RafTarget> targets{ layers[0].target(), layers[1].target() };
  target.layers = targets.data();
  EXPECT_THROW(renderer.renderRaf(raf::BinSpec(1, 0.0, 1.0), target, 0, 2), std::invalid_argument);
}

TEST(DepthIntervals, FineSlabsGoToTheIntervalOfTheirMiddleLogOpticalDepth)
{
  // Slabs letting through 3/4, 2/3, 1, 1/2, 1/2 and 1 of the light that reaches them: the
  // optical depth accumulated after each is C = ln 4/3, ln 2, ln 2, ln 4, ln 8, ln 8, so
  // G = ln(1 + C) = 0.2529, 0.5266, 0.5266, 0.8697, 1.1246, 1.1246, and the middles of the
  // slabs over the total G are 0.112, 0.347, 0.468, 0.621, 0.887, 1: L = 2 puts the first
  // three (below 1/2) in interval 0 (the opacity rule would have put the third in interval 1).
  const auto fixed = [](double transmitted) { return raf::fixedOpticalDepth(-std::log(transmitted)); };
  const std::uint64_t q[6] = { fixed(0.75), fixed(2.0 / 3.0), 0, fixed(0.5), fixed(0.5), 0 };
  int got[6];
  raf::assignIntervals(q, 6, 2, got);
  const int want2[6] = { 0, 0, 0, 1, 1, 1 };
  for (int j = 0; j < 6; ++j)
  {
    EXPECT_EQ(got[j], want2[j]) << "slab " << j;
  }
  // L = 4: thresholds 1/4, 1/2, 3/4 on those middles
  raf::assignIntervals(q, 6, 4, got);
  const int want4[6] = { 0, 1, 1, 2, 3, 3 };
  for (int j = 0; j < 6; ++j)
  {
    EXPECT_EQ(got[j], want4[j]) << "slab " << j;
  }
  // an empty pixel keeps everything in interval 0; an opaque sample is capped, not infinite
  const std::uint64_t none[3] = { 0, 0, 0 };
  raf::assignIntervals(none, 3, 2, got);
  EXPECT_EQ(got[0] + got[1] + got[2], 0);
  EXPECT_EQ(raf::fixedOpticalDepth(std::numeric_limits<double>::infinity()),
    static_cast<std::uint64_t>(raf::MaxSampleDepth * raf::FixedDepthScale));
  EXPECT_EQ(raf::fixedOpticalDepth(std::nan("")), 0u);
  EXPECT_EQ(raf::fixedOpticalDepth(-1.0), 0u);
  EXPECT_EQ(raf::fineSlabCount(1), 1);
  EXPECT_EQ(raf::fineSlabCount(4), 4 * raf::FineSlabsPerLayer);
  EXPECT_EQ(raf::fineSlabCount(64) % 64, 0);
  EXPECT_LE(raf::fineSlabCount(64), raf::MaxFineSlabs);
  // every layer count has slabs the renderer takes
  for (int L = 1; L <= raf::MaxDepthLayers; ++L)
  {
    EXPECT_NO_THROW(raf::DepthSlabs(lookDownZ(10.0, true), unitBox(), raf::fineSlabCount(L))) << L;
  }
}

TEST(DepthIntervals, ARayThroughSlabsOfKnownOpticalDepth)
{
  // A constant volume in [-1, 1]^3 seen down z from z = 10 in parallel, dt = u = 1/64, so every
  // ray takes the samples m = 576..704 (t = 9..11, 129 of them), each of optical depth
  // q = ln(2) / 8, and the optical depth after n samples is C = n q (total 129 q = 11.18,
  // G = ln(1 + C) = 2.4997 at the end).
  // L = 2 renders 16 fine slabs of 8 samples (the last 9); slab j ends at C = 8 (j + 1) q, and
  // its middle (ln(1 + 8 j q) + ln(1 + 8 (j + 1) q)) / 2 is below half the total G for j < 4:
  // layer 0 is 32 samples, layer 1 the other 97.
  // L = 4: 32 slabs of 4 (the last 5), the same middles against 1/4, 1/2, 3/4 of the total give
  // layers of 12, 16, 36 and 65 samples.
  // The optical-depth moments are measured from the box's front view depth, 9: sample m lies at
  // w = m / 64 - 9, so layer l of samples m0..m1 has M1 = q sum w and M2 = q sum w^2.
  ASSERT_EQ(raf::FineSlabsPerLayer, 8) << "the hand-worked slabs below assume 8 per layer";
  raftest::Volume vol(9, 9, 9, { -1.0, -1.0, -1.0 }, { 0.25, 0.25, 0.25 });
  vol.fill([](double, double, double) { return 1.0; });
  const raf::CameraSpec cam = lookDownZ(10.0, true);
  const int W = 3, H = 2, P = W * H;
  const raf::RayCamera camera(cam, W, H);
  raf::SamplingSettings sampling;
  sampling.sampleDistance = 1.0 / 64.0;
  sampling.unitDistance = 1.0 / 64.0;
  const double alpha = 1.0 - std::pow(2.0, -0.125);
  const raf::OpacityFunction opacity({ { 0.0, alpha }, { 2.0, alpha } });
  const raf::Renderer renderer(camera, vol.block(), sampling, opacity);
  const raf::BinSpec bins(2, 0.0, 2.0);
  const double origin = raf::momentOriginOf(cam, vol.grid.bounds());
  EXPECT_NEAR(origin, 9.0, 1e-12);
  raf::RafImage plain(W, H, 2, true, true, true);
  raf::RafTarget plainTarget = plain.target(false);
  plainTarget.momentOrigin = origin;
  renderer.renderRaf(bins, plainTarget, 0, H);
  const double q = std::log(2.0) / 8.0;

  struct Case
  {
    int layers;
    std::vector<int> samples; // per layer, by hand
  };
  // L = 16: 128 fine slabs of one sample (the last two); slab j's middle
  // (ln(1 + j q) + ln(1 + (j + 1) q)) / 2 against l / 16 of the total (worked out in double,
  // none within 5e-4 of a threshold) puts 2, 2, 3, 3, 4, 4, 5, 6, 7, 8, 9, 11, 12, 15, 18 samples
  // in layers 0..14 and the other 20 in layer 15: the back of the ray, which the opacity rule
  // put into the last layer whole, is spread over the layers.
  for (const Case& c : { Case{ 2, { 32, 97 } }, Case{ 4, { 12, 16, 36, 65 } },
         Case{ 16, { 2, 2, 3, 3, 4, 4, 5, 6, 7, 8, 9, 11, 12, 15, 18, 20 } } })
  {
    const int K = raf::fineSlabCount(c.layers);
    const raf::DepthSlabs slabs(cam, vol.grid.bounds(), K);
    raf::RafImage whole(W, H, 2, true, true, true);
    std::vector<raf::RafImage> fine(static_cast<std::size_t>(K), raf::RafImage(W, H, 2, true, true, true));
    std::vector<raf::RafTarget> targets;
    for (raf::RafImage& f : fine)
    {
      targets.push_back(f.target(false));
    }
    std::vector<std::uint64_t> depth(static_cast<std::size_t>(P * K), 0);
    raf::RafTarget target = whole.target(false);
    target.slabs = &slabs;
    target.layers = targets.data();
    target.slabDepth = depth.data();
    target.momentOrigin = origin;
    renderer.renderRaf(bins, target, 0, H);
    std::vector<const raf::RafImage*> pointers;
    for (const raf::RafImage& f : fine)
    {
      pointers.push_back(&f);
    }
    const std::vector<raf::RafImage> layers = raf::mergeFineSlabs(pointers, depth.data(), c.layers);
    ASSERT_EQ(layers.size(), static_cast<std::size_t>(c.layers));
    for (int p = 0; p < P; ++p)
    {
      int first = 576;
      for (int l = 0; l < c.layers; ++l)
      {
        const int n = c.samples[static_cast<std::size_t>(l)];
        double D = 0.0, T = 1.0, M1 = 0.0, M2 = 0.0;
        for (int i = 0; i < n; ++i)
        {
          D += alpha * T * (first + i) / 64.0;
          T *= 1.0 - alpha;
          const double w = (first + i) / 64.0 - 9.0;
          M1 += q * w;
          M2 += q * w * w;
        }
        EXPECT_NEAR(T, std::pow(2.0, -n / 8.0), 1e-12);
        const raf::RafImage& img = layers[static_cast<std::size_t>(l)];
        EXPECT_EQ(img.attenuation[2 * p + 0], 0.0f);
        EXPECT_NEAR(img.attenuation[2 * p + 1], 1.0 - T, 1e-6) << "L " << c.layers << " layer " << l;
        EXPECT_NEAR(img.transmittance[p], T, 1e-6) << "L " << c.layers << " layer " << l;
        EXPECT_NEAR(img.depthMoment[2 * p + 1], D, 2e-5) << "L " << c.layers << " layer " << l;
        EXPECT_NEAR(img.opticalDepth[2 * p + 1], n * std::log(2.0) / 8.0, 1e-5)
          << "L " << c.layers << " layer " << l;
        EXPECT_NEAR(img.moment1[2 * p + 1], M1, 1e-5 * (1.0 + M1)) << "L " << c.layers << " layer " << l;
        EXPECT_NEAR(img.moment2[2 * p + 1], M2, 1e-5 * (1.0 + M2)) << "L " << c.layers << " layer " << l;
        EXPECT_EQ(img.moment1[2 * p + 0], 0.0f);
        EXPECT_EQ(img.moment2[2 * p + 0], 0.0f);
        first += n;
      }
      // composing the layers gives the unlayered RAF
      raf::RafImage composed(1, 1, 2, true, true);
      for (const raf::RafImage& img : layers)
      {
        raf::compositeOver(2, 1, composed.attenuation.data(), composed.transmittance.data(),
          composed.depthMoment.data(), composed.opticalDepth.data(), &img.attenuation[2 * p],
          &img.transmittance[p], &img.depthMoment[2 * p], &img.opticalDepth[2 * p]);
      }
      EXPECT_NEAR(composed.attenuation[1], plain.attenuation[2 * p + 1], 1e-6);
      EXPECT_NEAR(composed.transmittance[0], plain.transmittance[p], 1e-6);
      EXPECT_NEAR(composed.depthMoment[1], plain.depthMoment[2 * p + 1], 1e-5);
      EXPECT_NEAR(composed.opticalDepth[1], plain.opticalDepth[2 * p + 1], 1e-5);
      // the moments add like Tau: the layers' sums are the whole ray's
      double m1 = 0.0, m2 = 0.0;
      for (const raf::RafImage& img : layers)
      {
        m1 += img.moment1[2 * p + 1];
        m2 += img.moment2[2 * p + 1];
      }
      EXPECT_NEAR(m1, plain.moment1[2 * p + 1], 1e-6 * plain.moment1[2 * p + 1]);
      EXPECT_NEAR(m2, plain.moment2[2 * p + 1], 1e-6 * plain.moment2[2 * p + 1]);
      // and the whole ray of a layered render is the unlayered one, bit for bit
      EXPECT_EQ(whole.moment1[2 * p + 1], plain.moment1[2 * p + 1]);
      EXPECT_EQ(whole.moment2[2 * p + 1], plain.moment2[2 * p + 1]);
    }
  }
}
