// Bad input on both sides: the writer refuses bad arrays, metadata and parameters before it
// creates anything; the reader refuses damaged and inconsistent stores with a StoreError naming
// the file and the entry (docs/format.md, "Errors a reader reports").
#include "rafIoTestHelpers.h"

#include "rafPng.h"
#include "rafStoreError.h"
#include "rafStoreReader.h"
#include "rafStoreWriter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using raftest::ScratchDir;

namespace
{
/// Runs `f`, expects an exception of type E whose message contains every one of `parts`.
template <typename E>
void expectError(const std::function<void()>& f, const std::vector<std::string>& parts)
{
  try
  {
    f();
  }
  catch (const E& e)
  {
    const std::string what = e.what();
    for (const auto& p : parts)
    {
      EXPECT_NE(what.find(p), std::string::npos) << "message: " << what << "\nlacks: " << p;
    }
    return;
  }
  catch (const std::exception& e)
  {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return;
  }
  ADD_FAILURE() << "no exception; expected one mentioning " << parts.at(0);
}

/// Expects the writer to refuse `e` (in `encoding`) through every entry point, leaving `dir`
/// exactly as it was.
void expectRefused(const raf::EntryData& e, const std::string& part, raf::Encoding encoding = {})
{
  ScratchDir dir;
  expectError<std::invalid_argument>([&]() { raf::validateEntry(e, encoding); }, { part });
  expectError<std::invalid_argument>(
    [&]() { raf::writeStore(dir / "s.raf", { e }, encoding); }, { part });
  expectError<std::invalid_argument>(
    [&]() { raf::appendEntry(dir / "s.raf", e, encoding); }, { part });
  EXPECT_TRUE(raftest::listing(dir.path()).empty()) << "a refused write left files behind";
}

raf::EntryData good()
{
  return raftest::syntheticEntry(0, 0, 4, 3, 3, 9, true, true);
}

/// A store of one entry in `encoding` at dir/s.raf; returns the entry directory.
std::string makeStore(const ScratchDir& dir, const std::string& encoding = "float32")
{
  raf::writeStore(dir / "s.raf", { good() }, { encoding, {} });
  return dir / "s.raf/t000000_v000";
}

void editJson(const std::string& path, const std::function<void(raf::Json&)>& edit)
{
  raf::Json doc = raf::Json::parse(raftest::readText(path));
  edit(doc);
  raftest::writeText(path, doc.dump(2));
}

/// Opening the store fails naming `parts` (the entry's meta.json is always among them).
void expectOpenFails(const ScratchDir& dir, const std::vector<std::string>& parts)
{
  expectError<raf::StoreError>([&]() { raf::StoreReader r(dir / "s.raf"); }, parts);
}

/// Opening works, reading array `name` fails naming `parts`.
void expectReadFails(
  const ScratchDir& dir, const std::string& name, const std::vector<std::string>& parts)
{
  const raf::StoreReader r(dir / "s.raf");
  expectError<raf::StoreError>([&]() { r.entry().readArray(name); }, parts);
}

const std::string Entry = "t000000_v000/meta.json (entry time step 0, view 0)";
}

TEST(WriterRefuses, ArraysOfTheWrongSize)
{
  auto e = good();
  e.arrays.attenuation.pop_back();
  expectRefused(e, "entry (time step 0, view 0): 'attenuation' must hold H * W * N = 36");
  e = good();
  e.arrays.transmittance.push_back(1.0f);
  expectRefused(e, "'transmittance' must hold H * W = 12");
  e = good();
  e.arrays.depthMoment.resize(5);
  expectRefused(e, "'depth_moment'");
  e = good();
  e.arrays.bins = 0;
  expectRefused(e, "1 to 256 are allowed");
  e = good();
  e.arrays.width = 0;
  expectRefused(e, "at least 1 x 1");
  e = good();
  e.groundTruth->rgb.resize(3);
  expectRefused(e, "ground_truth: 'rgb' must hold H * W * 3");
}

TEST(WriterRefuses, NonFiniteValues)
{
  auto e = good();
  e.arrays.attenuation[13] = NAN;
  expectRefused(e, "'attenuation' holds NaN or infinity (first in row 1)");
  e = good();
  e.arrays.transmittance[0] = INFINITY;
  expectRefused(e, "'transmittance' holds NaN or infinity");
  e = good();
  e.arrays.opticalDepth[2] = -INFINITY;
  expectRefused(e, "'optical_depth' holds NaN or -inf");
  e = good();
  e.arrays.opticalDepth[2] = INFINITY; // opacity 1: allowed
  EXPECT_NO_THROW(raf::validateEntry(e));
  e = good();
  e.time = NAN;
  expectRefused(e, "'time' must be a finite number");
  e = good();
  e.meta.timings = raf::Json{ { "total_s", NAN } };
  expectRefused(e, "timings.total_s is NaN or infinite");
}

TEST(WriterRefuses, BadMetadata)
{
  auto e = good();
  e.meta.range = { { 1.0, 1.0 } };
  expectRefused(e, "meta: 'range' must be [s0, s1] with finite s0 < s1");
  e = good();
  e.meta.camera->viewAngle = 190.0;
  expectRefused(e, "'camera.view_angle' must be a number of degrees in (0, 180)");
  e = good();
  e.meta.opacity = { { { 1.0, 0.0 } }, { { 0.0, 0.5 } } };
  expectRefused(e, "'opacity' is not sorted by v");
  e = good();
  e.meta.opacity = { { { 0.0, 1.5 } } };
  expectRefused(e, "'opacity' point 0: a must lie in [0, 1]");
  e = good();
  e.meta.rangeMode = "global";
  expectRefused(e, "'range_mode' must be one of 'auto', 'custom'");
  e = good();
  e.meta.sampleDistance = 0.0;
  expectRefused(e, "'sample_distance' must be a finite number > 0");
  e = good();
  e.meta.extra = raf::Json{ { "size", { 1, 1 } } };
  expectRefused(e, "extra metadata key 'size'");
  e = good();
  e.meta.component = -2;
  expectRefused(e, "'component'");
  e = good();
  e.meta.array = std::string("bad \xff utf-8");
  expectRefused(e, "cannot be written as JSON");
  e = good();
  e.groundTruth->background = { { 2.0, 0.0, 0.0 } };
  expectRefused(e, "'background' must be [r, g, b] with values in [0, 1]");
  e = good();
  e.groundTruth->opacityScale = { 1.0, -1.0, 1.0 };
  expectRefused(e, "'opacity_scale' factors must be finite and >= 0");
}

TEST(WriterRefuses, BadEncodings)
{
  expectRefused(good(), "unknown encoding 'jpeg'; known encodings: float32, png16", { "jpeg", {} });
  expectRefused(good(), "encoding png16 takes no parameter 'bits' (its parameters: level)",
    { "png16", { { "bits", 8 } } });
  expectRefused(good(), "'level' must be an integer in 0..9", { "png8", { { "level", 10 } } });
  expectRefused(good(), "'estimates' must be an integer in 1..3", { "kde", { { "estimates", 4 } } });
  expectRefused(good(), "'components' must be an integer in 1..32", { "gmm", { { "components", 0 } } });
  expectRefused(good(), "'sigma' must be 'auto' or a number", { "gmm-fixed", { { "sigma", -1 } } });
  ScratchDir dir;
  expectError<std::invalid_argument>(
    [&]() { raf::StoreWriter w(dir / "s.raf", false, { "gmm", { { "bits", 12 } } }); },
    { "'bits' must be 8 or 16" });
  EXPECT_TRUE(raftest::listing(dir.path()).empty());
}

TEST(WriterTargets, ExistingPathsAreNeverClobbered)
{
  ScratchDir dir;
  raf::writeStore(dir / "s.raf", { good() });
  expectError<raf::StoreError>([&]() { raf::writeStore(dir / "s.raf", { good() }); },
    { "a RAF store already exists there" });
  // overwrite replaces a store...
  auto other = raftest::syntheticEntry(4, 0, 2, 2, 1, 3);
  raf::writeStore(dir / "s.raf", { other }, {}, true);
  EXPECT_EQ(raf::StoreReader(dir / "s.raf").entry().timeStep(), 4);
  // ...but never a directory or file that is not one.
  raftest::fs::create_directory(dir / "plain");
  expectError<raf::StoreError>([&]() { raf::writeStore(dir / "plain", { good() }, {}, true); },
    { "exists and is not a RAF store" });
  expectError<raf::StoreError>(
    [&]() { raf::appendEntry(dir / "plain", good()); }, { "not a RAF store" });
  EXPECT_EQ(raftest::listing(dir.path()), (std::set<std::string>{ "plain", "s.raf" }));
  expectError<std::invalid_argument>(
    [&]() { raf::writeStore(dir / "twice.raf", { good(), good() }); }, { "is given twice" });
  EXPECT_EQ(raftest::listing(dir.path()), (std::set<std::string>{ "plain", "s.raf" }));
}

TEST(WriterTargets, StoreWriterAbortsUnlessCommitted)
{
  ScratchDir dir;
  {
    raf::StoreWriter w(dir / "s.raf");
    w.add(good());
    EXPECT_EQ(raftest::listing(dir.path()).size(), 1u); // the hidden .s.raf.partial-*
    expectError<std::invalid_argument>([&]() { w.add(good()); }, { "was already added" });
  }
  EXPECT_TRUE(raftest::listing(dir.path()).empty());
}

TEST(Append, CreatesGrowsAndRefusesDuplicates)
{
  ScratchDir dir;
  const std::string store = dir / "a.raf";
  raf::appendEntry(store, raftest::syntheticEntry(1, 0, 3, 2, 2, 1), { "png16", {} });
  raf::appendEntry(store, raftest::syntheticEntry(0, 0, 3, 2, 2, 2));
  expectError<raf::StoreError>([&]() { raf::appendEntry(store, raftest::syntheticEntry(1, 0, 3, 2, 2, 3)); },
    { "already holds time step 1, view 0" });
  // A directory the index does not list is the leftover of an interrupted append: replaced.
  raftest::fs::create_directory(store + "/t000002_v000");
  raftest::writeText(store + "/t000002_v000/junk", "x");
  raf::appendEntry(store, raftest::syntheticEntry(2, 0, 3, 2, 2, 4), { "kde", {} });
  EXPECT_FALSE(raftest::fs::exists(store + "/t000002_v000/junk"));
  const raf::StoreReader r(store);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.entries()[0].encoding(), "float32");
  EXPECT_EQ(r.entries()[1].encoding(), "png16");
  EXPECT_EQ(r.entries()[2].encoding(), "kde");
  EXPECT_EQ(raftest::listing(store),
    (std::set<std::string>{ "data.csv", "raf.json", "t000000_v000", "t000001_v000", "t000002_v000" }));
  EXPECT_EQ(raftest::readText(store + "/data.csv"),
    "time,time_step,view,phi,theta,FILE,FILE_meta\n"
    "0.0,0,0,0.0,0.0,t000000_v000/preview.png,t000000_v000/meta.json\n"
    "0.1,1,0,0.0,0.0,t000001_v000/preview.png,t000001_v000/meta.json\n"
    "0.2,2,0,0.0,0.0,t000002_v000/preview.png,t000002_v000/meta.json\n");
}

TEST(ReaderRefuses, UnknownVersionsAndEncodings)
{
  ScratchDir dir;
  const std::string entry = makeStore(dir);
  editJson(entry + "/meta.json", [](raf::Json& m) { m["format_version"] = 3; });
  expectOpenFails(dir, { "meta.json", "format_version 3 is not supported", "upgrade" });
  editJson(entry + "/meta.json",
    [](raf::Json& m)
    {
      m["format_version"] = 2;
      m["encoding"] = "jpeg";
    });
  expectOpenFails(dir, { Entry, "unknown encoding \"jpeg\"" });
  editJson(dir / "s.raf/raf.json", [](raf::Json& m) { m["format_version"] = 2; });
  expectOpenFails(dir, { "raf.json", "format_version 2 is not supported" });
}

TEST(ReaderRefuses, EncodingsTheVersionDoesNotHave)
{
  ScratchDir dir;
  const std::string entry = makeStore(dir, "png16");
  editJson(entry + "/meta.json", [](raf::Json& m) { m["format_version"] = 1; });
  expectOpenFails(dir, { Entry, "encoding \"png16\" needs format_version 2" });
}

TEST(ReaderRefuses, MissingFilesAndWrongSizes)
{
  ScratchDir dir;
  std::string entry = makeStore(dir, "png8");
  raftest::fs::remove(entry + "/attenuation/bin_001.png");
  expectOpenFails(dir, { Entry, "arrays.attenuation", "bin_001.png, which does not exist" });

  ScratchDir d2;
  entry = makeStore(d2);
  raftest::writeBytes(entry + "/attenuation.f32", std::vector<std::uint8_t>(40, 0));
  expectError<raf::StoreError>([&]() { raf::StoreReader r(d2 / "s.raf"); },
    { Entry, "attenuation.f32 is 40 bytes, expected 144", "truncated?" });

  ScratchDir d3;
  entry = makeStore(d3);
  editJson(entry + "/meta.json", [](raf::Json& m) { m["size"] = { 5, 3 }; });
  expectError<raf::StoreError>([&]() { raf::StoreReader r(d3 / "s.raf"); },
    { Entry, "arrays.attenuation.shape is [3,4,3], expected [3, 5, 3]" });
}

TEST(ReaderRefuses, PngsThatDisagreeWithTheMetadata)
{
  ScratchDir dir;
  const std::string entry = makeStore(dir, "png16");
  const std::vector<std::uint16_t> small(6, 7), right(12, 7);
  raftest::writeBytes(entry + "/transmittance.png", raf::encodeGrayPng(small.data(), 3, 2, 16, 9));
  expectOpenFails(dir, { Entry, "transmittance.png is 3x2, but the entry's size is 4x3" });
  raftest::writeBytes(entry + "/transmittance.png", raf::encodeGrayPng(right.data(), 4, 3, 8, 9));
  expectOpenFails(dir, { "transmittance.png must be a 16-bit gray PNG, it is 8-bit" });
  raftest::writeText(entry + "/transmittance.png", "not a png at all, longer than 33 bytes......");
  expectOpenFails(dir, { "transmittance.png: not a PNG file (bad signature)" });
}

TEST(ReaderRefuses, TruncatedAndCorruptPngs)
{
  ScratchDir dir;
  const std::string entry = makeStore(dir, "png16");
  const std::string png = entry + "/attenuation/bin_002.png";
  const auto original = raftest::readBytes(png);
  auto cut = original;
  cut.resize(cut.size() - 20); // IEND and the end of IDAT gone
  raftest::writeBytes(png, cut);
  expectReadFails(dir, "attenuation", { Entry, "bin_002.png", "corrupt or truncated PNG" });
  auto flipped = original;
  flipped[45] ^= 0x10; // inside IDAT: its CRC no longer matches
  raftest::writeBytes(png, flipped);
  expectReadFails(dir, "attenuation", { "bin_002.png", "corrupt or truncated PNG" });
  raftest::writeBytes(png, original);
  EXPECT_NO_THROW(raf::StoreReader(dir / "s.raf").entry().readArray("attenuation"));
}

TEST(ReaderRefuses, NonFiniteFloatPayloads)
{
  ScratchDir dir;
  const std::string entry = makeStore(dir);
  auto bytes = raftest::readBytes(entry + "/transmittance.f32");
  const float nan = NAN;
  std::memcpy(bytes.data() + 4 * 5, &nan, 4); // pixel (1, 1)
  raftest::writeBytes(entry + "/transmittance.f32", bytes);
  expectReadFails(dir, "transmittance", { Entry, "transmittance.f32 holds NaN or infinity (first at pixel (1, 1))" });
  // Tau may hold +inf, not -inf.
  bytes = raftest::readBytes(entry + "/optical_depth.f32");
  const float inf = INFINITY, minf = -INFINITY;
  std::memcpy(bytes.data(), &inf, 4);
  raftest::writeBytes(entry + "/optical_depth.f32", bytes);
  EXPECT_TRUE(std::isinf(raf::StoreReader(dir / "s.raf").entry().readArray("optical_depth")[0]));
  std::memcpy(bytes.data(), &minf, 4);
  raftest::writeBytes(entry + "/optical_depth.f32", bytes);
  expectReadFails(dir, "optical_depth", { "optical_depth.f32 holds NaN or -inf" });
}

TEST(ReaderRefuses, CountsPromisingMoreComponentsThanStored)
{
  ScratchDir dir;
  raf::writeStore(dir / "s.raf", { good() }, { "gmm", { { "components", 2 } } });
  const std::string entry = dir / "s.raf/t000000_v000";
  std::vector<std::uint16_t> count(12, 1);
  count[7] = 3;
  raftest::writeBytes(entry + "/attenuation/count.png", raf::encodeGrayPng(count.data(), 4, 3, 8, 9));
  expectReadFails(dir, "attenuation",
    { Entry, "count.png promises 3 components at pixel (3, 1), but only 2 are stored" });
}

TEST(ReaderRefuses, BadRecordsAndPaths)
{
  ScratchDir dir;
  const std::vector<std::pair<std::function<void(raf::Json&)>, std::string>> cases = {
    { [](raf::Json& m) { m["arrays"]["attenuation"]["estimates"]["files"][0] = "../../x.png"; },
      "must be a relative path inside the directory" },
    { [](raf::Json& m) { m["arrays"]["attenuation"]["estimates"]["scale"][0] = -1.0; },
      "scale must be >= 0" },
    { [](raf::Json& m) { m["arrays"]["attenuation"]["estimates"]["offset"][1] = 1e39; },
      "offset[1] must be a finite number within float32's range" },
    { [](raf::Json& m) { m["arrays"]["attenuation"].erase("bandwidth"); },
      "arrays.attenuation: missing required key 'bandwidth'" },
    { [](raf::Json& m) { m["arrays"].erase("transmittance"); },
      "'arrays' has no record of 'transmittance'" },
    { [](raf::Json& m) { m["arrays"]["transmittance"]["encoding"] = "kde"; },
      "arrays.transmittance: missing required keys 'bandwidth', 'estimates'" },
    { [](raf::Json& m) { m["channels"] = { "depth_moment", "depth_moment" }; },
      "'channels' must be a list of distinct names" },
    { [](raf::Json& m) { m["bins"] = 300; }, "'bins' must be an integer in 1..256" },
    { [](raf::Json& m) { m["row_order"] = "bottom_to_top"; }, "'row_order' must be" },
    { [](raf::Json& m) { m.erase("time"); }, "missing required key 'time'" },
  };
  for (const auto& [edit, message] : cases)
  {
    raf::writeStore(dir / "s.raf", { good() }, { "kde", {} }, true);
    editJson(dir / "s.raf/t000000_v000/meta.json", edit);
    expectOpenFails(dir, { "t000000_v000/meta.json", message });
  }

  ScratchDir d2;
  makeStore(d2);
  editJson(d2 / "s.raf/raf.json", [](raf::Json& m) { m["entries"][0]["path"] = "/etc"; });
  expectError<raf::StoreError>(
    [&]() { raf::StoreReader r(d2 / "s.raf"); }, { "raf.json: entries[0]", "relative path" });
  editJson(d2 / "s.raf/raf.json",
    [](raf::Json& m)
    {
      m["entries"][0]["path"] = "t000000_v000";
      m["entries"][0]["view"] = 4;
    });
  expectError<raf::StoreError>([&]() { raf::StoreReader r(d2 / "s.raf"); },
    { "entries[0] lists time step 0, view 4 but", "says time step 0, view 0" });
  raftest::writeText(d2 / "s.raf/raf.json", "{\"format\": \"raf-store\",");
  expectError<raf::StoreError>([&]() { raf::StoreReader r(d2 / "s.raf"); }, { "raf.json: not valid JSON" });
}

/// A good entry with two depth layers (the entry's own arrays stand for their composition here:
/// the writer checks shapes and values, the composition is the caller's).
raf::EntryData goodLayered()
{
  auto e = good();
  e.layers = { raftest::syntheticEntry(0, 0, 4, 3, 3, 10, true).arrays,
    raftest::syntheticEntry(0, 0, 4, 3, 3, 11, true).arrays };
  e.layerBoundaries = { 0.0, 1.0, 2.5 };
  return e;
}

TEST(WriterRefuses, BadDepthLayers)
{
  EXPECT_NO_THROW(raf::validateEntry(goodLayered()));
  auto e = goodLayered();
  e.layers.pop_back();
  e.layerBoundaries.pop_back();
  expectRefused(e, "1 depth layers given; a layered entry has 2..64");
  e = goodLayered();
  e.layerBoundaries.pop_back();
  expectRefused(e, "depth layers need 3 boundaries, got 2");
  e = goodLayered();
  e.layerBoundaries[2] = 0.5;
  expectRefused(e, "boundaries must be finite and non-decreasing");
  e = goodLayered();
  e.layers[1].opticalDepth.clear();
  expectRefused(e, "depth layer 1: size, bins and channels must be the entry's");
  e = goodLayered();
  e.layers[0].transmittance.pop_back();
  expectRefused(e, "depth layer 0: 'transmittance' must hold H * W = 12");
  e = goodLayered();
  e.layers[1].attenuation[5] = NAN;
  expectRefused(e, "depth layer 1: 'attenuation' holds NaN or infinity");
  e = good();
  e.layerBoundaries = { 0.0, 1.0 };
  expectRefused(e, "layer boundaries given without depth layers");
}

TEST(DepthLayers, RoundTripInEveryEncoding)
{
  for (const std::string enc : { "float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log" })
  {
    ScratchDir dir;
    const auto e = goodLayered();
    raf::writeStore(dir / "s.raf", { e }, { enc, {} });
    const raf::StoreReader r(dir / "s.raf");
    const raf::StoreEntry& got = r.entry();
    ASSERT_EQ(got.depthLayers(), 2) << enc;
    EXPECT_EQ(got.layerBoundaries(), e.layerBoundaries) << enc;
    for (int l = 0; l < 2; ++l)
    {
      const raf::EntryArrays a = got.readLayer(l);
      const raf::EntryArrays& want = e.layers[static_cast<std::size_t>(l)];
      ASSERT_EQ(a.attenuation.size(), want.attenuation.size());
      ASSERT_EQ(a.opticalDepth.size(), want.opticalDepth.size());
      if (enc == "float32")
      {
        EXPECT_EQ(a.attenuation, want.attenuation);
        EXPECT_EQ(a.transmittance, want.transmittance);
        EXPECT_EQ(a.depthMoment, want.depthMoment);
        EXPECT_EQ(a.opticalDepth, want.opticalDepth);
      }
      else if (enc == "png16")
      {
        for (std::size_t i = 0; i < a.transmittance.size(); ++i)
        {
          EXPECT_NEAR(a.transmittance[i], want.transmittance[i], 1.0 / 65535.0) << enc;
        }
      }
      EXPECT_GT(got.layerArrayBytes(l, "attenuation"), 0u);
    }
    expectError<raf::StoreError>([&]() { got.readLayer(2); }, { "no depth layer 2" });
    EXPECT_EQ(raftest::listing(dir / "s.raf/t000000_v000/layer_01").count(
                enc == "float32" ? "attenuation.f32" : "transmittance.png"),
      1u)
      << enc;
  }
  // Without layers: one interval, no layer files.
  ScratchDir dir;
  raf::writeStore(dir / "s.raf", { good() }, {});
  const raf::StoreReader r(dir / "s.raf");
  EXPECT_EQ(r.entry().depthLayers(), 1);
  EXPECT_FALSE(r.entry().hasLayers());
  EXPECT_TRUE(r.entry().layerBoundaries().empty());
}

/// png-depth (docs/format.md "png-depth") of an attenuation function made by the contract's
/// formulas: F and T within the step of the original, T has no plane of its own, and hostile or
/// damaged records are refused naming the entry and the file.
TEST(PngDepth, DecodesWithinAStepAndRefusesDamage)
{
  ScratchDir dir;
  const raf::EntryData e = raftest::syntheticEntry(0, 0, 9, 7, 5, 3, false, false, true);
  raf::writeStore(dir / "s.raf", { e }, { "png-depth", {} });
  const std::string entry = dir / "s.raf/t000000_v000";
  EXPECT_EQ(raftest::listing(entry).count("transmittance.png"), 0u);
  {
    const raf::StoreReader r(dir / "s.raf");
    const raf::EntryArrays a = r.entry().readArrays();
    ASSERT_EQ(a.attenuation.size(), e.arrays.attenuation.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.attenuation.size(); ++i)
    {
      worst = std::max(worst, std::fabs(double(a.attenuation[i]) - e.arrays.attenuation[i]));
      if (e.arrays.attenuation[i] == 0.0f)
      {
        EXPECT_EQ(a.attenuation[i], 0.0f) << "an empty bin stays empty";
      }
    }
    for (std::size_t p = 0; p < a.transmittance.size(); ++p)
    {
      worst = std::max(worst, std::fabs(double(a.transmittance[p]) - e.arrays.transmittance[p]));
    }
    EXPECT_LE(worst, 0.006);
    EXPECT_EQ(a.transmittance[0], 0.0f) << "pixel 0 ends on an opaque sample";
  }
  const std::string meta = entry + "/meta.json";
  const std::string original = raftest::readText(meta);
  editJson(meta, [](raf::Json& m) { m["arrays"]["transmittance"]["step"] = 0.5; });
  expectOpenFails(dir, { Entry, "arrays.transmittance", "'step' must be a number in" });
  raftest::writeText(meta, original);
  editJson(meta, [](raf::Json& m) { m["arrays"]["attenuation"]["files"].erase(0); });
  expectOpenFails(dir, { Entry, "arrays.attenuation", "'files' must list 5 file names" });
  raftest::writeText(meta, original);
  editJson(meta, [](raf::Json& m) { m["arrays"]["transmittance"]["files"][1] = "../x.png"; });
  expectOpenFails(dir, { Entry, "files[1]" });
  raftest::writeText(meta, original);
  const std::string png = entry + "/attenuation/bin_002.png";
  auto cut = raftest::readBytes(png);
  cut.resize(cut.size() - 20);
  raftest::writeBytes(png, cut);
  expectReadFails(dir, "transmittance", { Entry, "bin_002.png", "corrupt or truncated PNG" });
  expectReadFails(dir, "attenuation", { Entry, "bin_002.png", "corrupt or truncated PNG" });
  const std::vector<std::uint16_t> wrong(9 * 3, 1);
  raftest::writeBytes(png, raf::encodeGrayPng(wrong.data(), 9, 3, 8, 9));
  expectOpenFails(dir, { Entry, "bin_002.png must be an 8-bit gray PNG of 9x7 or 9x14" });
}
