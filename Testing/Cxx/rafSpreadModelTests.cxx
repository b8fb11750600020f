// The spread model of one depth interval (Library/Core/rafSpreadModel, the port of
// Python/raf/spread.py), against cases worked out here from the samples of a ray: factors 1 give
// the RAF back, bins in disjoint stretches give the layer model in their true order, bins
// spread over the same stretch give the homogeneous mixture, T' = exp(-sum_k s_k Tau_k)
// exactly, sum_k F' + T' = 1, opaque pixels keep the RAF's light; and the layered method of
// rafReconstruction uses the model per interval when the interval holds Tau and the moments.
#include "rafReconstruction.h"
#include "rafSpreadModel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace
{
struct Sample
{
  int bin;
  double tau; ///< optical depth -ln(1 - alpha)
  double w;   ///< position along the ray
};

/// The RAF of one interval worked out from its samples, front to back, stored as float32.
struct Interval
{
  std::vector<float> F, Tau, M1, M2;
  float T = 1.0f;
};

Interval integrate(const std::vector<Sample>& ray, int n)
{
  std::vector<double> F(n, 0.0), Tau(n, 0.0), M1(n, 0.0), M2(n, 0.0);
  double T = 1.0;
  for (const Sample& x : ray)
  {
    F[x.bin] += T * -std::expm1(-x.tau);
    T *= std::exp(-x.tau);
    Tau[x.bin] += x.tau;
    M1[x.bin] += x.tau * x.w;
    M2[x.bin] += x.tau * x.w * x.w;
  }
  Interval r;
  r.F.assign(F.begin(), F.end());
  r.Tau.assign(Tau.begin(), Tau.end());
  r.M1.assign(M1.begin(), M1.end());
  r.M2.assign(M2.begin(), M2.end());
  r.T = static_cast<float>(T);
  return r;
}

/// m samples of bin k, evenly over [w0, w1], total optical depth tau.
void slab(std::vector<Sample>& ray, int k, double w0, double w1, double tau, int m)
{
  for (int i = 0; i < m; ++i)
  {
    ray.push_back({ k, tau / m, w0 + (w1 - w0) * (i + 0.5) / m });
  }
}

double modulate(const Interval& r, const std::vector<double>& s, std::vector<double>& Fp)
{
  raf::SpreadScratch w;
  Fp.assign(s.size(), -1.0);
  return raf::spreadModulate(r.F.data(), r.Tau.data(), r.M1.data(), r.M2.data(),
    static_cast<int>(s.size()), s.data(), Fp.data(), w);
}

/// Rings: the bins interleaved along the ray in thin runs (what no order of whole layers fits).
std::vector<Sample> rings(std::mt19937& rng, int n, int samples)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Sample> ray;
  for (int i = 0; i < samples; ++i)
  {
    const int k = static_cast<int>(n * (0.5 + 0.5 * std::sin(0.7 * i))) % n;
    ray.push_back({ k, 0.08 * u(rng), 2.0 + 0.01 * i });
  }
  return ray;
}
}

TEST(SpreadModel, FactorsOneGiveTheRafBack)
{
  std::mt19937 rng(7);
  const int n = 5;
  const Interval r = integrate(rings(rng, n, 300), n);
  std::vector<double> Fp;
  const double Tp = modulate(r, std::vector<double>(n, 1.0), Fp);
  double tau = 0.0;
  for (int k = 0; k < n; ++k)
  {
    tau += r.Tau[k];
    EXPECT_NEAR(Fp[k], r.F[k], 1e-6) << "bin " << k;
  }
  EXPECT_NEAR(Tp, std::exp(-tau), 1e-15);
  EXPECT_NEAR(Tp, r.T, 1e-6);
}

TEST(SpreadModel, DisjointBinsAreTheLayerModelInTheirTrueOrder)
{
  // bin 2 at the front over [1, 2], bin 0 behind over [3, 4.5], bin 1 empty: order 2, 0.
  const int n = 3;
  std::vector<Sample> ray;
  slab(ray, 2, 1.0, 2.0, 0.9, 40);
  slab(ray, 0, 3.0, 4.5, 1.7, 60);
  const Interval r = integrate(ray, n);
  for (const std::vector<double>& s : { std::vector<double>{ 1.0, 1.0, 1.0 },
         std::vector<double>{ 0.3, 2.0, 2.5 }, std::vector<double>{ 4.0, 1.0, 0.0 },
         std::vector<double>{ 0.0, 0.5, 0.2 } })
  {
    std::vector<double> Fp;
    const double Tp = modulate(r, s, Fp);
    const double front = s[2] * 0.9, back = s[0] * 1.7;
    EXPECT_NEAR(Fp[2], -std::expm1(-front), 1e-6);
    EXPECT_NEAR(Fp[0], std::exp(-front) * -std::expm1(-back), 1e-6);
    EXPECT_EQ(Fp[1], 0.0);
    EXPECT_NEAR(Tp, std::exp(-front - back), 1e-7);
  }
  // The model itself (no ratio carried), in double: exactly the layers.
  std::vector<double> Tau(3, 0.0), M1(3, 0.0), M2(3, 0.0), mu(3), half(3), M(3);
  for (const Sample& x : ray)
  {
    Tau[x.bin] += x.tau;
    M1[x.bin] += x.tau * x.w;
    M2[x.bin] += x.tau * x.w * x.w;
  }
  raf::spreadExtent(Tau.data(), M1.data(), M2.data(), n, mu.data(), half.data());
  EXPECT_NEAR(mu[2], 1.5, 1e-12);
  EXPECT_EQ(mu[1], 0.0);
  EXPECT_NEAR(mu[0], 3.75, 1e-12);
  // m evenly placed samples over a length l: half-width sqrt(3) sd = l/2 sqrt(1 - 1/m^2)
  EXPECT_NEAR(half[0], 0.75 * std::sqrt(1.0 - 1.0 / 3600.0), 1e-9);
  raf::SpreadScratch w;
  const std::vector<double> s = { 0.6, 3.0, 1.8 };
  raf::spreadModelAttenuation(Tau.data(), mu.data(), half.data(), s.data(), n, M.data(), w);
  EXPECT_NEAR(M[2], -std::expm1(-1.8 * 0.9), 1e-13);
  EXPECT_NEAR(M[0], std::exp(-1.8 * 0.9) * -std::expm1(-0.6 * 1.7), 1e-13);
  EXPECT_EQ(M[1], 0.0);
}

TEST(SpreadModel, BinsOverTheSameStretchAreAHomogeneousMixture)
{
  const int n = 3;
  const std::vector<double> Tau = { 0.4, 1.1, 0.7 }, s = { 2.0, 0.5, 1.3 };
  const std::vector<double> mu = { 5.0, 5.0, 5.0 }, half = { 0.25, 0.25, 0.25 };
  std::vector<double> M(n);
  raf::SpreadScratch w;
  raf::spreadModelAttenuation(Tau.data(), mu.data(), half.data(), s.data(), n, M.data(), w);
  double S = 0.0;
  for (int k = 0; k < n; ++k)
  {
    S += s[k] * Tau[k];
  }
  for (int k = 0; k < n; ++k)
  {
    EXPECT_NEAR(M[k], s[k] * Tau[k] / S * -std::expm1(-S), 1e-13) << "bin " << k;
  }
}

TEST(SpreadModel, TransmittanceIsExactAndTheLightAddsUpToOne)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> factor(0.0, 4.0);
  const int n = 6;
  for (int trial = 0; trial < 50; ++trial)
  {
    const Interval r = integrate(rings(rng, n, 50 + 7 * trial), n);
    std::vector<double> s(n);
    double tau = 0.0;
    for (int k = 0; k < n; ++k)
    {
      s[k] = trial % 5 == 0 && k == 1 ? 0.0 : factor(rng);
      tau += s[k] == 0.0 ? 0.0 : s[k] * r.Tau[k];
    }
    std::vector<double> Fp;
    const double Tp = modulate(r, s, Fp);
    EXPECT_DOUBLE_EQ(Tp, std::exp(-tau));
    double sum = Tp;
    for (int k = 0; k < n; ++k)
    {
      EXPECT_GE(Fp[k], 0.0);
      if (s[k] == 0.0)
      {
        EXPECT_EQ(Fp[k], 0.0) << "a bin removed keeps no light";
      }
      sum += Fp[k];
    }
    EXPECT_NEAR(sum, 1.0, 1e-12) << "trial " << trial;
  }
}

TEST(SpreadModel, OpaquePixelsKeepTheRafsLightScaledToTheExactTransmittance)
{
  // An opaque sample: Tau and the moments +inf in bin 1 (alpha = 1), bin 0 in front of it.
  const float inf = std::numeric_limits<float>::infinity();
  Interval r;
  r.F = { 0.3f, 0.7f, 0.0f };
  r.Tau = { -std::log(0.7f), inf, 0.0f };
  r.M1 = { 0.1f, inf, 0.0f };
  r.M2 = { 0.05f, inf, 0.0f };
  r.T = 0.0f;
  std::vector<double> Fp;
  double Tp = modulate(r, { 2.0, 0.5, 1.0 }, Fp);
  EXPECT_EQ(Tp, 0.0);
  EXPECT_NEAR(Fp[0], 0.3, 1e-7);
  EXPECT_NEAR(Fp[1], 0.7, 1e-7);
  // removing the opaque bin: T' = exp(-s_0 Tau_0) exactly, its light goes, bin 0's is rescaled
  Tp = modulate(r, { 2.0, 0.0, 1.0 }, Fp);
  EXPECT_DOUBLE_EQ(Tp, std::exp(-2.0 * static_cast<double>(r.Tau[0])));
  EXPECT_EQ(Fp[1], 0.0);
  EXPECT_NEAR(Fp[0], 1.0 - Tp, 1e-15);
}

TEST(SpreadModel, LayeredUsesTheModelPerIntervalWithTheMoments)
{
  // Two intervals, each one bin over its own stretch (bin 1 in front, bin 0 behind): the layered
  // method with the moments must give the layer model of the whole ray in the true order.
  const int n = 2;
  std::vector<Sample> a, b;
  slab(a, 1, 0.0, 1.0, 0.8, 30);
  slab(b, 0, 1.5, 2.0, 1.2, 30);
  const Interval ra = integrate(a, n), rb = integrate(b, n);
  auto pixel = [](const Interval& r, bool moments)
  {
    raf::RafPixel p;
    p.F = r.F.data();
    p.T = r.T;
    p.Tau = r.Tau.data();
    p.M1 = moments ? r.M1.data() : nullptr;
    p.M2 = moments ? r.M2.data() : nullptr;
    return p;
  };
  const std::vector<double> s = { 0.4, 2.2 };
  const raf::RafPixel layers[2] = { pixel(ra, true), pixel(rb, true) };
  std::vector<double> Fp(n), Fl(n);
  raf::ModulationScratch w;
  const double Tp = raf::modulateLayers(
    layers, 2, n, s.data(), raf::ModulationMethod::Layers, Fp.data(), Fl.data(), w);
  EXPECT_NEAR(Fp[1], -std::expm1(-2.2 * 0.8), 1e-6);
  EXPECT_NEAR(Fp[0], std::exp(-2.2 * 0.8) * -std::expm1(-0.4 * 1.2), 1e-6);
  EXPECT_NEAR(Tp, std::exp(-2.2 * 0.8 - 0.4 * 1.2), 1e-7);

  // The same ray as one interval: method layers (the fallback without the moments) puts bin 0
  // in front (scalar order), which is wrong here; with the moments the model places them.
  std::vector<Sample> c;
  slab(c, 1, 0.0, 1.0, 0.8, 30);
  slab(c, 0, 1.5, 2.0, 1.2, 30);
  const Interval rc = integrate(c, n);
  const std::vector<double> s2 = { 3.0, 0.3 };
  const raf::RafPixel with = pixel(rc, true), without = pixel(rc, false);
  const double Tw = raf::modulateLayers(
    &with, 1, n, s2.data(), raf::ModulationMethod::Layers, Fp.data(), Fl.data(), w);
  EXPECT_NEAR(Fp[1], -std::expm1(-0.3 * 0.8), 1e-6);
  EXPECT_NEAR(Fp[0], std::exp(-0.3 * 0.8) * -std::expm1(-3.0 * 1.2), 1e-6);
  EXPECT_NEAR(Tw, std::exp(-0.3 * 0.8 - 3.0 * 1.2), 1e-7);
  raf::modulateLayers(
    &without, 1, n, s2.data(), raf::ModulationMethod::Layers, Fp.data(), Fl.data(), w);
  EXPECT_GT(std::abs(Fp[1] - -std::expm1(-0.3 * 0.8)), 1e-2) << "the scalar order is wrong here";
}
