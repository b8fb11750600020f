#include "rafPlanes.h"

#include "rafPng.h"
#include "rafStoreError.h"
#include "rafStoreFiles.h"
#include "rafStoreLayout.h"
#include "rafWorkers.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace raf
{
QuantizedPlane quantizePlane(
  const double* values, std::size_t count, int bits, bool posinf, const std::uint8_t* mask)
{
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  double finiteMin = lo;
  bool used = false, anyFinite = false;
  for (std::size_t p = 0; p < count; ++p)
  {
    const double v = values[p];
    if (!std::isfinite(v))
    {
      continue;
    }
    anyFinite = true;
    finiteMin = std::min(finiteMin, v);
    if (!mask || mask[p])
    {
      used = true;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!used)
  {
    // A slot no pixel uses: its own filler values set the offset (Python does the same).
    lo = hi = anyFinite ? finiteMin : 0.0;
  }
  QuantizedPlane out;
  out.offset = lo;
  out.scale = hi - lo;
  out.codes.assign(count, 0);
  const int qf = planeLevels(bits, posinf);
  const double factor = out.scale > 0 ? qf / out.scale : 0.0;
  const std::uint16_t top = static_cast<std::uint16_t>((1 << bits) - 1);
  for (std::size_t p = 0; p < count; ++p)
  {
    const double v = values[p];
    if (mask && !mask[p])
    {
      continue;
    }
    if (std::isfinite(v))
    {
      if (out.scale > 0)
      {
        const double q = std::floor((v - lo) * factor + 0.5);
        out.codes[p] = static_cast<std::uint16_t>(q < 0 ? 0.0 : (q > qf ? qf : q));
      }
    }
    else if (posinf && v > 0)
    {
      out.codes[p] = top;
    }
  }
  return out;
}

QuantizedPlane quantizeLogPlane(const double* values, std::size_t count, int bits, double step,
  bool posinf)
{
  const int qf = planeLevels(bits, posinf) - 1;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t p = 0; p < count; ++p)
  {
    const double v = values[p];
    if (std::isfinite(v) && v > 0)
    {
      const double l = std::log(v);
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
  }
  QuantizedPlane out;
  out.codes.assign(count, 0);
  const bool any = lo <= hi;
  const double width = any ? std::max(step, (hi - lo) / qf) : step;
  if (any)
  {
    // The grid ends on the largest value, so that it comes back exactly (T = 1 stays 1).
    const double n = std::min(static_cast<double>(qf), std::ceil((hi - lo) / width));
    out.offset = hi - n * width;
    out.scale = width * qf;
  }
  const std::uint16_t top = static_cast<std::uint16_t>((1 << bits) - 1);
  for (std::size_t p = 0; p < count; ++p)
  {
    const double v = values[p];
    if (std::isfinite(v) && v > 0)
    {
      const double q = std::floor((std::log(v) - out.offset) / width + 0.5);
      out.codes[p] = static_cast<std::uint16_t>((q < 0 ? 0.0 : (q > qf ? qf : q)) + 1);
    }
    else if (posinf && std::isinf(v) && v > 0)
    {
      out.codes[p] = top;
    }
  }
  return out;
}

double logPlaneValue(std::uint16_t q, double offset, double scale, int bits, bool posinf)
{
  if (q == 0)
  {
    return 0.0;
  }
  if (posinf && q == (1 << bits) - 1)
  {
    return std::numeric_limits<double>::infinity();
  }
  return std::exp(offset + ((static_cast<double>(q) - 1.0) * scale) /
      static_cast<double>(planeLevels(bits, posinf) - 1));
}

Json encodeCodePlanes(const std::vector<QuantizedPlane>& planes, int width, int height, int bits,
  const std::vector<std::string>& files, bool posinf, bool log, int level, EncodedFiles& out)
{
  const std::size_t n = files.size();
  std::vector<std::vector<std::uint8_t>> pngs(n);
  std::vector<double> offsets(n), scales(n);
  forEachIndex(n,
    [&](std::size_t i)
    {
      offsets[i] = planes[i].offset;
      scales[i] = planes[i].scale;
      pngs[i] = encodeGrayPng(planes[i].codes.data(), width, height, bits, level);
    });
  Json record = Json::object();
  record["bits"] = bits;
  record["files"] = files;
  record["offset"] = offsets;
  record["scale"] = scales;
  record["posinf"] = posinf;
  if (log)
  {
    record["transform"] = "log";
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    out.emplace_back(files[i], std::move(pngs[i]));
  }
  return record;
}

Json encodePlanes(const PlaneSource& source, int width, int height, int bits,
  const std::vector<std::string>& files, bool posinf, int level, EncodedFiles& out)
{
  const std::size_t n = files.size();
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<std::vector<std::uint8_t>> pngs(n);
  std::vector<double> offsets(n), scales(n);
  forEachIndex(n,
    [&](std::size_t i)
    {
      std::vector<double> values;
      std::vector<std::uint8_t> mask;
      source(i, values, mask);
      if (values.size() != pixels || (!mask.empty() && mask.size() != pixels))
      {
        throw std::logic_error("encodePlanes: a plane source gave the wrong number of values");
      }
      QuantizedPlane q =
        quantizePlane(values.data(), pixels, bits, posinf, mask.empty() ? nullptr : mask.data());
      offsets[i] = q.offset;
      scales[i] = q.scale;
      pngs[i] = encodeGrayPng(q.codes.data(), width, height, bits, level);
    });
  Json record = Json::object();
  record["bits"] = bits;
  record["files"] = files;
  record["offset"] = offsets;
  record["scale"] = scales;
  record["posinf"] = posinf;
  for (std::size_t i = 0; i < n; ++i)
  {
    out.emplace_back(files[i], std::move(pngs[i]));
  }
  return record;
}

namespace
{
std::vector<double> checkNumbers(
  const Json& values, std::size_t count, const char* key, const std::string& where)
{
  if (!values.is_array() || values.size() != count)
  {
    storeFail(where + ": '" + key + "' must be a list of " + std::to_string(count) +
      " numbers (one per file), got " + shortJson(values));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i)
  {
    if (!isJsonNumber(values[i]) || std::fabs(values[i].get<double>()) > Float32Max)
    {
      storeFail(where + ": " + key + "[" + std::to_string(i) +
        "] must be a finite number within float32's range, got " + shortJson(values[i]));
    }
    out.push_back(values[i].get<double>());
  }
  return out;
}
}

PlaneSet::PlaneSet(const std::filesystem::path& directory, const Json& record, int count,
  int width, int height, const std::string& where, const std::string& key, bool allowPosinf,
  int requiredBits, bool allowLog)
  : Where(where + ": " + key)
  , Width(width)
  , Height(height)
{
  if (!record.is_object())
  {
    storeFail(this->Where + " must be an object with bits, files, offset and scale, got " +
      shortJson(record));
  }
  layout::requireKeys(record, { "bits", "files", "offset", "scale" }, this->Where);
  const Json& bits = record["bits"];
  const bool bitsOk = isJsonInt(bits) &&
    (requiredBits ? bits.get<long long>() == requiredBits
                  : (bits.get<long long>() == 8 || bits.get<long long>() == 16));
  if (!bitsOk)
  {
    storeFail(this->Where + ": 'bits' must be " +
      (requiredBits ? std::to_string(requiredBits) : std::string("8 or 16")) + ", got " +
      shortJson(bits));
  }
  this->Bits = bits.get<int>();
  const Json& files = record["files"];
  if (count < 0)
  {
    if (!files.is_array() || files.empty())
    {
      storeFail(this->Where + ": 'files' must be a non-empty list of file names, got " +
        shortJson(files));
    }
    count = static_cast<int>(files.size());
  }
  if (!files.is_array() || files.size() != static_cast<std::size_t>(count))
  {
    storeFail(this->Where + ": 'files' must list " + std::to_string(count) +
      " file names, got " + shortJson(files));
  }
  if (record.contains("posinf"))
  {
    const Json& p = record["posinf"];
    if (!p.is_boolean() || (p.get<bool>() && !allowPosinf))
    {
      storeFail(this->Where + ": 'posinf' must be " +
        (allowPosinf ? std::string("true or false") : std::string("false")) + ", got " +
        shortJson(p));
    }
    this->Posinf = p.get<bool>();
  }
  if (record.contains("transform"))
  {
    const Json& t = record["transform"];
    const bool isLog = t.is_string() && t.get<std::string>() == "log";
    if (!(t.is_string() && (t.get<std::string>() == "linear" || (isLog && allowLog))))
    {
      storeFail(this->Where + ": 'transform' must be " +
        (allowLog ? std::string("\"linear\" or \"log\"") : std::string("\"linear\"")) +
        ", got " + shortJson(t));
    }
    this->Log = isLog;
  }
  const auto n = static_cast<std::size_t>(count);
  this->Offset = checkNumbers(record["offset"], n, "offset", this->Where);
  this->Scale = checkNumbers(record["scale"], n, "scale", this->Where);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (this->Log)
    {
      // Codes may reach beyond the values written (the step is fixed): decoded values are
      // checked against float32's range when decoded.
      if (this->Scale[i] < 0 || this->Offset[i] > LogFloat32Max)
      {
        storeFail(this->Where + ": plane " + std::to_string(i) +
          ": scale must be >= 0 and offset at most ln(float32 max), got offset " +
          pythonFloatRepr(this->Offset[i]) + ", scale " + pythonFloatRepr(this->Scale[i]));
      }
      continue;
    }
    if (this->Scale[i] < 0 || std::fabs(this->Offset[i] + this->Scale[i]) > Float32Max)
    {
      storeFail(this->Where + ": plane " + std::to_string(i) +
        ": scale must be >= 0 and offset + scale within float32's range, got offset " +
        pythonFloatRepr(this->Offset[i]) + ", scale " + pythonFloatRepr(this->Scale[i]));
    }
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::string name =
      layout::plainRelative(files[i], key + ".files[" + std::to_string(i) + "]", where);
    const std::string path = (directory / name).string();
    const PngHeader h = files::pngHeader(directory.string(), name, this->Where);
    if (h.colorType != 0 || h.bitDepth != this->Bits)
    {
      storeFail(this->Where + ": " + path + " must be a " + std::to_string(this->Bits) +
        "-bit gray PNG, it is " + std::to_string(h.bitDepth) + "-bit of colour type " +
        std::to_string(h.colorType));
    }
    if (h.width != static_cast<std::uint32_t>(width) || h.height != static_cast<std::uint32_t>(height))
    {
      storeFail(this->Where + ": " + path + " is " + std::to_string(h.width) + "x" +
        std::to_string(h.height) + ", but the entry's size is " + std::to_string(width) + "x" +
        std::to_string(height));
    }
    this->Paths.push_back(path);
    this->Names.push_back(name);
  }
  this->Directory = directory.string();
}

std::vector<std::uint16_t> PlaneSet::codes(std::size_t i) const
{
  const std::string& path = this->Paths.at(i);
  try
  {
    return decodeGrayPng(files::readBytes(this->Directory, this->Names.at(i), ""), this->Width,
      this->Height, this->Bits, path);
  }
  catch (const StoreError& e)
  {
    storeFail(this->Where + ": " + e.what());
  }
}

double PlaneSet::value(std::size_t i, std::uint16_t q) const
{
  if (this->Log)
  {
    const double v = logPlaneValue(q, this->Offset[i], this->Scale[i], this->Bits, this->Posinf);
    if (v > Float32Max && !(this->Posinf && q == (1 << this->Bits) - 1))
    {
      storeFail(this->Where + ": " + this->Paths.at(i) +
        ": codes decode beyond float32's range (offset " + pythonFloatRepr(this->Offset[i]) +
        ", scale " + pythonFloatRepr(this->Scale[i]) + ")");
    }
    return v;
  }
  if (this->Posinf && q == (1 << this->Bits) - 1)
  {
    return std::numeric_limits<double>::infinity();
  }
  return this->Offset[i] + (static_cast<double>(q) * this->Scale[i]) /
    static_cast<double>(planeLevels(this->Bits, this->Posinf));
}

void PlaneSet::decode(std::size_t i, float* out, std::size_t stride) const
{
  const std::vector<std::uint16_t> q = this->codes(i);
  for (std::size_t p = 0; p < q.size(); ++p)
  {
    out[p * stride] = static_cast<float>(this->value(i, q[p]));
  }
}

void PlaneSet::decode(std::size_t i, double* out, std::size_t stride) const
{
  const std::vector<std::uint16_t> q = this->codes(i);
  for (std::size_t p = 0; p < q.size(); ++p)
  {
    out[p * stride] = this->value(i, q[p]);
  }
}
}
