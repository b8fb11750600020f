#include "rafEncodings.h"

#include "rafGmm.h"
#include "rafKde.h"
#include "rafLight.h"
#include "rafPngDepth.h"
#include "rafOptions.h"
#include "rafPng.h"
#include "rafStoreError.h"
#include "rafStoreFiles.h"
#include "rafStoreLayout.h"
#include "rafWorkers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace raf
{
namespace
{
constexpr int MaxComponents = 32;
constexpr int DefaultLevel = 9;
constexpr int LogDefaultLevel = 6;
constexpr double LogDefaultStep = 0.004;
const char* const LogEncoding = "png16-log";

bool littleEndianHost()
{
  const std::uint16_t one = 1;
  std::uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

int bitsOf(const std::string& encoding)
{
  return encoding == "png16" ? 16 : 8;
}

std::string numbered(const std::string& format, std::size_t i)
{
  char buf[256];
  std::snprintf(buf, sizeof buf, format.c_str(), static_cast<int>(i));
  return buf;
}

std::vector<std::string> planeFiles(const std::string& name, std::size_t count)
{
  if (name == "transmittance")
  {
    return { "transmittance.png" };
  }
  std::vector<std::string> files;
  for (std::size_t k = 0; k < count; ++k)
  {
    files.push_back(numbered(name + "/bin_%03d.png", k));
  }
  return files;
}

[[noreturn]] void badParam(const std::string& message)
{
  throw std::invalid_argument(message);
}

int intParam(const Json& value, const char* key, const std::string& where, int lo, int hi)
{
  if (!isJsonInt(value) || value.get<long long>() < lo || value.get<long long>() > hi)
  {
    badParam(where + ": encoding parameter '" + key + "' must be an integer in " +
      std::to_string(lo) + ".." + std::to_string(hi) + ", got " + shortJson(value));
  }
  return value.get<int>();
}

/// The parameter names of each encoding, in the order they are written.
const std::vector<std::string>& paramNames(const std::string& encoding)
{
  static const std::vector<std::string> none, png = { "level" },
                                              gmm = { "components", "iterations", "bits", "level" },
                                              fixed = { "components", "sigma", "iterations", "bits",
                                                "level" },
                                              kdeNames = { "estimates", "bandwidth", "bits", "level" },
                                              logNames = { "level", "step" };
  if (encoding == "png16" || encoding == "png8")
  {
    return png;
  }
  if (encoding == LogEncoding || encoding == light::Encoding || encoding == pngdepth::Encoding)
  {
    return logNames;
  }
  if (encoding == "gmm")
  {
    return gmm;
  }
  if (encoding == "gmm-fixed")
  {
    return fixed;
  }
  if (encoding == "kde")
  {
    return kdeNames;
  }
  return none;
}

/// The first pixel (x, y) of an (H, W[, C]) array where `bad` holds, as "(x, y)".
template <typename Bad>
std::string firstPixel(const std::vector<std::int64_t>& shape, std::size_t count, Bad bad)
{
  const std::size_t perPixel = shape.size() > 2 ? static_cast<std::size_t>(shape[2]) : 1;
  for (std::size_t i = 0; i < count; ++i)
  {
    if (bad(i))
    {
      const std::size_t p = i / perPixel;
      const auto w = static_cast<std::size_t>(shape[1]);
      return "(" + std::to_string(p % w) + ", " + std::to_string(p / w) + ")";
    }
  }
  return "";
}

/// Refuses decoded model values that are not finite (numbers beyond float32 in the metadata).
void finiteResult(const std::vector<float>& out, const std::vector<std::int64_t>& shape,
  const std::string& what, const std::string& where)
{
  const std::string at =
    firstPixel(shape, out.size(), [&](std::size_t i) { return !std::isfinite(out[i]); });
  if (!at.empty())
  {
    storeFail(where + ": " + what + " decodes to NaN or infinity (first at pixel " + at + ")");
  }
}

// ------------------------------------------------------------------------------------ reading

class Float32Payload : public ArrayPayload
{
public:
  Float32Payload(const std::filesystem::path& directory, const Json& record,
    const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where)
    : AllowPosinf(layout::allowsPosinf(name))
  {
    const std::string key = "arrays." + name;
    layout::requireKeys(record, { "file", "dtype", "shape" }, where + ": " + key);
    if (!record["dtype"].is_string() || record["dtype"].get<std::string>() != layout::DType)
    {
      storeFail(where + ": " + key + ".dtype must be \"<f4\", got " + shortJson(record["dtype"]));
    }
    this->Shape = shape;
    this->Where = where;
    this->Encoding = "float32";
    this->Directory = directory.string();
    this->Relative = layout::plainRelative(record["file"], key + ".file", where);
    this->Path = (directory / this->Relative).string();
    const std::uintmax_t expected = 4 * static_cast<std::uintmax_t>(layout::shapeSize(shape));
    const std::uintmax_t got = files::fileSize(this->Directory, this->Relative, where + ": " + key);
    if (got != expected)
    {
      storeFail(where + ": " + this->Path + " is " + std::to_string(got) + " bytes, expected " +
        std::to_string(expected) + " (float32, shape " + layout::shapeText(shape) + ")" +
        (got < expected ? " - truncated?" : ""));
    }
    this->Paths = { this->Path };
  }

  std::vector<float> load() const override
  {
    const std::size_t count = layout::shapeSize(this->Shape);
    files::StoreFile in(this->Directory, this->Relative, this->Where);
    if (in.size() != 4 * static_cast<std::uintmax_t>(count))
    {
      storeFail(this->Where + ": " + this->Path + " does not hold exactly " +
        std::to_string(count) + " float32 values (changed since it was opened?)");
    }
    std::vector<float> out(count); // the file's real size, checked just above
    std::uint8_t extra;
    if (in.read(out.data(), 4 * count) != 4 * count || in.read(&extra, 1) != 0)
    {
      storeFail(this->Where + ": " + this->Path + " does not hold exactly " +
        std::to_string(count) + " float32 values (changed since it was opened?)");
    }
    if (!littleEndianHost())
    {
      for (auto& v : out)
      {
        std::uint8_t b[4];
        std::memcpy(b, &v, 4);
        std::swap(b[0], b[3]);
        std::swap(b[1], b[2]);
        std::memcpy(&v, b, 4);
      }
    }
    const bool posinf = this->AllowPosinf;
    const std::string at = firstPixel(this->Shape, count,
      [&](std::size_t i)
      { return !std::isfinite(out[i]) && !(posinf && out[i] > 0 && std::isinf(out[i])); });
    if (!at.empty())
    {
      storeFail(this->Where + ": " + this->Path + " holds " +
        (posinf ? "NaN or -inf" : "NaN or infinity") + " (first at pixel " + at + ")");
    }
    return out;
  }

private:
  std::string Directory;
  std::string Relative;
  std::string Path;
  bool AllowPosinf;
};

class PlanesPayload : public ArrayPayload
{
public:
  PlanesPayload(const std::filesystem::path& directory, const Json& record,
    const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where,
    const std::string& encoding)
  {
    this->Shape = shape;
    this->Where = where;
    this->Encoding = encoding;
    const int planes = shape.size() == 2 ? 1 : static_cast<int>(shape[2]);
    const bool log = encoding == LogEncoding;
    this->Planes = PlaneSet(directory, record, planes, static_cast<int>(shape[1]),
      static_cast<int>(shape[0]), where, "arrays." + name, layout::allowsPosinf(name),
      log ? 16 : bitsOf(encoding), log);
    if (log && !this->Planes.log())
    {
      storeFail(where + ": arrays." + name + ": encoding " + encoding +
        " needs \"transform\": \"log\"");
    }
    this->Paths = this->Planes.paths();
  }

  std::vector<float> load() const override
  {
    std::vector<float> out(layout::shapeSize(this->Shape));
    const std::size_t planes = this->Planes.size();
    forEachIndex(planes, [&](std::size_t k) { this->Planes.decode(k, out.data() + k, planes); });
    return out;
  }

private:
  PlaneSet Planes;
};

class GmmPayload : public ArrayPayload
{
public:
  GmmPayload(const std::filesystem::path& directory, const Json& record,
    const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where,
    const std::string& encoding)
  {
    const std::string key = "arrays." + name;
    layout::requireKeys(
      record, { "components", "count", "weight", "mean", "sigma" }, where + ": " + key);
    if (shape.size() != 3)
    {
      storeFail(where + ": " + key + ": encoding " + encoding + " is for (H, W, N) arrays");
    }
    this->Shape = shape;
    this->Where = where;
    this->Encoding = encoding;
    const int width = static_cast<int>(shape[1]), height = static_cast<int>(shape[0]);
    this->K = static_cast<int>(
      layout::checkInt(record["components"], key + ".components", where, 1, MaxComponents));
    this->Directory = directory.string();
    this->CountRelative = layout::plainRelative(record["count"], key + ".count", where);
    this->CountPath = (directory / this->CountRelative).string();
    const PngHeader h = files::pngHeader(this->Directory, this->CountRelative, where + ": " + key + ".count");
    if (h.width != static_cast<std::uint32_t>(width) ||
      h.height != static_cast<std::uint32_t>(height) || h.bitDepth != 8 || h.colorType != 0)
    {
      storeFail(where + ": " + this->CountPath + " must be an 8-bit gray PNG of " +
        std::to_string(width) + "x" + std::to_string(height) + ", it is " +
        std::to_string(h.bitDepth) + "-bit colour type " + std::to_string(h.colorType) + ", " +
        std::to_string(h.width) + "x" + std::to_string(h.height));
    }
    this->Weight =
      PlaneSet(directory, record["weight"], this->K, width, height, where, key + ".weight");
    this->Mean = PlaneSet(directory, record["mean"], this->K, width, height, where, key + ".mean");
    for (std::size_t j = 0; j < this->Weight.size(); ++j)
    {
      if (this->Weight.offset(j) < 0)
      {
        storeFail(where + ": " + key + ".weight: offsets must be >= 0 (weights are light), got " +
          pythonFloatRepr(this->Weight.offset(j)) + " for plane " + std::to_string(j));
      }
    }
    this->Paths = { this->CountPath };
    this->Paths.insert(this->Paths.end(), this->Weight.paths().begin(), this->Weight.paths().end());
    this->Paths.insert(this->Paths.end(), this->Mean.paths().begin(), this->Mean.paths().end());
    if (encoding == "gmm")
    {
      this->Sigma =
        PlaneSet(directory, record["sigma"], this->K, width, height, where, key + ".sigma");
      for (std::size_t j = 0; j < this->Sigma.size(); ++j)
      {
        if (!(this->Sigma.offset(j) > 0))
        {
          storeFail(where + ": " + key +
            ".sigma: offsets must be > 0 (every decoded sigma is at least its offset), got " +
            pythonFloatRepr(this->Sigma.offset(j)) + " for plane " + std::to_string(j));
        }
      }
      this->Paths.insert(this->Paths.end(), this->Sigma.paths().begin(), this->Sigma.paths().end());
    }
    else
    {
      const Json& s = record["sigma"];
      if (!isJsonNumber(s) || !(s.get<double>() > 0))
      {
        storeFail(where + ": " + key + ".sigma must be a number > 0 in gmm-fixed, got " +
          shortJson(s));
      }
      this->FixedSigma = s.get<double>();
    }
  }

  std::vector<float> load() const override
  {
    const int height = static_cast<int>(this->Shape[0]), width = static_cast<int>(this->Shape[1]);
    const int bins = static_cast<int>(this->Shape[2]);
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    const std::vector<std::uint16_t> count = [&]()
    {
      try
      {
        return decodeGrayPng(files::readBytes(this->Directory, this->CountRelative, ""), width,
          height, 8, this->CountPath);
      }
      catch (const StoreError& e)
      {
        storeFail(this->Where + ": " + e.what());
      }
    }();
    for (std::size_t p = 0; p < pixels; ++p)
    {
      if (count[p] > this->K)
      {
        storeFail(this->Where + ": " + this->CountPath + " promises " + std::to_string(count[p]) +
          " components at pixel (" + std::to_string(p % width) + ", " + std::to_string(p / width) +
          "), but only " + std::to_string(this->K) + " are stored");
      }
    }
    const auto kk = static_cast<std::size_t>(this->K);
    const bool fixed = this->Encoding == "gmm-fixed";
    std::vector<double> w(pixels * kk), mu(pixels * kk), sd(fixed ? 0 : pixels * kk);
    const std::size_t sets = fixed ? 2 : 3;
    forEachIndex(sets * kk,
      [&](std::size_t job)
      {
        const std::size_t set = job / kk, j = job % kk;
        const PlaneSet& planes = set == 0 ? this->Weight : set == 1 ? this->Mean : this->Sigma;
        double* target = (set == 0 ? w.data() : set == 1 ? mu.data() : sd.data()) + j;
        planes.decode(j, target, kk);
      });
    std::vector<float> out(pixels * static_cast<std::size_t>(bins));
    std::vector<double> row(static_cast<std::size_t>(bins));
    for (std::size_t p = 0; p < pixels; ++p)
    {
      std::fill(row.begin(), row.end(), 0.0);
      const double* sigma = fixed ? &this->FixedSigma : &sd[p * kk];
      gmm::evaluatePixel(count[p], &w[p * kk], &mu[p * kk], sigma, fixed ? 0 : 1, bins, row.data());
      for (int b = 0; b < bins; ++b)
      {
        out[p * static_cast<std::size_t>(bins) + static_cast<std::size_t>(b)] =
          static_cast<float>(row[static_cast<std::size_t>(b)]);
      }
    }
    finiteResult(out, this->Shape,
      "the mixture of " + std::filesystem::path(this->CountPath).parent_path().string(),
      this->Where);
    return out;
  }

private:
  int K = 1;
  std::string Directory;
  std::string CountRelative;
  std::string CountPath;
  PlaneSet Weight, Mean, Sigma;
  double FixedSigma = 1.0;
};

class KdePayload : public ArrayPayload
{
public:
  KdePayload(const std::filesystem::path& directory, const Json& record,
    const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where)
  {
    const std::string key = "arrays." + name;
    layout::requireKeys(record, { "bandwidth", "estimates" }, where + ": " + key);
    if (shape.size() != 3)
    {
      storeFail(where + ": " + key + ": encoding kde is for (H, W, N) arrays");
    }
    this->Shape = shape;
    this->Where = where;
    this->Encoding = "kde";
    const Json& h = record["bandwidth"];
    if (!isJsonNumber(h) || !(h.get<double>() > 0))
    {
      storeFail(where + ": " + key + ".bandwidth must be a number > 0, got " + shortJson(h));
    }
    this->Bandwidth = h.get<double>();
    this->Estimates = PlaneSet(directory, record["estimates"], -1, static_cast<int>(shape[1]),
      static_cast<int>(shape[0]), where, key + ".estimates");
    if (this->Estimates.size() > static_cast<std::size_t>(shape[2]))
    {
      storeFail(where + ": " + key + ".estimates: " + std::to_string(this->Estimates.size()) +
        " estimates for " + std::to_string(shape[2]) + " bins; at most one per bin");
    }
    this->Paths = this->Estimates.paths();
  }

  std::vector<float> load() const override
  {
    const std::size_t pixels =
      static_cast<std::size_t>(this->Shape[0]) * static_cast<std::size_t>(this->Shape[1]);
    const int bins = static_cast<int>(this->Shape[2]);
    const std::size_t m = this->Estimates.size();
    std::vector<double> est(pixels * m);
    forEachIndex(m, [&](std::size_t i) { this->Estimates.decode(i, est.data() + i, m); });
    const std::vector<double> b = kde::decodeMatrix(bins, static_cast<int>(m), this->Bandwidth);
    std::vector<float> out(pixels * static_cast<std::size_t>(bins));
    for (std::size_t p = 0; p < pixels; ++p)
    {
      for (int k = 0; k < bins; ++k)
      {
        double sum = 0.0;
        for (std::size_t j = 0; j < m; ++j)
        {
          sum += b[static_cast<std::size_t>(k) * m + j] * est[p * m + j];
        }
        out[p * static_cast<std::size_t>(bins) + static_cast<std::size_t>(k)] =
          static_cast<float>(sum);
      }
    }
    finiteResult(out, this->Shape,
      "the estimates in " + std::filesystem::path(this->Paths[0]).parent_path().string(),
      this->Where);
    return out;
  }

private:
  double Bandwidth = 1.0;
  PlaneSet Estimates;
};

// ------------------------------------------------------------------------------------ writing

Json encodeGmm(const std::string& name, const float* values, const std::vector<std::int64_t>& shape,
  const std::string& encoding, const Json& params, EncodedFiles& files)
{
  const int height = static_cast<int>(shape[0]), width = static_cast<int>(shape[1]);
  const int bins = static_cast<int>(shape[2]);
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const int k = params["components"].get<int>();
  const int bits = params["bits"].get<int>();
  const int level = params["level"].get<int>();
  const gmm::Mixtures m = gmm::fit(values, pixels, bins, k, params["iterations"].get<int>());
  Json record = Json::object();
  record["encoding"] = encoding;
  record["shape"] = shape;
  record["components"] = k;
  record["count"] = name + "/count.png";
  std::vector<std::uint16_t> count(m.count.begin(), m.count.end());
  files.emplace_back(
    record["count"].get<std::string>(), encodeGrayPng(count.data(), width, height, 8, level));
  const auto kk = static_cast<std::size_t>(k);
  auto slots = [&](const std::vector<double>& v) -> PlaneSource
  {
    return [&, kk](std::size_t j, std::vector<double>& out, std::vector<std::uint8_t>& mask)
    {
      out.resize(pixels);
      mask.resize(pixels);
      for (std::size_t p = 0; p < pixels; ++p)
      {
        out[p] = v[p * kk + j];
        mask[p] = j < m.count[p] ? 1 : 0;
      }
    };
  };
  std::vector<std::pair<std::string, const std::vector<double>*>> sets = { { "weight", &m.weight },
    { "mean", &m.mean } };
  if (encoding == "gmm")
  {
    sets.emplace_back("sigma", &m.sigma);
  }
  for (const auto& set : sets)
  {
    std::vector<std::string> names;
    for (std::size_t j = 0; j < kk; ++j)
    {
      names.push_back(name + "/" + set.first + "_" + std::to_string(j) + ".png");
    }
    record[set.first] = encodePlanes(slots(*set.second), width, height, bits, names, false, level, files);
  }
  if (encoding == "gmm-fixed")
  {
    const Json& s = params["sigma"];
    record["sigma"] = s.is_string() ? gmm::chooseSigma(values, m, pixels, bins) : s.get<double>();
  }
  return record;
}

Json encodeKde(const std::string& name, const float* values, const std::vector<std::int64_t>& shape,
  const Json& params, EncodedFiles& files)
{
  const int height = static_cast<int>(shape[0]), width = static_cast<int>(shape[1]);
  const int bins = static_cast<int>(shape[2]);
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const int m = params["estimates"].get<int>();
  const double h = params["bandwidth"].get<double>();
  const std::vector<double> a = kde::encodeMatrix(bins, m, h);
  std::vector<std::string> names;
  for (int i = 0; i < m; ++i)
  {
    names.push_back(numbered(name + "/estimate_%03d.png", static_cast<std::size_t>(i)));
  }
  PlaneSource source = [&](std::size_t i, std::vector<double>& out, std::vector<std::uint8_t>&)
  {
    out.resize(pixels);
    const double* row = &a[i * static_cast<std::size_t>(bins)];
    for (std::size_t p = 0; p < pixels; ++p)
    {
      const float* f = values + p * static_cast<std::size_t>(bins);
      double sum = 0.0;
      for (int k = 0; k < bins; ++k)
      {
        sum += static_cast<double>(f[k]) * row[k];
      }
      out[p] = sum;
    }
  };
  Json record = Json::object();
  record["encoding"] = "kde";
  record["shape"] = shape;
  record["bandwidth"] = h;
  record["estimates"] = encodePlanes(
    source, width, height, params["bits"].get<int>(), names, false, params["level"].get<int>(), files);
  return record;
}
}

const std::vector<std::string>& encodingNames()
{
  static const std::vector<std::string> names(
    options::EncodingNames.begin(), options::EncodingNames.end());
  return names;
}

bool isKnownEncoding(const std::string& encoding)
{
  const auto& names = encodingNames();
  return std::find(names.begin(), names.end(), encoding) != names.end();
}

int encodingVersion(const std::string& encoding)
{
  return encoding == "float32" ? layout::FormatVersion : layout::EncodedVersion;
}

std::string arrayEncoding(const std::string& entryEncoding, const std::string& name, bool channels)
{
  if (entryEncoding == light::Encoding || entryEncoding == pngdepth::Encoding)
  {
    // F and T as light (optical-depth) codes without depth channels; with them every array in png16-log
    // (the depth methods need F's relative precision; Python: raf.encodings.array_encoding).
    return !channels && (name == "attenuation" || name == "transmittance") ? entryEncoding
                                                                          : LogEncoding;
  }
  if (entryEncoding == "float32" || entryEncoding == "png16" || entryEncoding == "png8" ||
    entryEncoding == LogEncoding || name == "attenuation")
  {
    return entryEncoding;
  }
  return "png16";
}

Json checkEncodingParams(
  const std::string& encoding, const Json& params, int bins, const std::string& where)
{
  std::string known;
  for (const auto& e : encodingNames())
  {
    known += (known.empty() ? "" : ", ") + e;
  }
  if (!isKnownEncoding(encoding))
  {
    badParam(where + ": unknown encoding '" + encoding + "'; known encodings: " + known);
  }
  if (!params.is_null() && !params.is_object())
  {
    badParam(where + ": encoding parameters must be a JSON object, got " + shortJson(params));
  }
  const auto& names = paramNames(encoding);
  std::string unknown, valid;
  for (const auto& n : names)
  {
    valid += (valid.empty() ? "" : ", ") + n;
  }
  if (params.is_object())
  {
    for (auto it = params.begin(); it != params.end(); ++it)
    {
      if (std::find(names.begin(), names.end(), it.key()) == names.end())
      {
        unknown += (unknown.empty() ? "'" : ", '") + it.key() + "'";
      }
    }
  }
  if (!unknown.empty())
  {
    badParam(where + ": encoding " + encoding + " takes no parameter " + unknown +
      " (its parameters: " + (valid.empty() ? std::string("none") : valid) + ")");
  }
  auto given = [&](const std::string& key) -> Json
  { return params.is_object() && params.contains(key) ? params[key] : Json(); };
  Json out = Json::object();
  for (const auto& key : names)
  {
    const Json v = given(key);
    if (key == "level")
    {
      const int fallback = encoding == LogEncoding ? LogDefaultLevel
        : encoding == pngdepth::Encoding           ? pngdepth::DefaultLevel
                                                   : DefaultLevel;
      out[key] = v.is_null() ? fallback : intParam(v, "level", where, 0, 9);
    }
    else if (key == "step" && (encoding == light::Encoding || encoding == pngdepth::Encoding))
    {
      if (v.is_null())
      {
        out[key] = encoding == light::Encoding ? light::DefaultStep : pngdepth::DefaultStep;
      }
      else if (isJsonNumber(v) && v.get<double>() >= light::MinStep &&
        v.get<double>() <= light::MaxStep)
      {
        out[key] = v.get<double>();
      }
      else
      {
        badParam(where + ": encoding parameter 'step' must be a number in 0.0001..0.1, got " +
          shortJson(v));
      }
    }
    else if (key == "step")
    {
      if (v.is_null())
      {
        out[key] = LogDefaultStep;
      }
      else if (isJsonNumber(v) && v.get<double>() >= 1e-5 && v.get<double>() <= 0.1)
      {
        out[key] = v.get<double>();
      }
      else
      {
        badParam(where + ": encoding parameter 'step' must be a number in 1e-5..0.1, got " +
          shortJson(v));
      }
    }
    else if (key == "bits")
    {
      if (!v.is_null() && !(isJsonInt(v) && (v.get<long long>() == 8 || v.get<long long>() == 16)))
      {
        badParam(where + ": encoding parameter 'bits' must be 8 or 16, got " + shortJson(v));
      }
      out[key] = v.is_null() ? 16 : v.get<int>();
    }
    else if (key == "components")
    {
      out[key] = v.is_null() ? 4 : intParam(v, "components", where, 1, MaxComponents);
    }
    else if (key == "iterations")
    {
      out[key] = v.is_null() ? 10 : intParam(v, "iterations", where, 0, 1000);
    }
    else if (key == "sigma")
    {
      if (v.is_null() || (v.is_string() && v.get<std::string>() == "auto"))
      {
        out[key] = "auto";
      }
      else if (isJsonNumber(v) && v.get<double>() > 0 && v.get<double>() <= layout::MaxBins)
      {
        out[key] = v.get<double>();
      }
      else
      {
        badParam(where + ": encoding parameter 'sigma' must be 'auto' or a number of bins in (0, " +
          std::to_string(layout::MaxBins) + "], got " + shortJson(v));
      }
    }
    else if (key == "estimates")
    {
      out[key] = v.is_null() ? kde::defaultEstimates(bins) : intParam(v, "estimates", where, 1, bins);
    }
    else if (key == "bandwidth")
    {
      if (v.is_null())
      {
        out[key] = kde::defaultBandwidth(bins, out["estimates"].get<int>());
      }
      else if (isJsonNumber(v) && v.get<double>() > 0 && v.get<double>() <= 1e6)
      {
        out[key] = v.get<double>();
      }
      else
      {
        badParam(where + ": encoding parameter 'bandwidth' must be a number of bins > 0, got " +
          shortJson(v));
      }
    }
  }
  return out;
}

std::vector<std::uint8_t> float32Bytes(const float* values, std::size_t count)
{
  std::vector<std::uint8_t> bytes(4 * count);
  std::memcpy(bytes.data(), values, 4 * count);
  if (!littleEndianHost())
  {
    for (std::size_t i = 0; i < count; ++i)
    {
      std::swap(bytes[4 * i], bytes[4 * i + 3]);
      std::swap(bytes[4 * i + 1], bytes[4 * i + 2]);
    }
  }
  return bytes;
}

namespace
{
/// png16-log planes of an array, (H, W) or (H, W, N).
std::vector<QuantizedPlane> logPlanes(const float* values, const std::vector<std::int64_t>& shape,
  double step, bool posinf)
{
  const std::size_t count = layout::shapeSize(shape);
  const std::size_t planes = shape.size() == 2 ? 1 : static_cast<std::size_t>(shape[2]);
  const std::size_t pixels = count / planes;
  std::vector<QuantizedPlane> out(planes);
  forEachIndex(planes,
    [&](std::size_t k)
    {
      std::vector<double> v(pixels);
      for (std::size_t p = 0; p < pixels; ++p)
      {
        v[p] = values[p * planes + k];
      }
      out[k] = quantizeLogPlane(v.data(), pixels, 16, step, posinf);
    });
  return out;
}

/// What a reader decodes a log code to: rounded to float32, then double for the methods.
double readBack(const QuantizedPlane& q, std::size_t p)
{
  return static_cast<double>(
    static_cast<float>(logPlaneValue(q.codes[p], q.offset, q.scale, 16, false)));
}

/// The depth moment's codes in png16-log, chosen so that the decoded mean depths D^/F^ keep the
/// order of the true D/F in every pixel (Python: raf.encodings._encode_ordered_depth): in that
/// order, a bin whose decoded mean depth is not above its predecessor's gets the smallest larger
/// code that puts it above.
std::vector<QuantizedPlane> orderedDepthPlanes(const float* depth, const float* attenuation,
  const std::vector<std::int64_t>& shape, double step)
{
  std::vector<QuantizedPlane> d = logPlanes(depth, shape, step, false);
  const std::vector<QuantizedPlane> f = logPlanes(attenuation, shape, step, false);
  const std::size_t bins = static_cast<std::size_t>(shape[2]);
  const std::size_t pixels = layout::shapeSize(shape) / bins;
  const int qf = planeLevels(16, false) - 1;
  std::vector<double> width(bins);
  for (std::size_t k = 0; k < bins; ++k)
  {
    width[k] = d[k].scale > 0 ? d[k].scale / qf : step;
  }
  forEachIndex(4,
    [&](std::size_t part)
    {
      std::vector<double> z(bins);
      std::vector<std::size_t> order(bins);
      for (std::size_t p = part; p < pixels; p += 4)
      {
        for (std::size_t k = 0; k < bins; ++k)
        {
          const double fk = attenuation[p * bins + k];
          z[k] = fk > 0 ? static_cast<double>(depth[p * bins + k]) / fk
                        : std::numeric_limits<double>::infinity();
          order[k] = k;
        }
        std::stable_sort(order.begin(), order.end(),
          [&](std::size_t a, std::size_t b) { return z[a] < z[b]; });
        auto decodedZ = [&](std::size_t k)
        {
          const double fh = readBack(f[k], p);
          return fh > 0 ? readBack(d[k], p) / fh : std::numeric_limits<double>::infinity();
        };
        double prev = decodedZ(order[0]);
        for (std::size_t i = 1; i < bins; ++i)
        {
          const std::size_t k = order[i];
          if (!std::isfinite(z[k]))
          {
            break; // bins without light are last, in both orders
          }
          for (int tries = 0; tries < 64; ++tries)
          {
            if (decodedZ(k) > prev * (1.0 + 1e-6) || d[k].codes[p] > qf)
            {
              break;
            }
            const double target = prev * (1.0 + 1e-6) * readBack(f[k], p);
            double need = 1;
            if (target > 0)
            {
              need = std::floor((std::log(target) - d[k].offset) / width[k]) + 2;
            }
            const double next = std::max(static_cast<double>(d[k].codes[p]) + 1, need);
            d[k].codes[p] = static_cast<std::uint16_t>(std::min(std::max(next, 1.0), qf + 1.0));
          }
          prev = decodedZ(k);
        }
      }
    });
  return d;
}
}

Json encodeArray(const std::string& name, const float* values, const std::vector<std::int64_t>& shape,
  const std::string& encoding, const Json& params, const std::string& where, EncodedFiles& files,
  const float* attenuation)
{
  const std::size_t count = layout::shapeSize(shape);
  if (encoding == "float32")
  {
    Json record = Json::object();
    record["file"] = layout::float32File(name);
    record["dtype"] = layout::DType;
    record["shape"] = shape;
    files.emplace_back(layout::float32File(name), float32Bytes(values, count));
    return record;
  }
  const int level = params.contains("level") ? params["level"].get<int>() : DefaultLevel;
  if (encoding == LogEncoding)
  {
    const double step = params.contains("step") ? params["step"].get<double>() : LogDefaultStep;
    bool posinf = false;
    if (layout::allowsPosinf(name))
    {
      for (std::size_t i = 0; i < count && !posinf; ++i)
      {
        posinf = std::isinf(values[i]) && values[i] > 0;
      }
    }
    std::vector<QuantizedPlane> planes;
    if (name == "depth_moment")
    {
      if (!attenuation || shape.size() != 3)
      {
        throw std::invalid_argument(
          where + ": depth_moment in " + LogEncoding + " needs the entry's attenuation");
      }
      planes = orderedDepthPlanes(values, attenuation, shape, step);
    }
    else
    {
      planes = logPlanes(values, shape, step, posinf);
    }
    Json record = Json::object();
    record["encoding"] = encoding;
    record["shape"] = shape;
    const Json planeSet = encodeCodePlanes(planes, static_cast<int>(shape[1]),
      static_cast<int>(shape[0]), 16, planeFiles(name, planes.size()), posinf, true, level, files);
    for (auto it = planeSet.begin(); it != planeSet.end(); ++it)
    {
      record[it.key()] = it.value();
    }
    return record;
  }
  if (encoding == "png16" || encoding == "png8")
  {
    const int height = static_cast<int>(shape[0]), width = static_cast<int>(shape[1]);
    const std::size_t planes = shape.size() == 2 ? 1 : static_cast<std::size_t>(shape[2]);
    const std::size_t pixels = count / planes;
    bool posinf = false;
    if (layout::allowsPosinf(name))
    {
      for (std::size_t i = 0; i < count && !posinf; ++i)
      {
        posinf = std::isinf(values[i]) && values[i] > 0;
      }
    }
    PlaneSource source = [&](std::size_t k, std::vector<double>& out, std::vector<std::uint8_t>&)
    {
      out.resize(pixels);
      for (std::size_t p = 0; p < pixels; ++p)
      {
        out[p] = values[p * planes + k];
      }
    };
    Json record = Json::object();
    record["encoding"] = encoding;
    record["shape"] = shape;
    const Json planeSet = encodePlanes(
      source, width, height, bitsOf(encoding), planeFiles(name, planes), posinf, level, files);
    for (auto it = planeSet.begin(); it != planeSet.end(); ++it)
    {
      record[it.key()] = it.value();
    }
    return record;
  }
  if (shape.size() != 3)
  {
    throw std::invalid_argument(
      where + ": " + name + ": encoding " + encoding + " is for (H, W, N) arrays");
  }
  if (encoding == "kde")
  {
    return encodeKde(name, values, shape, params, files);
  }
  return encodeGmm(name, values, shape, encoding, params, files);
}

namespace
{
/// Where Tau alone decides a moment (and its form): +inf behind an opaque sample, 0 where the
/// bin has no optical depth. Returns whether it did, with the value in `out`.
bool momentFixedByTau(double tau, float& out)
{
  if (std::isinf(tau) && tau > 0)
  {
    out = INFINITY;
    return true;
  }
  if (!(std::isfinite(tau) && tau > 0))
  {
    out = 0.0f;
    return true;
  }
  return false;
}
} // namespace

std::string momentFormName(const std::string& name)
{
  return name == "optical_depth_moment1" ? "mean" : "sd";
}

std::vector<float> momentForm(const std::string& name, const float* tau, const float* m1,
  const float* m2, std::size_t count)
{
  const bool mean = momentFormName(name) == "mean";
  std::vector<float> out(count);
  for (std::size_t i = 0; i < count; ++i)
  {
    const double t = tau[i];
    if (momentFixedByTau(t, out[i]))
    {
      continue;
    }
    const double mu = static_cast<double>(m1[i]) / t;
    if (mean)
    {
      out[i] = static_cast<float>(mu);
      continue;
    }
    const double var = static_cast<double>(m2[i]) / t - mu * mu;
    out[i] = static_cast<float>(std::sqrt(std::max(var, 0.0)));
  }
  return out;
}

namespace
{
/// A moment stored in its form: decodes Tau, the mean (and for M2 the sd) and multiplies back.
class MomentPayload : public ArrayPayload
{
public:
  MomentPayload(const std::string& name, std::shared_ptr<const ArrayPayload> form,
    std::shared_ptr<const ArrayPayload> tau, std::shared_ptr<const ArrayPayload> mean,
    const std::string& where)
    : Name(name)
    , Form(std::move(form))
    , Tau(std::move(tau))
    , Mean(std::move(mean))
  {
    this->Paths = this->Form->paths();
    this->Shape = this->Form->shape();
    this->Encoding = this->Form->encoding();
    this->Where = where;
  }

  std::vector<float> load() const override
  {
    const std::vector<float> tau = this->Tau->load(), mean = this->Mean->load();
    const bool second = this->Name == "optical_depth_moment2";
    const std::vector<float> sd = second ? this->Form->load() : std::vector<float>();
    std::vector<float> out(tau.size());
    for (std::size_t i = 0; i < out.size(); ++i)
    {
      const double t = tau[i];
      if (momentFixedByTau(t, out[i]))
      {
        continue;
      }
      const double mu = mean[i];
      if (second)
      {
        const double s = sd[i];
        out[i] = static_cast<float>(t * (s * s + mu * mu));
      }
      else
      {
        out[i] = static_cast<float>(t * mu);
      }
    }
    const std::string at = firstPixel(this->Shape, out.size(),
      [&](std::size_t i) { return std::isnan(out[i]) || (std::isinf(out[i]) && out[i] < 0); });
    if (!at.empty())
    {
      storeFail(this->Where + ": " + this->Name +
        " decodes to NaN or -inf from its form (first at pixel " + at + ")");
    }
    return out;
  }

private:
  std::string Name;
  std::shared_ptr<const ArrayPayload> Form, Tau, Mean;
};
}

void openMoments(std::map<std::string, std::shared_ptr<const ArrayPayload>>& files,
  const Json& records, const std::string& where)
{
  const char* names[2] = { "optical_depth_moment1", "optical_depth_moment2" };
  bool any = false;
  for (const char* n : names)
  {
    any = any || (files.count(n) && records.contains(n) && records[n].is_object() &&
      records[n].contains("form"));
  }
  if (!any)
  {
    return;
  }
  for (const char* n : names)
  {
    if (!files.count(n))
    {
      continue;
    }
    const Json& r = records[n];
    const std::string want = momentFormName(n);
    if (!r.contains("form") || !r["form"].is_string() || r["form"].get<std::string>() != want)
    {
      storeFail(where + ": arrays." + n + ".form must be \"" + want +
        "\" (with the other moment in its form), got " +
        (r.contains("form") ? shortJson(r["form"]) : std::string("none")));
    }
  }
  if (!files.count("optical_depth"))
  {
    storeFail(where + ": the moments' forms need arrays.optical_depth");
  }
  const auto tau = files["optical_depth"];
  const auto mean = files.count(names[0]) ? files[names[0]] : nullptr;
  if (!mean)
  {
    storeFail(where + ": the moments' forms need arrays.optical_depth_moment1");
  }
  for (const char* n : names)
  {
    if (files.count(n))
    {
      files[n] = std::make_shared<MomentPayload>(n, files[n], tau, mean, where);
    }
  }
}

std::unique_ptr<ArrayPayload> openArray(const std::filesystem::path& directory, const Json& record,
  const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where,
  int version)
{
  const std::string key = "arrays." + name;
  if (!record.is_object())
  {
    storeFail(where + ": '" + key + "' must be an object, got " + shortJson(record));
  }
  std::string encoding;
  const auto e = record.find("encoding");
  if (e == record.end())
  {
    if (version != 1)
    {
      storeFail(where + ": " + key +
        ".encoding: missing; every array of a format version 2 entry names its encoding");
    }
    encoding = "float32";
  }
  else if (!e->is_string() || !isKnownEncoding(e->get<std::string>()))
  {
    std::string known;
    for (const auto& n : encodingNames())
    {
      known += (known.empty() ? "" : ", ") + n;
    }
    storeFail(where + ": " + key + ".encoding: unknown encoding " + shortJson(*e) +
      "; this reader reads " + known);
  }
  else
  {
    encoding = e->get<std::string>();
  }
  if (version == 1 && encoding != "float32")
  {
    storeFail(where + ": " + key + ".encoding \"" + encoding +
      "\" needs format version 2; format version 1 stores float32 only");
  }
  if (!record.contains("shape"))
  {
    storeFail(where + ": " + key + ": missing required key 'shape'");
  }
  if (record["shape"] != Json(shape))
  {
    storeFail(where + ": " + key + ".shape is " + shortJson(record["shape"]) + ", expected " +
      layout::shapeText(shape) + " from size and bins");
  }
  if (encoding == "float32")
  {
    if (record.contains("form"))
    {
      storeFail(where + ": " + key + ".form: float32 stores the moments themselves, not a form");
    }
    return std::make_unique<Float32Payload>(directory, record, shape, name, where);
  }
  if (encoding == "png16" || encoding == "png8" || encoding == LogEncoding)
  {
    return std::make_unique<PlanesPayload>(directory, record, shape, name, where, encoding);
  }
  if (encoding == light::Encoding)
  {
    return light::open(directory, record, shape, name, where);
  }
  if (encoding == pngdepth::Encoding)
  {
    return pngdepth::open(directory, record, shape, name, where);
  }
  if (encoding == "kde")
  {
    return std::make_unique<KdePayload>(directory, record, shape, name, where);
  }
  return std::make_unique<GmmPayload>(directory, record, shape, name, where, encoding);
}
}
