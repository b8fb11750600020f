// Every encoding written by the C++ store writer and read back by the C++ reader, within the
// bound docs/format.md states for it; and the files a store is made of (raf.json, data.csv,
// meta.json) hold what the format says.
#include "rafIoTestHelpers.h"

#include "rafCinemaIndex.h"
#include "rafEncodings.h"
#include "rafGmm.h"
#include "rafKde.h"
#include "rafPlanes.h"
#include "rafStoreReader.h"
#include "rafStoreWriter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using raftest::ScratchDir;

namespace
{
const std::vector<std::string> AllEncodings = { "float32", "png16", "png8", "gmm", "gmm-fixed",
  "kde" };

/// The per-plane quantisation bound scale / Qf / 2 of every value of an (H, W, C) array, plus
/// float32 rounding.
std::vector<double> planeBounds(const std::vector<float>& values, std::size_t planes, int bits)
{
  std::vector<double> lo(planes, INFINITY), hi(planes, -INFINITY);
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    if (std::isfinite(values[i]))
    {
      lo[i % planes] = std::min(lo[i % planes], double(values[i]));
      hi[i % planes] = std::max(hi[i % planes], double(values[i]));
    }
  }
  std::vector<double> bound(planes);
  for (std::size_t k = 0; k < planes; ++k)
  {
    const double scale = hi[k] > lo[k] ? hi[k] - lo[k] : 0.0;
    bound[k] = scale / ((1 << bits) - 1) / 2.0 + 1e-7 * std::max(std::fabs(hi[k]), 1.0);
  }
  return bound;
}

void expectWithinPlanes(const std::vector<float>& got, const std::vector<float>& want,
  std::size_t planes, int bits, const char* name)
{
  ASSERT_EQ(got.size(), want.size()) << name;
  const auto bound = planeBounds(want, planes, bits);
  for (std::size_t i = 0; i < got.size(); ++i)
  {
    if (std::isinf(want[i]))
    {
      EXPECT_EQ(got[i], want[i]) << name << " value " << i;
      continue;
    }
    ASSERT_NEAR(got[i], want[i], bound[i % planes]) << name << " value " << i;
  }
}

/// Sum over bins of each pixel.
std::vector<double> light(const std::vector<float>& f, int bins)
{
  std::vector<double> out(f.size() / bins, 0.0);
  for (std::size_t i = 0; i < f.size(); ++i)
  {
    out[i / bins] += f[i];
  }
  return out;
}
}

class EncodingRoundTrip : public ::testing::TestWithParam<std::string>
{
};

TEST_P(EncodingRoundTrip, ReadsBackWithinItsBound)
{
  const std::string encoding = GetParam();
  ScratchDir dir;
  const int W = 7, H = 5, N = 6;
  const raf::EntryData e = raftest::syntheticEntry(2, 1, W, H, N, 11, true, true, true);
  raf::writeStore(dir / "s.raf", { e }, { encoding, {} });
  raf::StoreReader store(dir / "s.raf");
  ASSERT_TRUE(store.isStore());
  ASSERT_EQ(store.size(), 1u);
  const raf::StoreEntry& r = store.entry();
  EXPECT_EQ(r.encoding(), encoding);
  EXPECT_EQ(r.formatVersion(), encoding == "float32" ? 1 : 2);
  EXPECT_EQ(r.timeStep(), 2);
  EXPECT_EQ(r.view(), 1);
  EXPECT_DOUBLE_EQ(r.time(), 0.2);
  EXPECT_EQ(r.width(), W);
  EXPECT_EQ(r.height(), H);
  EXPECT_EQ(r.bins(), N);
  EXPECT_EQ(r.channels(), (std::vector<std::string>{ "depth_moment", "optical_depth" }));
  const raf::EntryArrays a = r.readArrays();
  const auto& src = e.arrays;
  ASSERT_TRUE(std::any_of(src.opticalDepth.begin(), src.opticalDepth.end(),
    [](float v) { return std::isinf(v); })); // the opaque sample (+inf is kept exactly)
  // T and the channels: float32 exact, png8 in png8, 16-bit planes otherwise.
  const int bits = encoding == "png8" ? 8 : 16;
  if (encoding == "float32")
  {
    EXPECT_EQ(a.attenuation, src.attenuation);
    EXPECT_EQ(a.transmittance, src.transmittance);
    EXPECT_EQ(a.depthMoment, src.depthMoment);
    EXPECT_EQ(a.opticalDepth, src.opticalDepth);
  }
  else
  {
    expectWithinPlanes(a.transmittance, src.transmittance, 1, bits, "transmittance");
    expectWithinPlanes(a.depthMoment, src.depthMoment, N, bits, "depth_moment");
    expectWithinPlanes(a.opticalDepth, src.opticalDepth, N, bits, "optical_depth");
  }
  if (encoding == "png16" || encoding == "png8")
  {
    expectWithinPlanes(a.attenuation, src.attenuation, N, bits, "attenuation");
  }
  if (encoding == "gmm" || encoding == "gmm-fixed" || encoding == "kde")
  {
    // The models keep each pixel's light (up to K or M half-quanta of 16 bits) and are >= 0.
    const auto want = light(src.attenuation, N), got = light(a.attenuation, N);
    for (std::size_t p = 0; p < want.size(); ++p)
    {
      ASSERT_NEAR(got[p], want[p], 1e-4) << "pixel " << p;
    }
    for (float v : a.attenuation)
    {
      ASSERT_GE(v, 0.0f);
    }
  }
  // The ground truth is float32 in every encoding.
  ASSERT_TRUE(r.hasGroundTruth());
  const raf::GroundTruth gt = r.readGroundTruth();
  EXPECT_EQ(gt.rgb, e.groundTruth->rgb);
  EXPECT_EQ(gt.transmittance, e.groundTruth->transmittance);
  EXPECT_EQ(gt.background, e.groundTruth->background);
  EXPECT_FALSE(r.groundTruthPng().empty());
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, EncodingRoundTrip, ::testing::ValuesIn(AllEncodings),
  [](const auto& info)
  {
    std::string n = info.param;
    std::replace(n.begin(), n.end(), '-', '_');
    return n;
  });

TEST(Planes, QuantisationIsRoundToNearestOverTheFiniteRange)
{
  const std::vector<double> v = { 0.0, 0.25, 0.5, 1.0, INFINITY };
  const raf::QuantizedPlane q = raf::quantizePlane(v.data(), v.size(), 8, true, nullptr);
  EXPECT_EQ(q.offset, 0.0);
  EXPECT_EQ(q.scale, 1.0);
  // Qf = 254 with posinf: 0.25 * 254 + 0.5 = 64 -> 64; 0.5 * 254 = 127; the top code is +inf.
  EXPECT_EQ(q.codes, (std::vector<std::uint16_t>{ 0, 64, 127, 254, 255 }));
  const std::vector<std::uint8_t> mask = { 1, 1, 0, 0, 0 };
  const raf::QuantizedPlane m = raf::quantizePlane(v.data(), v.size(), 16, false, mask.data());
  EXPECT_EQ(m.scale, 0.25);
  EXPECT_EQ(m.codes, (std::vector<std::uint16_t>{ 0, 65535, 0, 0, 0 }));
}

TEST(Kde, DecodesAsTheDirectMatrixProduct)
{
  ScratchDir dir;
  const int N = 16, M = 8;
  const double h = 0.9;
  raf::EntryData e = raftest::syntheticEntry(0, 0, 4, 3, N, 5, false);
  raf::writeStore(dir / "k.raf", { e }, { "kde", { { "estimates", M }, { "bandwidth", h } } });
  const raf::StoreReader store(dir / "k.raf");
  const raf::StoreEntry& r = store.entry();
  EXPECT_EQ(r.meta()["encoding_params"]["estimates"], M);
  EXPECT_DOUBLE_EQ(r.meta()["arrays"]["attenuation"]["bandwidth"].get<double>(), h);
  const std::vector<float> got = r.readArray("attenuation");
  // Direct evaluation of the definition: E = A F, F^ = B E (independent of the matrix code).
  const std::size_t pixels = 12;
  auto phi = [h](double d) { return std::exp(-d * d / (2 * h * h)); };
  for (std::size_t p = 0; p < pixels; ++p)
  {
    std::vector<double> E(M, 0.0);
    for (int k = 0; k < N; ++k)
    {
      double col = 0;
      for (int m = 0; m < M; ++m)
      {
        col += phi((m + 0.5) * N / M - (k + 0.5));
      }
      for (int m = 0; m < M; ++m)
      {
        E[m] += phi((m + 0.5) * N / M - (k + 0.5)) / col * e.arrays.attenuation[p * N + k];
      }
    }
    for (int k = 0; k < N; ++k)
    {
      double want = 0;
      for (int m = 0; m < M; ++m)
      {
        double col = 0;
        for (int kk = 0; kk < N; ++kk)
        {
          col += phi((kk + 0.5) - (m + 0.5) * N / M);
        }
        want += phi((k + 0.5) - (m + 0.5) * N / M) / col * E[m];
      }
      // 16-bit estimates: within M half-quanta of the largest estimate plane.
      EXPECT_NEAR(got[p * N + k], want, 2e-4) << "pixel " << p << " bin " << k;
    }
  }
}

TEST(Kde, DefaultsAreHalfTheBinsAndAThirdOfTheirSpacing)
{
  EXPECT_EQ(raf::kde::defaultEstimates(16), 8);
  EXPECT_EQ(raf::kde::defaultEstimates(5), 3);
  EXPECT_EQ(raf::kde::defaultEstimates(1), 1);
  EXPECT_DOUBLE_EQ(raf::kde::defaultBandwidth(16, 8), 0.6);
  const auto a = raf::kde::encodeMatrix(16, 8, 0.6);
  for (int k = 0; k < 16; ++k)
  {
    double col = 0;
    for (int m = 0; m < 8; ++m)
    {
      col += a[m * 16 + k];
    }
    EXPECT_NEAR(col, 1.0, 1e-15);
  }
}

TEST(Gmm, RecoversKnownMixtures)
{
  // Two Gaussians per pixel, far apart, of known weight, mean and sigma, sampled at the bin
  // centres exactly as the format evaluates a mixture.
  const int N = 32, W = 4, H = 2;
  const std::size_t pixels = W * H;
  std::vector<float> f(pixels * N, 0.0f);
  std::vector<double> w0(pixels), m0(pixels), w1(pixels), m1(pixels);
  for (std::size_t p = 0; p < pixels; ++p)
  {
    w0[p] = 0.2 + 0.05 * p;
    m0[p] = 6.3 + 0.2 * p;
    w1[p] = 0.3;
    m1[p] = 22.5 - 0.3 * p;
    std::vector<double> row(N, 0.0);
    const double ws[2] = { w0[p], w1[p] }, ms[2] = { m0[p], m1[p] }, ss[2] = { 1.5, 2.0 };
    raf::gmm::evaluatePixel(2, ws, ms, ss, 1, N, row.data());
    for (int k = 0; k < N; ++k)
    {
      f[p * N + k] = static_cast<float>(row[k]);
    }
  }
  const raf::gmm::Mixtures m = raf::gmm::fit(f.data(), pixels, N, 4, 10);
  for (std::size_t p = 0; p < pixels; ++p)
  {
    ASSERT_EQ(m.count[p], 2) << "pixel " << p;
    EXPECT_NEAR(m.weight[p * 4 + 0], w0[p], 0.01);
    EXPECT_NEAR(m.weight[p * 4 + 1], w1[p], 0.01);
    EXPECT_NEAR(m.mean[p * 4 + 0], m0[p], 0.1);
    EXPECT_NEAR(m.mean[p * 4 + 1], m1[p], 0.1);
    EXPECT_NEAR(m.sigma[p * 4 + 0], 1.5, 0.1);
    EXPECT_NEAR(m.sigma[p * 4 + 1], 2.0, 0.1);
    EXPECT_EQ(m.sigma[p * 4 + 2], raf::gmm::MinSigma);
  }
  // Stored and decoded: close to the mixture, and gmm-fixed picks a sigma near the true ones.
  ScratchDir dir;
  raf::EntryData e;
  e.arrays.width = W;
  e.arrays.height = H;
  e.arrays.bins = N;
  e.arrays.attenuation = f;
  e.arrays.transmittance.assign(pixels, 0.5f);
  raf::writeStore(dir / "g.raf", { e }, { "gmm", {} });
  const auto got = raf::StoreReader(dir / "g.raf").entry().readArray("attenuation");
  for (std::size_t i = 0; i < f.size(); ++i)
  {
    ASSERT_NEAR(got[i], f[i], 5e-3) << "value " << i;
  }
  raf::writeStore(dir / "f.raf", { e }, { "gmm-fixed", {} });
  const double sigma =
    raf::StoreReader(dir / "f.raf").entry().meta()["arrays"]["attenuation"]["sigma"].get<double>();
  EXPECT_GE(sigma, 1.2);
  EXPECT_LE(sigma, 2.5);
}

TEST(Gmm, KMeansClustersFrom64Bins)
{
  const int N = 64;
  std::vector<float> f(N, 0.0f);
  std::vector<double> row(N, 0.0);
  const double ws[3] = { 0.2, 0.3, 0.1 }, ms[3] = { 10.5, 30.2, 50.0 }, ss[3] = { 2.0, 3.0, 1.0 };
  raf::gmm::evaluatePixel(3, ws, ms, ss, 1, N, row.data());
  std::copy(row.begin(), row.end(), f.begin());
  const raf::gmm::Mixtures m = raf::gmm::fit(f.data(), 1, N, 4, 10);
  ASSERT_EQ(m.count[0], 3);
  for (int j = 0; j < 3; ++j)
  {
    EXPECT_NEAR(m.weight[j], ws[j], 0.01);
    EXPECT_NEAR(m.mean[j], ms[j], 0.1);
  }
}

TEST(Store, IndexCinemaTableAndMetadata)
{
  ScratchDir dir;
  std::vector<raf::EntryData> entries = { raftest::syntheticEntry(1, 0, 3, 2, 2, 1, false, true),
    raftest::syntheticEntry(0, 0, 3, 2, 2, 2, false), raftest::syntheticEntry(0, 1, 3, 2, 2, 3) };
  entries[0].time = 0.1;
  entries[1].meta.timings = raf::Json{ { "total_s", 1.5 }, { "threads", 2 } };
  entries[1].meta.extra = raf::Json{ { "compositing", { { "strategy", "2-3 swap" } } } };
  raf::writeStore(dir / "s.raf", entries);
  const std::string index = raftest::readText(dir / "s.raf/raf.json");
  EXPECT_EQ(index,
    "{\n"
    "  \"format\": \"raf-store\",\n"
    "  \"format_version\": 1,\n"
    "  \"entries\": [\n"
    "    {\n"
    "      \"time_step\": 0,\n"
    "      \"time\": 0.0,\n"
    "      \"view\": 0,\n"
    "      \"path\": \"t000000_v000\"\n"
    "    },\n"
    "    {\n"
    "      \"time_step\": 0,\n"
    "      \"time\": 0.0,\n"
    "      \"view\": 1,\n"
    "      \"path\": \"t000000_v001\"\n"
    "    },\n"
    "    {\n"
    "      \"time_step\": 1,\n"
    "      \"time\": 0.1,\n"
    "      \"view\": 0,\n"
    "      \"path\": \"t000001_v000\"\n"
    "    }\n"
    "  ]\n"
    "}\n");
  EXPECT_EQ(raftest::readText(dir / "s.raf/data.csv"),
    "time,time_step,view,phi,theta,FILE,FILE_meta\n"
    "0.0,0,0,0.0,0.0,t000000_v000/preview.png,t000000_v000/meta.json\n"
    "0.0,0,1,0.0,0.0,t000000_v001/preview.png,t000000_v001/meta.json\n"
    "0.1,1,0,0.0,0.0,t000001_v000/ground_truth.png,t000001_v000/meta.json\n");
  const raf::StoreReader store(dir / "s.raf");
  EXPECT_EQ(store.timeSteps(), (std::vector<int>{ 0, 1 }));
  EXPECT_EQ(store.views(), (std::vector<int>{ 0, 1 }));
  const raf::Json& meta = store.entry(0, 0).meta();
  std::vector<std::string> keys;
  for (auto it = meta.begin(); it != meta.end(); ++it)
  {
    keys.push_back(it.key());
  }
  EXPECT_EQ(keys,
    (std::vector<std::string>{ "format", "format_version", "time_step", "time", "view", "array",
      "component", "range", "range_mode", "camera", "opacity", "sample_distance", "unit_distance",
      "timings", "source", "compositing", "generator", "size", "bins", "channels", "row_order",
      "encoding", "arrays" }));
  EXPECT_EQ(meta["generator"], raf::defaultGenerator());
  EXPECT_EQ(meta["channels"], raf::Json::array());
  const raf::EntryMeta d = store.entry(0, 0).describe();
  ASSERT_TRUE(d.camera);
  EXPECT_EQ(d.camera->position[2], 5.0);
  EXPECT_EQ(d.opacity.size(), 2u);
  EXPECT_EQ(*d.sampleDistance, 0.5);
  EXPECT_EQ(d.extra["compositing"]["strategy"], "2-3 swap");
  EXPECT_EQ(d.timings["threads"], 2);
  EXPECT_THROW(store.entry(), raf::StoreError);
  EXPECT_THROW(store.entry(5, 0), raf::StoreError);
  EXPECT_EQ(store.entry(1).timeStep(), 1);
}

TEST(Store, OpensEntriesAndTheirFiles)
{
  ScratchDir dir;
  raf::writeStore(dir / "s.raf", { raftest::syntheticEntry(0, 0, 3, 2, 2, 1) });
  for (const std::string p : { dir / "s.raf", dir / "s.raf/raf.json", dir / "s.raf/" })
  {
    EXPECT_TRUE(raf::StoreReader(p).isStore()) << p;
  }
  for (const std::string p : { dir / "s.raf/t000000_v000", dir / "s.raf/t000000_v000/meta.json" })
  {
    const raf::StoreReader r(p);
    EXPECT_FALSE(r.isStore()) << p;
    EXPECT_EQ(r.entry().readArray("transmittance").size(), 6u);
  }
  EXPECT_THROW(raf::StoreReader(dir / "nothing"), raf::StoreError);
  EXPECT_THROW(raf::StoreReader(dir.path()), raf::StoreError);
}

TEST(Json, FloatsAreWrittenAsPythonWritesThem)
{
  EXPECT_EQ(raf::pythonFloatRepr(0.0), "0.0");
  EXPECT_EQ(raf::pythonFloatRepr(-0.0), "-0.0");
  EXPECT_EQ(raf::pythonFloatRepr(1.0), "1.0");
  EXPECT_EQ(raf::pythonFloatRepr(0.1), "0.1");
  EXPECT_EQ(raf::pythonFloatRepr(1.0 / 3), "0.3333333333333333");
  EXPECT_EQ(raf::pythonFloatRepr(1e-4), "0.0001");
  EXPECT_EQ(raf::pythonFloatRepr(1e-5), "1e-05");
  EXPECT_EQ(raf::pythonFloatRepr(1.5e-7), "1.5e-07");
  EXPECT_EQ(raf::pythonFloatRepr(1e15), "1000000000000000.0");
  EXPECT_EQ(raf::pythonFloatRepr(1e16), "1e+16");
  EXPECT_EQ(raf::pythonFloatRepr(123456789.125), "123456789.125");
  EXPECT_EQ(raf::pythonFloatRepr(-2.5e100), "-2.5e+100");
  EXPECT_EQ(raf::pythonFloatRepr(3.4028234663852886e38), "3.4028234663852886e+38");
  const raf::Json doc = { { "a", { 1, 2.5, "x" } }, { "b", raf::Json::object() },
    { "c", { { { "d", nullptr } } } }, { "é", true } };
  EXPECT_EQ(raf::formatJson(doc, "doc"),
    "{\n  \"a\": [1, 2.5, \"x\"],\n  \"b\": {},\n  \"c\": [\n    {\n      \"d\": null\n    }\n  ],\n"
    "  \"\\u00e9\": true\n}\n");
  EXPECT_THROW(raf::formatJson(raf::Json{ { "x", { 1.0, NAN } } }, "doc"), std::invalid_argument);
}

// data.csv's view angles (docs/format.md, "data.csv"): cameras placed at known azimuth and
// elevation about the first camera's up axis come back as phi and theta; no camera, no angles.
TEST(CinemaIndex, ViewAnglesOfCameras)
{
  const double pi = 3.14159265358979323846;
  auto orbit = [&](double phiDeg, double thetaDeg)
  {
    // up = +z, front = -y, side = up x front = +x; focal point (1, 2, 3), radius 4.
    const double p = phiDeg * pi / 180, t = thetaDeg * pi / 180;
    const double d[3] = { std::cos(t) * std::sin(p), -std::cos(t) * std::cos(p), std::sin(t) };
    return raf::Json{ { "position", { 1 + 4 * d[0], 2 + 4 * d[1], 3 + 4 * d[2] } },
      { "focal_point", { 1.0, 2.0, 3.0 } }, { "view_up", { 0.0, 0.0, 1.0 } } };
  };
  const std::vector<std::pair<double, double>> want = { { 0, 0 }, { 90, 0 }, { 225, 30 },
    { 300, -45 }, { 10, 89 } };
  std::vector<raf::Json> cameras;
  for (const auto& w : want)
  {
    cameras.push_back(orbit(w.first, w.second));
  }
  cameras.push_back(raf::Json());
  const auto got = raf::viewAngles(cameras);
  ASSERT_EQ(got.size(), want.size() + 1);
  for (std::size_t i = 0; i < want.size(); ++i)
  {
    ASSERT_TRUE(got[i].has_value());
    EXPECT_NEAR(got[i]->first, want[i].first, 1e-9) << i;
    EXPECT_NEAR(got[i]->second, want[i].second, 1e-9) << i;
  }
  EXPECT_FALSE(got.back().has_value());
}
