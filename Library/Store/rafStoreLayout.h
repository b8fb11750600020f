/**
 * The fixed names and rules of the RAF store, format versions 1 and 2 (docs/format.md), the C++
 * twin of Python/raf/layout.py.
 *
 * Reader and writer take every file name, version and expected shape from here and validate
 * metadata with the same functions, so a store the writer accepts is one the reader accepts.
 * Every check throws raf::StoreError with "WHERE: what was expected, got VALUE".
 */
#ifndef rafStoreLayout_h
#define rafStoreLayout_h

#include "rafJson.h"
#include "rafOptions.h"

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace raf
{
namespace layout
{
inline constexpr const char* StoreFormat = "raf-store";
inline constexpr const char* EntryFormat = "raf-entry";
/// Version of raf.json, and of an entry in encoding float32.
inline constexpr int FormatVersion = 1;
/// Version of an entry in any other encoding.
inline constexpr int EncodedVersion = 2;
inline constexpr const char* IndexFile = "raf.json";
inline constexpr const char* MetaFile = "meta.json";
inline constexpr const char* CinemaFile = "data.csv";
inline constexpr const char* RowOrder = "top_to_bottom";
inline constexpr const char* DType = "<f4";
inline constexpr const char* GroundTruthPng = "ground_truth.png";
/// The small image of an entry without a ground-truth PNG that data.csv lists.
inline constexpr const char* PreviewPng = "preview.png";
inline constexpr int MaxBins = options::MaxBins; ///< the options table
/// Limits of the reader contract (docs/format.md, "Limits"; values from the options table): the
/// largest image side, and the most values one array may hold (2^31 float32 values, 8 GiB; the
/// generator's output bound).
inline constexpr long long MaxSide = options::MaxStoreSide;
inline constexpr std::uint64_t MaxValues = options::MaxStoreValues;
/// No deflate stream expands more than 1032-fold, so a PNG whose header claims more image bytes
/// than 1032 times its own size cannot be valid: it is refused before anything is allocated.
inline constexpr std::uint64_t PngMaxRatio = 1032;
/// The largest JSON file of a store, and the deepest nesting of its lists and objects.
inline constexpr std::uint64_t MaxJsonBytes = options::MaxJsonBytes;
inline constexpr int MaxJsonDepth = options::MaxJsonDepth;

/// Payload names in the order meta.json lists them: attenuation, transmittance, depth_moment,
/// optical_depth, optical_depth_moment1, optical_depth_moment2.
const std::vector<std::string>& payloadNames();
/// The optional channels meta.json's `channels` may list: depth_moment, optical_depth,
/// optical_depth_moments (only with optical_depth; its arrays are optical_depth_moment1 and
/// optical_depth_moment2).
const std::vector<std::string>& channelNames();
/// The channel an optional payload belongs to ("" for attenuation and transmittance).
std::string channelOf(const std::string& payload);
/// The payloads of an entry with `channels`, in payloadNames() order (F and T first).
std::vector<std::string> payloadsOf(const std::vector<std::string>& channels);
/// Whether payload `name` may hold +inf (an opaque sample): optical_depth and its moments.
bool allowsPosinf(const std::string& name);
/// File of payload `name` in encoding float32 ("attenuation.f32", ...).
std::string float32File(const std::string& name);
/// File of ground-truth array `name` ("rgb" or "transmittance").
std::string groundTruthFile(const std::string& name);

/// Directory name of an entry, t{time_step:06d}_v{view:03d}.
std::string entryDirName(long long timeStep, long long view);

/// Shape of payload `name`: (H, W) for transmittance, (H, W, N) otherwise.
std::vector<std::int64_t> payloadShape(const std::string& name, int width, int height, int bins);
/// Shape of ground-truth array `name`: (H, W, 3) for rgb, (H, W) for transmittance.
std::vector<std::int64_t> groundTruthShape(const std::string& name, int width, int height);
/// The number of values of `shape`; StoreError when it exceeds MaxValues (checked with
/// overflow-safe arithmetic, so no caller ever allocates for a wrapped-around product).
std::size_t shapeSize(const std::vector<std::int64_t>& shape);
/// "[5, 6, 4]".
std::string shapeText(const std::vector<std::int64_t>& shape);

/// Refuses a document that is not `format` at one of `versions`; returns the version.
int checkFormat(const Json& doc, const std::string& format, const std::string& where,
  std::initializer_list<int> versions);
/// Refuses `doc` (an object) when it lacks any of `keys`, naming every missing one.
void requireKeys(const Json& doc, std::initializer_list<const char*> keys, const std::string& where);
/// The default upper bound of checkInt: the largest int, since every integer of the format is
/// used as one (messages then say only ">= minimum").
inline constexpr long long IntMax = 2147483647LL;
/// `value` as an integer in [minimum, maximum].
long long checkInt(const Json& value, const std::string& key, const std::string& where,
  long long minimum = 0, long long maximum = IntMax);
/// A bin range [s0, s1] of finite numbers with s0 < s1.
std::array<double, 2> checkRange(const Json& value, const std::string& key, const std::string& where);

struct Geometry
{
  int width = 0;
  int height = 0;
  int bins = 0;
  std::array<double, 2> range{ { 0.0, 1.0 } };
};
/// `size`, `bins` and `range` of an entry's metadata.
Geometry checkGeometry(const Json& meta, const std::string& where);

/// Control points of `labels.size()` finite numbers each, sorted by the first, the others in
/// [0, 1] (opacity [v, a], colour [v, r, g, b]).
std::vector<std::vector<double>> checkPointList(const Json& points,
  const std::vector<std::string>& labels, const std::string& key, const std::string& where);
/// An RGB triple in [0, 1].
std::array<double, 3> checkColor(const Json& value, const std::string& key, const std::string& where);
/// The `channels` list: distinct names among channelNames().
std::vector<std::string> checkChannels(const Json& value, const std::string& where);
/// `length` finite numbers.
std::vector<double> checkVector(
  const Json& value, const std::string& key, const std::string& where, std::size_t length = 3);
/// A finite number > 0.
double checkPositive(const Json& value, const std::string& key, const std::string& where);
/// The `camera` object (the contract's VTK camera fields).
void checkCamera(const Json& camera, const std::string& where);
/// `component`: an integer >= 0 or "magnitude".
void checkComponent(const Json& value, const std::string& where);

/// A file name inside a directory: a non-empty relative path of '/'-separated components, none
/// empty, "." or "..", without backslashes or NUL characters, so that a store cannot make a
/// reader open files outside it and both languages read the same file.
std::string plainRelative(const Json& value, const std::string& key, const std::string& where);
}
}

#endif
