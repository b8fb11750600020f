// The optical-depth moments in the store (docs/format.md, "Optical-depth moments"; conventions
// item 18): the arrays optical_depth_moment1 and optical_depth_moment2 of the entry and of every
// depth layer, written and read back in every encoding (float32 exactly; the quantising
// encodings store each bin's mean position mu = M1 / Tau and spread sd, and the reader gives
// back Tau mu and Tau (sd^2 + mu^2), checked here against the quantisation bound of mu and sd
// worked out from the original values; +inf kept), meta.json's moment_origin, and the writer's
// and reader's refusals.
#include "rafIoTestHelpers.h"

#include "rafEncodings.h"
#include "rafStoreReader.h"
#include "rafStoreWriter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using raftest::ScratchDir;

namespace
{
/// An entry whose pixels are made of 6 random samples each (alpha in [0, 0.4), a random bin, the
/// sample at depth w = 0.5 i + 0.25 from the moment origin), with F, T, D, Tau and
/// M1 = sum tau w, M2 = sum tau w^2 composited by hand; with `opaque` the last sample of pixel 0
/// has alpha 1 (Tau = M1 = M2 = +inf).
raf::EntryArrays momentArrays(int W, int H, int N, unsigned seed, bool opaque)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> alphaOf(0.0, 0.4);
  std::uniform_int_distribution<int> binOf(0, N - 1);
  raf::EntryArrays a;
  a.width = W;
  a.height = H;
  a.bins = N;
  const std::size_t pixels = static_cast<std::size_t>(W) * H;
  std::vector<double> F(pixels * N, 0.0), D(F), Tau(F), M1(F), M2(F);
  a.transmittance.assign(pixels, 1.0f);
  for (std::size_t p = 0; p < pixels; ++p)
  {
    double t = 1.0;
    for (int i = 0; i < 6; ++i)
    {
      const double alpha = (opaque && p == 0 && i == 5) ? 1.0 : alphaOf(rng);
      const std::size_t k = p * N + static_cast<std::size_t>(binOf(rng));
      const double w = 0.5 * i + 0.25, tau = alpha >= 1.0 ? INFINITY : -std::log1p(-alpha);
      F[k] += alpha * t;
      D[k] += alpha * t * (10.0 + w);
      Tau[k] += tau;
      M1[k] += tau * w;
      M2[k] += tau * w * w;
      t *= 1.0 - alpha;
    }
    a.transmittance[p] = static_cast<float>(t);
  }
  a.attenuation.assign(F.begin(), F.end());
  a.depthMoment.assign(D.begin(), D.end());
  a.opticalDepth.assign(Tau.begin(), Tau.end());
  a.opticalDepthMoment1.assign(M1.begin(), M1.end());
  a.opticalDepthMoment2.assign(M2.begin(), M2.end());
  return a;
}

raf::EntryData momentEntry(bool layered)
{
  raf::EntryData e = raftest::syntheticEntry(0, 0, 5, 4, 3, 7, true, false);
  e.arrays = momentArrays(5, 4, 3, 21, true);
  e.meta.momentOrigin = 10.0;
  if (layered)
  {
    e.layers = { momentArrays(5, 4, 3, 22, false), momentArrays(5, 4, 3, 23, true) };
    e.layerBoundaries = { 0.0, 0.5, 1.0 };
  }
  return e;
}

/// Half a quantum of each bin's finite range of `v` (16- or 8-bit planes), or a relative half
/// step of png16-log's 0.004 (also png-light's and png-depth's channels), plus float rounding.
std::vector<double> bound(const std::vector<double>& v, int N, const std::string& encoding)
{
  std::vector<double> lo(N, INFINITY), hi(N, -INFINITY), out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    if (std::isfinite(v[i]))
    {
      lo[i % N] = std::min(lo[i % N], v[i]);
      hi[i % N] = std::max(hi[i % N], v[i]);
    }
  }
  const bool log = encoding == "png16-log" || encoding == "png-light" || encoding == "png-depth";
  const int bits = encoding == "png8" ? 8 : 16;
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    out[i] = log ? 0.0021 * std::fabs(v[i]) + 1e-7
                 : (hi[i % N] - lo[i % N]) / ((1 << bits) - 1) / 2.0 +
        1e-6 * std::max(1.0, std::fabs(hi[i % N]));
  }
  return out;
}

/// The decoded moments against the originals: exact in float32; otherwise Tau, mu and sd each
/// within their encoding's bound, so M1 = Tau mu and M2 = Tau (sd^2 + mu^2) within the bound
/// that propagates (first order, plus the product of the errors); +inf exactly, 0 where Tau is 0.
void expectMoments(const raf::EntryArrays& got, const raf::EntryArrays& want,
  const std::string& encoding, const std::string& what)
{
  const int N = want.bins;
  ASSERT_EQ(got.opticalDepthMoment1.size(), want.opticalDepthMoment1.size()) << what;
  ASSERT_EQ(got.opticalDepthMoment2.size(), want.opticalDepthMoment2.size()) << what;
  if (encoding == "float32")
  {
    EXPECT_EQ(got.opticalDepthMoment1, want.opticalDepthMoment1) << what;
    EXPECT_EQ(got.opticalDepthMoment2, want.opticalDepthMoment2) << what;
    return;
  }
  const std::size_t n = want.opticalDepth.size();
  std::vector<double> tau(n), mu(n), sd(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    tau[i] = want.opticalDepth[i];
    const bool lit = std::isfinite(tau[i]) && tau[i] > 0;
    mu[i] = lit ? want.opticalDepthMoment1[i] / tau[i] : 0.0;
    sd[i] = lit ? std::sqrt(std::max(0.0, want.opticalDepthMoment2[i] / tau[i] - mu[i] * mu[i])) : 0.0;
  }
  const auto bt = bound(tau, N, encoding), bm = bound(mu, N, encoding), bs = bound(sd, N, encoding);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (std::isinf(tau[i]))
    {
      EXPECT_EQ(got.opticalDepthMoment1[i], INFINITY) << what << " value " << i;
      EXPECT_EQ(got.opticalDepthMoment2[i], INFINITY) << what << " value " << i;
      continue;
    }
    if (tau[i] == 0.0)
    {
      EXPECT_EQ(got.opticalDepthMoment1[i], 0.0f) << what << " value " << i;
      EXPECT_EQ(got.opticalDepthMoment2[i], 0.0f) << what << " value " << i;
      continue;
    }
    const double s2 = sd[i] * sd[i] + mu[i] * mu[i];
    const double b1 = bt[i] * mu[i] + tau[i] * bm[i] + bt[i] * bm[i];
    const double ds2 = 2 * sd[i] * bs[i] + bs[i] * bs[i] + 2 * mu[i] * bm[i] + bm[i] * bm[i];
    const double b2 = bt[i] * s2 + tau[i] * ds2 + bt[i] * ds2;
    EXPECT_NEAR(got.opticalDepthMoment1[i], want.opticalDepthMoment1[i], b1 + 1e-6 * std::fabs(want.opticalDepthMoment1[i]))
      << what << " value " << i << " in " << encoding;
    EXPECT_NEAR(got.opticalDepthMoment2[i], want.opticalDepthMoment2[i], b2 + 1e-6 * std::fabs(want.opticalDepthMoment2[i]))
      << what << " value " << i << " in " << encoding;
  }
}
}

TEST(OpticalDepthMoments, RoundTripInEveryEncodingWithLayers)
{
  for (const std::string enc : raf::encodingNames())
  {
    ScratchDir dir;
    const raf::EntryData e = momentEntry(true);
    raf::writeStore(dir / "s.raf", { e }, { enc, {} });
    const raf::StoreReader r(dir / "s.raf");
    const raf::StoreEntry& got = r.entry();
    EXPECT_EQ(got.channels(),
      (std::vector<std::string>{ "depth_moment", "optical_depth", "optical_depth_moments" }))
      << enc;
    EXPECT_EQ(got.momentOrigin(), 10.0) << enc;
    EXPECT_EQ(got.meta()["moment_origin"].get<double>(), 10.0) << enc;
    const raf::EntryArrays a = got.readArrays();
    expectMoments(a, e.arrays, enc, "entry");
    for (int l = 0; l < 2; ++l)
    {
      const raf::EntryArrays la = got.readLayer(l);
      const raf::EntryArrays& want = e.layers[static_cast<std::size_t>(l)];
      expectMoments(la, want, enc, "layer " + std::to_string(l));
    }
    // the files are named as the other channels' (docs/format.md)
    const std::string entry = dir / "s.raf/t000000_v000";
    const auto& rec = got.meta()["arrays"]["optical_depth_moment1"];
    if (enc == "float32")
    {
      EXPECT_EQ(rec["file"].get<std::string>(), "optical_depth_moment1.f32");
      EXPECT_EQ(raftest::listing(entry + "/layer_01").count("optical_depth_moment2.f32"), 1u);
    }
    else
    {
      EXPECT_EQ(raftest::listing(entry + "/optical_depth_moment1").count("bin_000.png"), 1u) << enc;
      EXPECT_EQ(raftest::listing(entry + "/layer_00/optical_depth_moment2").count("bin_002.png"), 1u)
        << enc;
      // stored in the record kind of depth_moment, as the forms mean and sd
      const std::string dm = got.meta()["arrays"]["depth_moment"]["encoding"].get<std::string>();
      EXPECT_EQ(rec["encoding"].get<std::string>(), dm) << enc;
      EXPECT_EQ(rec["form"].get<std::string>(), "mean") << enc;
      EXPECT_EQ(got.meta()["arrays"]["optical_depth_moment2"]["form"].get<std::string>(), "sd") << enc;
      EXPECT_EQ(got.meta()["depth_layers"]["arrays"][1]["optical_depth_moment2"]["form"].get<std::string>(), "sd") << enc;
    }
  }
}

TEST(OpticalDepthMoments, MetaJsonPlacesTheOriginAfterTheSampling)
{
  ScratchDir dir;
  raf::writeStore(dir / "s.raf", { momentEntry(false) }, {});
  const std::string text = raftest::readText(dir / "s.raf/t000000_v000/meta.json");
  const auto unit = text.find("\"unit_distance\"");
  const auto origin = text.find("\"moment_origin\": 10.0");
  const auto source = text.find("\"source\"");
  ASSERT_NE(origin, std::string::npos) << text;
  EXPECT_LT(unit, origin);
  EXPECT_LT(origin, source);
  EXPECT_NE(text.find("\"channels\": [\"depth_moment\", \"optical_depth\", \"optical_depth_moments\"]"),
    std::string::npos) << text;
  // without the moments there is no moment_origin
  raf::writeStore(dir / "p.raf", { raftest::syntheticEntry(0, 0, 4, 3, 3, 9, true) }, {});
  EXPECT_EQ(raftest::readText(dir / "p.raf/t000000_v000/meta.json").find("moment_origin"),
    std::string::npos);
}

TEST(OpticalDepthMoments, WriterRefusesIncompleteMoments)
{
  const auto refused = [](const raf::EntryData& e, const std::string& part)
  {
    try
    {
      raf::validateEntry(e);
      ADD_FAILURE() << "accepted; expected: " << part;
    }
    catch (const std::invalid_argument& x)
    {
      EXPECT_NE(std::string(x.what()).find(part), std::string::npos) << x.what();
    }
  };
  EXPECT_NO_THROW(raf::validateEntry(momentEntry(true)));
  auto e = momentEntry(false);
  e.meta.momentOrigin.reset();
  refused(e, "the optical-depth moments need meta 'moment_origin'");
  e = momentEntry(false);
  e.meta.momentOrigin = NAN;
  refused(e, "'moment_origin' must be a finite number");
  e = momentEntry(false);
  e.arrays.opticalDepthMoment2.clear();
  refused(e, "go together and with 'optical_depth'");
  e = momentEntry(false);
  e.arrays.opticalDepth.clear();
  refused(e, "go together and with 'optical_depth'");
  e = momentEntry(false);
  e.arrays.opticalDepthMoment1[4] = NAN;
  refused(e, "'optical_depth_moment1' holds NaN or -inf");
  e = momentEntry(false);
  e.arrays.opticalDepthMoment2.pop_back();
  refused(e, "'optical_depth_moment2' must hold H * W * N");
  e = momentEntry(true);
  e.layers[1].opticalDepthMoment1.clear();
  e.layers[1].opticalDepthMoment2.clear();
  refused(e, "depth layer 1: size, bins and channels must be the entry's");
}

TEST(OpticalDepthMoments, ReaderRefusesAMissingOriginOrAHalfChannel)
{
  ScratchDir dir;
  raf::writeStore(dir / "s.raf", { momentEntry(false) }, {});
  const std::string meta = dir / "s.raf/t000000_v000/meta.json";
  const std::string original = raftest::readText(meta);
  const auto edit = [&](const std::string& from, const std::string& to)
  {
    std::string t = original;
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    raftest::writeText(meta, t);
  };
  const auto fails = [&](const std::string& part)
  {
    try
    {
      raf::StoreReader r(dir / "s.raf");
      ADD_FAILURE() << "opened; expected: " << part;
    }
    catch (const raf::StoreError& x)
    {
      EXPECT_NE(std::string(x.what()).find(part), std::string::npos) << x.what();
      EXPECT_NE(std::string(x.what()).find("meta.json"), std::string::npos) << x.what();
    }
  };
  edit("\"moment_origin\": 10.0,", "");
  fails("'moment_origin' must be a finite number (the view depth");
  edit("\"moment_origin\": 10.0", "\"moment_origin\": \"near\"");
  fails("'moment_origin' must be a finite number");
  edit("\"optical_depth\", \"optical_depth_moments\"]", "\"optical_depth_moments\"]");
  fails("lists optical_depth_moments without optical_depth");
  raftest::writeText(meta, original);
  EXPECT_NO_THROW(raf::StoreReader r(dir / "s.raf"));
}
