// The optical-depth moments (channel optical_depth_moments, docs/conventions.md): M1 = sum of
// tau_i w_i and M2 = sum of tau_i w_i^2 per bin, w_i the sample's view depth minus the moment
// origin (the nearest view depth of the whole box). Checked against the samples of perspective
// rays worked out here from their positions, against the opaque case (+inf like Tau), against
// the render without the channel (the other arrays unchanged, bit for bit) and for the
// composition operator (moments add).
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
raf::CameraSpec perspective()
{
  raf::CameraSpec c;
  c.position = { 0.3, -0.2, 6.0 };
  c.focalPoint = { 0.0, 0.0, 0.0 };
  c.viewUp = { 0.0, 1.0, 0.0 };
  c.viewAngle = 20.0;
  return c;
}
}

TEST(OpticalDepthMoments, MomentOriginIsTheBoxsNearestViewDepth)
{
  raf::Box b;
  for (int a = 0; a < 3; ++a)
  {
    b.lo[a] = -1.0;
    b.hi[a] = 1.0;
  }
  raf::CameraSpec c;
  c.position = { 0.0, 0.0, 10.0 };
  EXPECT_NEAR(raf::momentOriginOf(c, b), 9.0, 1e-12);
  // along the diagonal the nearest corner lies sqrt(3) in front of the centre
  c.position = { 5.0, 5.0, 5.0 };
  c.viewUp = { 0.0, 0.0, 1.0 };
  EXPECT_NEAR(raf::momentOriginOf(c, b), std::sqrt(75.0) - std::sqrt(3.0), 1e-12);
  // an eye inside the box measures from the eye
  c.position = { 0.0, 0.0, 0.5 };
  c.viewUp = { 0.0, 1.0, 0.0 };
  EXPECT_EQ(raf::momentOriginOf(c, b), 0.0);
}

TEST(OpticalDepthMoments, PerspectiveRaysSumTheirSamplesViewDepths)
{
  // A volume whose value is x + 2 (in [1, 3] over [-1, 1]^3) cut into 4 bins over [1, 3], an
  // opacity rising with the value: each ray's samples fall into several bins with different
  // optical depths. The truth is summed here sample by sample from the samples' positions:
  // m dt for every m whose point lies in the box, value x + 2 (trilinear interpolation is exact
  // on a linear field), the opacity corrected as in contract section 4.
  raftest::Volume vol(9, 9, 9, { -1.0, -1.0, -1.0 }, { 0.25, 0.25, 0.25 });
  vol.fill([](double x, double, double) { return x + 2.0; });
  const raf::CameraSpec cam = perspective();
  const int W = 6, H = 5;
  const raf::RayCamera camera(cam, W, H);
  raf::SamplingSettings sampling;
  sampling.sampleDistance = 0.05;
  sampling.unitDistance = 0.5;
  const raf::OpacityFunction opacity({ { 1.0, 0.05 }, { 3.0, 0.6 } });
  const raf::Renderer renderer(camera, vol.block(), sampling, opacity);
  const int N = 4;
  const raf::BinSpec bins(N, 1.0, 3.0);
  const double origin = raf::momentOriginOf(cam, vol.grid.bounds());

  raf::RafImage img(W, H, N, true, true, true);
  raf::RafTarget target = img.target(false);
  target.momentOrigin = origin;
  renderer.renderRaf(bins, target, 0, H);
  raf::RafImage plain(W, H, N, true, true);
  raftest::renderWhole(renderer, bins, plain);

  const raf::Vec3 f = raf::normalize(cam.focalPoint - cam.position);
  int checked = 0;
  for (int y = 0; y < H; ++y)
  {
    for (int x = 0; x < W; ++x)
    {
      const raf::Ray ray = camera.ray(x, y);
      std::vector<double> tau(N, 0.0), m1(N, 0.0), m2(N, 0.0);
      for (int m = 0; m < 400; ++m)
      {
        const double t = m * sampling.sampleDistance;
        const raf::Vec3 p = ray.origin + t * ray.direction;
        if (std::abs(p.x) > 1.0 || std::abs(p.y) > 1.0 || std::abs(p.z) > 1.0)
        {
          continue;
        }
        const double v = p.x + 2.0;
        const double a = 0.05 + (v - 1.0) / 2.0 * 0.55;
        const double alpha = 1.0 - std::pow(1.0 - a, sampling.sampleDistance / sampling.unitDistance);
        const int k = std::min(N - 1, static_cast<int>(std::floor((v - 1.0) / 2.0 * N)));
        const double w = raf::dot(p - cam.position, f) - origin;
        const double s = -std::log(1.0 - alpha);
        tau[k] += s;
        m1[k] += s * w;
        m2[k] += s * w * w;
      }
      const std::size_t base = static_cast<std::size_t>((y * W + x) * N);
      for (int k = 0; k < N; ++k)
      {
        EXPECT_NEAR(img.opticalDepth[base + k], tau[k], 1e-5 * (1.0 + tau[k]));
        EXPECT_NEAR(img.moment1[base + k], m1[k], 1e-5 * (1.0 + m1[k])) << x << "," << y << " bin " << k;
        EXPECT_NEAR(img.moment2[base + k], m2[k], 1e-5 * (1.0 + m2[k])) << x << "," << y << " bin " << k;
        checked += m1[k] > 0.0 ? 1 : 0;
        // the other channels are the render's without the moments, bit for bit
        EXPECT_EQ(img.attenuation[base + k], plain.attenuation[base + k]);
        EXPECT_EQ(img.depthMoment[base + k], plain.depthMoment[base + k]);
        EXPECT_EQ(img.opticalDepth[base + k], plain.opticalDepth[base + k]);
      }
      EXPECT_EQ(img.transmittance[static_cast<std::size_t>(y * W + x)],
        plain.transmittance[static_cast<std::size_t>(y * W + x)]);
    }
  }
  EXPECT_GT(checked, W * H); // most rays meet several bins
}

TEST(OpticalDepthMoments, AnOpaqueSampleMakesThemInfiniteLikeTau)
{
  raftest::Volume vol(5, 5, 5, { -1.0, -1.0, -1.0 }, { 0.5, 0.5, 0.5 });
  vol.fill([](double, double, double) { return 1.0; });
  raf::CameraSpec cam;
  cam.position = { 0.0, 0.0, 1.0 }; // on the box's front face: the first sample has w = 0
  cam.focalPoint = { 0.0, 0.0, 0.0 };
  cam.parallelProjection = true;
  cam.parallelScale = 0.5;
  const raf::Renderer renderer(raf::RayCamera(cam, 2, 2), vol.block(), raf::SamplingSettings{},
    raf::OpacityFunction({ { 0.0, 1.0 }, { 2.0, 1.0 } }));
  raf::RafImage img(2, 2, 1, false, true, true);
  raf::RafTarget target = img.target(false);
  target.momentOrigin = raf::momentOriginOf(cam, vol.grid.bounds());
  EXPECT_EQ(target.momentOrigin, 0.0);
  renderer.renderRaf(raf::BinSpec(1, 0.0, 2.0), target, 0, 2);
  const double inf = std::numeric_limits<double>::infinity();
  for (int p = 0; p < 4; ++p)
  {
    EXPECT_EQ(img.opticalDepth[p], inf);
    EXPECT_EQ(img.moment1[p], inf);
    EXPECT_EQ(img.moment2[p], inf);
  }
}

TEST(OpticalDepthMoments, TargetsWithoutTheirCompanionsAreRefused)
{
  raftest::Volume vol(3, 3, 3, { 0.0, 0.0, 0.0 }, { 1.0, 1.0, 1.0 });
  raf::CameraSpec cam;
  cam.position = { 1.0, 1.0, 10.0 };
  cam.focalPoint = { 1.0, 1.0, 0.0 };
  const raf::Renderer renderer(raf::RayCamera(cam, 2, 2), vol.block(), raf::SamplingSettings{},
    raf::OpacityFunction({ { 0.0, 0.5 }, { 1.0, 0.5 } }));
  const raf::BinSpec bins(1, 0.0, 1.0);
  raf::RafImage img(2, 2, 1, false, true, true);
  raf::RafTarget noTau = img.target(false);
  noTau.opticalDepth = nullptr;
  EXPECT_THROW(renderer.renderRaf(bins, noTau, 0, 2), std::invalid_argument);
  raf::RafTarget one = img.target(false);
  one.moment2 = nullptr;
  EXPECT_THROW(renderer.renderRaf(bins, one, 0, 2), std::invalid_argument);
  raf::RafTarget nanOrigin = img.target(false);
  nanOrigin.momentOrigin = std::nan("");
  EXPECT_THROW(renderer.renderRaf(bins, nanOrigin, 0, 2), std::invalid_argument);
}

TEST(OpticalDepthMoments, CompositionAddsThem)
{
  raf::RafImage front(2, 1, 2, false, true, true), back(2, 1, 2, false, true, true);
  for (int i = 0; i < 4; ++i)
  {
    front.attenuation[i] = 0.1f * (i + 1);
    back.attenuation[i] = 0.05f * (i + 1);
    front.opticalDepth[i] = 0.5f + i;
    back.opticalDepth[i] = 0.25f * i;
    front.moment1[i] = 1.0f + i;
    back.moment1[i] = 2.0f * i;
    front.moment2[i] = 3.0f + i;
    back.moment2[i] = 0.5f * i;
  }
  front.transmittance = { 0.5f, 0.25f };
  back.transmittance = { 0.8f, 0.9f };
  raf::RafImage c = front;
  raf::compositeOver(c, back);
  for (int i = 0; i < 4; ++i)
  {
    EXPECT_EQ(c.moment1[i], front.moment1[i] + back.moment1[i]);
    EXPECT_EQ(c.moment2[i], front.moment2[i] + back.moment2[i]);
    EXPECT_EQ(c.opticalDepth[i], front.opticalDepth[i] + back.opticalDepth[i]);
    EXPECT_EQ(c.attenuation[i], front.attenuation[i] + front.transmittance[i / 2] * back.attenuation[i]);
  }
  raf::RafImage without(2, 1, 2, false, true);
  EXPECT_THROW(raf::compositeOver(c, without), std::invalid_argument);
}
