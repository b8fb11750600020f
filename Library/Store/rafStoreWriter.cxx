#include "rafStoreWriter.h"

#include "rafAtomicFiles.h"
#include "rafCinemaIndex.h"
#include "rafEncodings.h"
#include "rafLight.h"
#include "rafPngDepth.h"
#include "rafPng.h"
#include "rafPreview.h"
#include "rafStoreError.h"
#include "rafStoreLayout.h"
#include "rafStoreReader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <system_error>

#ifndef RAF_VERSION
#define RAF_VERSION "unknown"
#endif

namespace fs = std::filesystem;

namespace raf
{
namespace
{
[[noreturn]] void bad(const std::string& message)
{
  throw std::invalid_argument(message);
}

/// Runs a layout check on data the caller gave: its StoreError becomes std::invalid_argument.
template <typename Check>
void callerCheck(Check check)
{
  try
  {
    check();
  }
  catch (const StoreError& e)
  {
    bad(e.what());
  }
}

std::string entryWhere(const EntryData& e)
{
  return "entry (time step " + std::to_string(e.timeStep) + ", view " + std::to_string(e.view) + ")";
}

/// Refuses NaN and infinities (+inf is allowed in optical depth: a sample of opacity 1).
void checkValues(const std::vector<float>& values, std::size_t rowValues, const char* name,
  const std::string& where, bool allowPosinf)
{
  // A branch-free pass first (v - v is 0 for every finite v, NaN otherwise; it vectorises),
  // and the exact test, which names the first bad row, only when it finds something.
  bool allFinite = true;
  for (const float v : values)
  {
    allFinite &= (v - v == 0.0f);
  }
  if (allFinite)
  {
    return;
  }
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    const float v = values[i];
    if (!std::isfinite(v) && !(allowPosinf && std::isinf(v) && v > 0))
    {
      bad(where + ": '" + name + "' holds " +
        (allowPosinf ? "NaN or -inf" : "NaN or infinity") + " (first in row " +
        std::to_string(i / rowValues) + ")");
    }
  }
}

void checkSize(const std::vector<float>& values, std::size_t expected, const char* name,
  const char* form, const std::string& where)
{
  if (values.size() != expected)
  {
    bad(where + ": '" + name + "' must hold " + form + " = " + std::to_string(expected) +
      " values, got " + std::to_string(values.size()));
  }
}

/// Keys meta.json gets from the arguments or from EntryMeta's fields: `extra` may not repeat them.
const std::set<std::string>& reservedKeys()
{
  static const std::set<std::string> keys = { "format", "format_version", "time_step", "time",
    "view", "size", "bins", "channels", "row_order", "encoding", "encoding_params", "arrays",
    "ground_truth", "range", "range_mode", "array", "component", "camera", "opacity",
    "sample_distance", "unit_distance", "timings", "source", "generator", "depth_layers",
    "moment_origin" };
  return keys;
}

Json cameraJson(const StoreCamera& c)
{
  Json j = Json::object();
  j["position"] = c.position;
  j["focal_point"] = c.focalPoint;
  j["view_up"] = c.viewUp;
  j["view_angle"] = c.viewAngle;
  j["parallel_projection"] = c.parallelProjection;
  j["parallel_scale"] = c.parallelScale;
  return j;
}

/// The descriptive keys of `m`, validated, in the order they are written.
Json descriptiveJson(const EntryMeta& m, const std::string& where)
{
  Json out = Json::object();
  if (m.array)
  {
    out["array"] = *m.array;
  }
  if (m.component)
  {
    if (*m.component < -1)
    {
      bad(where + ": 'component' must be an index >= 0, or -1 for \"magnitude\", got " +
        std::to_string(*m.component));
    }
    out["component"] = *m.component < 0 ? Json("magnitude") : Json(*m.component);
  }
  out["range"] = m.range;
  callerCheck([&]() { layout::checkRange(out["range"], "range", where); });
  if (m.rangeMode)
  {
    if (*m.rangeMode != "auto" && *m.rangeMode != "custom")
    {
      bad(where + ": 'range_mode' must be one of 'auto', 'custom', got '" + *m.rangeMode + "'");
    }
    out["range_mode"] = *m.rangeMode;
  }
  if (m.camera)
  {
    out["camera"] = cameraJson(*m.camera);
    callerCheck([&]() { layout::checkCamera(out["camera"], where); });
  }
  if (!m.opacity.empty())
  {
    out["opacity"] = m.opacity;
    callerCheck([&]() { layout::checkPointList(out["opacity"], { "v", "a" }, "opacity", where); });
  }
  for (const auto& [key, value] : { std::pair<const char*, const std::optional<double>*>{
                                      "sample_distance", &m.sampleDistance },
         std::pair<const char*, const std::optional<double>*>{ "unit_distance", &m.unitDistance } })
  {
    if (*value)
    {
      out[key] = **value;
      callerCheck([&]() { layout::checkPositive(out[key], key, where); });
    }
  }
  if (m.momentOrigin)
  {
    if (!std::isfinite(*m.momentOrigin))
    {
      bad(where + ": 'moment_origin' must be a finite number (the view depth the optical-depth "
                  "moments are measured from)");
    }
    out["moment_origin"] = *m.momentOrigin;
  }
  for (const auto& [key, value] :
    { std::pair<const char*, const Json*>{ "timings", &m.timings },
      std::pair<const char*, const Json*>{ "source", &m.source } })
  {
    if (!value->is_null())
    {
      if (!value->is_object())
      {
        bad(where + ": '" + key + "' must be an object, got " + shortJson(*value));
      }
      out[key] = *value;
    }
  }
  if (!m.extra.is_null())
  {
    if (!m.extra.is_object())
    {
      bad(where + ": 'extra' metadata must be an object, got " + shortJson(m.extra));
    }
    for (auto it = m.extra.begin(); it != m.extra.end(); ++it)
    {
      if (reservedKeys().count(it.key()))
      {
        bad(where + ": extra metadata key '" + it.key() +
          "' is one the writer derives or EntryMeta holds; set it there, or leave it out");
      }
      out[it.key()] = it.value();
    }
  }
  out["generator"] = m.generator ? *m.generator : defaultGenerator();
  return out;
}

/// The sizes and values of one set of RAF arrays, an entry's or one of its depth layers': F and
/// T required, D and Tau when given, each of its shape and finite (Tau may hold +inf).
void checkArrays(const EntryArrays& a, const std::string& where)
{
  const std::size_t pixels = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
  const std::size_t cube = pixels * static_cast<std::size_t>(a.bins);
  const std::size_t rowBins = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.bins);
  checkSize(a.attenuation, cube, "attenuation", "H * W * N", where);
  checkSize(a.transmittance, pixels, "transmittance", "H * W", where);
  if (!a.depthMoment.empty())
  {
    checkSize(a.depthMoment, cube, "depth_moment", "H * W * N", where);
  }
  if (!a.opticalDepth.empty())
  {
    checkSize(a.opticalDepth, cube, "optical_depth", "H * W * N", where);
  }
  if (a.opticalDepthMoment1.empty() != a.opticalDepthMoment2.empty() ||
    (!a.opticalDepthMoment1.empty() && a.opticalDepth.empty()))
  {
    bad(where + ": 'optical_depth_moment1' and 'optical_depth_moment2' go together and with "
                "'optical_depth'");
  }
  if (!a.opticalDepthMoment1.empty())
  {
    checkSize(a.opticalDepthMoment1, cube, "optical_depth_moment1", "H * W * N", where);
    checkSize(a.opticalDepthMoment2, cube, "optical_depth_moment2", "H * W * N", where);
  }
  checkValues(a.attenuation, rowBins, "attenuation", where, false);
  checkValues(a.transmittance, static_cast<std::size_t>(a.width), "transmittance", where, false);
  checkValues(a.depthMoment, rowBins, "depth_moment", where, false);
  checkValues(a.opticalDepth, rowBins, "optical_depth", where, true);
  checkValues(a.opticalDepthMoment1, rowBins, "optical_depth_moment1", where, true);
  checkValues(a.opticalDepthMoment2, rowBins, "optical_depth_moment2", where, true);
}

void checkGroundTruth(const GroundTruth& gt, int width, int height, const std::string& where)
{
  const std::string gwhere = where + ": ground_truth";
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  checkSize(gt.rgb, 3 * pixels, "rgb", "H * W * 3", gwhere);
  checkSize(gt.transmittance, pixels, "transmittance", "H * W", gwhere);
  checkValues(gt.rgb, 3 * static_cast<std::size_t>(width), "rgb", gwhere, false);
  checkValues(gt.transmittance, static_cast<std::size_t>(width), "transmittance", gwhere, false);
  callerCheck(
    [&]()
    {
      layout::checkPointList(Json(gt.color), { "v", "r", "g", "b" }, "color", gwhere);
      layout::checkPointList(Json(gt.opacity), { "v", "a" }, "opacity", gwhere);
      layout::checkColor(Json(gt.background), "background", gwhere);
    });
  for (double s : gt.opacityScale)
  {
    if (!std::isfinite(s) || s < 0)
    {
      bad(gwhere + ": 'opacity_scale' factors must be finite and >= 0");
    }
  }
  if (gt.png == GroundTruth::Png::Given && gt.pngImage.size() != 3 * pixels)
  {
    bad(gwhere + ": the given png image must be " + std::to_string(width) + "x" +
      std::to_string(height) + " RGB (" + std::to_string(3 * pixels) + " bytes), got " +
      std::to_string(gt.pngImage.size()) + " bytes");
  }
}

/// An entry checked and encoded in memory, ready to be written.
struct PreparedEntry
{
  std::string dirname;
  std::string where;
  std::string metaText;
  EncodedFiles files;
  Json record;
  int timeStep = 0;
  int view = 0;
};

/// Depth layers: 2..64 of them with the entry's shapes and channels, L + 1 finite
/// non-decreasing boundaries (docs/format.md, "Depth layers").
void checkLayers(const EntryData& e, const std::string& where)
{
  if (e.layers.empty())
  {
    if (!e.layerBoundaries.empty())
    {
      bad(where + ": layer boundaries given without depth layers");
    }
    return;
  }
  const std::size_t L = e.layers.size();
  if (L < 2 || L > static_cast<std::size_t>(options::MaxDepthLayers))
  {
    bad(where + ": " + std::to_string(L) + " depth layers given; a layered entry has 2.." + std::to_string(options::MaxDepthLayers));
  }
  if (e.layerBoundaries.size() != L + 1)
  {
    bad(where + ": depth layers need " + std::to_string(L + 1) + " boundaries, got " +
      std::to_string(e.layerBoundaries.size()));
  }
  for (std::size_t i = 0; i < e.layerBoundaries.size(); ++i)
  {
    if (!std::isfinite(e.layerBoundaries[i]) || (i > 0 && e.layerBoundaries[i] < e.layerBoundaries[i - 1]))
    {
      bad(where + ": depth layer boundaries must be finite and non-decreasing");
    }
  }
  for (std::size_t l = 0; l < L; ++l)
  {
    const EntryArrays& a = e.layers[l];
    const std::string lw = where + ": depth layer " + std::to_string(l);
    if (a.width != e.arrays.width || a.height != e.arrays.height || a.bins != e.arrays.bins ||
      a.depthMoment.empty() != e.arrays.depthMoment.empty() ||
      a.opticalDepth.empty() != e.arrays.opticalDepth.empty() ||
      a.opticalDepthMoment1.empty() != e.arrays.opticalDepthMoment1.empty() ||
      a.opticalDepthMoment2.empty() != e.arrays.opticalDepthMoment2.empty())
    {
      bad(lw + ": size, bins and channels must be the entry's");
    }
    checkArrays(a, lw);
  }
}

/// A record with every file name in it ("file", "count" and png-light's "transmittance" strings,
/// "files" lists, at any depth) put under `prefix`, as the layers' records are (Python
/// raf.writer.layerfiles.prefixed).
Json prefixed(const Json& record, const std::string& prefix)
{
  Json out = Json::object();
  for (auto it = record.begin(); it != record.end(); ++it)
  {
    const Json& v = it.value();
    if ((it.key() == "file" || it.key() == "count" || it.key() == "transmittance") &&
      v.is_string())
    {
      out[it.key()] = prefix + v.get<std::string>();
    }
    else if (it.key() == "files" && v.is_array())
    {
      Json list = Json::array();
      for (const Json& f : v)
      {
        list.push_back(f.is_string() ? Json(prefix + f.get<std::string>()) : f);
      }
      out[it.key()] = list;
    }
    else if (v.is_object())
    {
      out[it.key()] = prefixed(v, prefix);
    }
    else
    {
      out[it.key()] = v;
    }
  }
  return out;
}

/// The records of one set of RAF arrays (an entry's or a layer's), their files added to `files`
/// under `prefix`; `channels` receives the optional channels present.
Json encodeArrays(const EntryArrays& a, const Encoding& encoding, const Json& params,
  const std::string& where, const std::string& prefix, EncodedFiles& files,
  std::vector<std::string>* channels)
{
  Json records = Json::object();
  EncodedFiles own;
  const bool hasChannels = !a.depthMoment.empty() || !a.opticalDepth.empty();
  Json arrayParams = params;
  if (!hasChannels && (encoding.name == light::Encoding || encoding.name == pngdepth::Encoding))
  {
    const auto pixels = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
    std::pair<Json, Json> ft;
    if (encoding.name == pngdepth::Encoding &&
      pngdepth::applies(a.attenuation.data(), a.transmittance.data(), pixels,
        static_cast<std::size_t>(a.bins)))
    {
      ft = pngdepth::encode(
        a.attenuation.data(), a.transmittance.data(), a.width, a.height, a.bins, params, own);
    }
    else
    {
      // png-light, or png-depth of what is not an attenuation function (T + sum F far from 1):
      // png-light's codes hold any light (docs/format.md, "png-depth").
      Json lightParams = params;
      if (encoding.name == pngdepth::Encoding)
      {
        lightParams["step"] = light::DefaultStep;
      }
      ft = light::encode(a.attenuation.data(), a.transmittance.data(), a.width, a.height, a.bins,
        lightParams, own);
    }
    records["attenuation"] = prefix.empty() ? ft.first : prefixed(ft.first, prefix);
    records["transmittance"] = prefix.empty() ? ft.second : prefixed(ft.second, prefix);
    for (auto& file : own)
    {
      files.emplace_back(prefix + file.first, std::move(file.second));
    }
    return records;
  }
  if (encoding.name == light::Encoding || encoding.name == pngdepth::Encoding)
  {
    arrayParams["step"] = 0.004; // the channels' png16-log planes, at that encoding's default
  }
  for (const auto& name : layout::payloadNames())
  {
    const std::vector<float>& values = a.payload(name);
    if (values.empty())
    {
      continue;
    }
    const std::string channel = layout::channelOf(name);
    if (channels && !channel.empty() &&
      std::find(channels->begin(), channels->end(), channel) == channels->end())
    {
      channels->push_back(channel);
    }
    const std::string arrayEnc = arrayEncoding(encoding.name, name, hasChannels);
    const auto shape = layout::payloadShape(name, a.width, a.height, a.bins);
    Json r;
    if (channel == "optical_depth_moments" && arrayEnc != "float32")
    {
      // quantised as each bin's mean position and spread (docs/format.md)
      const std::vector<float> form = momentForm(name, a.opticalDepth.data(),
        a.opticalDepthMoment1.data(), a.opticalDepthMoment2.data(), values.size());
      r = encodeArray(name, form.data(), shape, arrayEnc, arrayParams, where, own);
      r["form"] = momentFormName(name);
    }
    else
    {
      r = encodeArray(name, values.data(), shape, arrayEnc, arrayParams, where, own,
        name == "depth_moment" ? a.attenuation.data() : nullptr);
    }
    records[name] = prefix.empty() ? r : prefixed(r, prefix);
  }
  for (auto& f : own)
  {
    files.emplace_back(prefix + f.first, std::move(f.second));
  }
  return records;
}

/// Everything validateEntry checks; returns the completed encoding parameters.
Json validate(const EntryData& e, const Encoding& encoding)
{
  const std::string where = entryWhere(e);
  if (e.timeStep < 0 || e.view < 0)
  {
    bad(where + ": 'time_step' and 'view' must be integers >= 0");
  }
  if (!std::isfinite(e.time))
  {
    bad(where + ": 'time' must be a finite number, got " + std::to_string(e.time));
  }
  const EntryArrays& a = e.arrays;
  if (a.width < 1 || a.height < 1)
  {
    bad(where + ": the image size must be at least 1 x 1, got " + std::to_string(a.width) + " x " +
      std::to_string(a.height));
  }
  if (a.bins < 1 || a.bins > layout::MaxBins)
  {
    bad(where + ": 'attenuation' has " + std::to_string(a.bins) + " bins; 1 to " +
      std::to_string(layout::MaxBins) + " are allowed");
  }
  checkArrays(a, where);
  if (!a.opticalDepthMoment1.empty() && !e.meta.momentOrigin)
  {
    bad(where + ": the optical-depth moments need meta 'moment_origin' (the view depth they are "
                "measured from)");
  }
  const Json params = checkEncodingParams(encoding.name, encoding.params, a.bins, where);
  // Formatting refuses NaN, infinities and invalid UTF-8 in free-form metadata.
  formatJson(descriptiveJson(e.meta, where + ": meta"), where + ": meta");
  if (e.groundTruth)
  {
    checkGroundTruth(*e.groundTruth, a.width, a.height, where);
  }
  checkLayers(e, where);
  return params;
}

Json groundTruthRecord(const GroundTruth& gt, int width, int height)
{
  Json arrays = Json::object();
  for (const char* name : { "rgb", "transmittance" })
  {
    Json r = Json::object();
    r["file"] = layout::groundTruthFile(name);
    r["dtype"] = layout::DType;
    r["shape"] = layout::groundTruthShape(name, width, height);
    arrays[name] = r;
  }
  Json doc = Json::object();
  doc["arrays"] = arrays;
  if (gt.png != GroundTruth::Png::None)
  {
    doc["png"] = layout::GroundTruthPng;
  }
  doc["color"] = gt.color;
  doc["opacity"] = gt.opacity;
  doc["background"] = gt.background;
  if (!gt.opacityScale.empty())
  {
    doc["opacity_scale"] = gt.opacityScale;
  }
  return doc;
}

/// rgb + T * background in 8 bits, round(clamp(c, 0, 1) * 255) with halves up (conventions 11).
std::vector<std::uint8_t> compositePng(const GroundTruth& gt, int width, int height)
{
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<std::uint8_t> rgb(3 * pixels);
  for (std::size_t p = 0; p < pixels; ++p)
  {
    for (std::size_t c = 0; c < 3; ++c)
    {
      const double v = static_cast<double>(gt.rgb[3 * p + c]) +
        static_cast<double>(gt.transmittance[p]) * gt.background[c];
      rgb[3 * p + c] =
        static_cast<std::uint8_t>(std::floor(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5));
    }
  }
  return encodeRgb8Png(rgb.data(), width, height, 6);
}

PreparedEntry prepare(const EntryData& e, const Encoding& encoding)
{
  const Json params = validate(e, encoding);
  PreparedEntry out;
  out.where = entryWhere(e);
  out.dirname = layout::entryDirName(e.timeStep, e.view);
  out.timeStep = e.timeStep;
  out.view = e.view;
  const EntryArrays& a = e.arrays;
  std::vector<std::string> channels;
  const Json records = encodeArrays(a, encoding, params, out.where, "", out.files, &channels);
  Json meta = Json::object();
  meta["format"] = layout::EntryFormat;
  meta["format_version"] = encodingVersion(encoding.name);
  meta["time_step"] = e.timeStep;
  meta["time"] = e.time;
  meta["view"] = e.view;
  const Json described = descriptiveJson(e.meta, out.where + ": meta");
  for (auto it = described.begin(); it != described.end(); ++it)
  {
    meta[it.key()] = it.value();
  }
  meta["size"] = { a.width, a.height };
  meta["bins"] = a.bins;
  meta["channels"] = channels;
  meta["row_order"] = layout::RowOrder;
  meta["encoding"] = encoding.name;
  if (encoding.name != "float32")
  {
    meta["encoding_params"] = params;
  }
  meta["arrays"] = records;
  if (e.groundTruth)
  {
    const GroundTruth& gt = *e.groundTruth;
    meta["ground_truth"] = groundTruthRecord(gt, a.width, a.height);
    out.files.emplace_back(
      layout::groundTruthFile("rgb"), float32Bytes(gt.rgb.data(), gt.rgb.size()));
    out.files.emplace_back(layout::groundTruthFile("transmittance"),
      float32Bytes(gt.transmittance.data(), gt.transmittance.size()));
    if (gt.png == GroundTruth::Png::Composite)
    {
      out.files.emplace_back(layout::GroundTruthPng, compositePng(gt, a.width, a.height));
    }
    else if (gt.png == GroundTruth::Png::Given)
    {
      out.files.emplace_back(
        layout::GroundTruthPng, encodeRgb8Png(gt.pngImage.data(), a.width, a.height, 6));
    }
  }
  // after ground_truth, in the order of the Python writer (meta.json byte for byte)
  if (!e.layers.empty())
  {
    Json layerRecords = Json::array();
    for (std::size_t l = 0; l < e.layers.size(); ++l)
    {
      char prefix[16];
      std::snprintf(prefix, sizeof(prefix), "layer_%02d/", static_cast<int>(l));
      layerRecords.push_back(encodeArrays(e.layers[l], encoding, params,
        out.where + ": depth layer " + std::to_string(l), prefix, out.files, nullptr));
    }
    Json layers = Json::object();
    layers["count"] = e.layers.size();
    layers["depth"] = "view";
    layers["boundaries"] = e.layerBoundaries;
    layers["arrays"] = layerRecords;
    meta["depth_layers"] = layers;
  }
  if (!e.groundTruth || e.groundTruth->png == GroundTruth::Png::None)
  {
    // data.csv lists an image for every entry: without a ground-truth image, a preview.
    out.files.emplace_back(layout::PreviewPng,
      preview::png(a.attenuation.data(), a.transmittance.data(), a.width, a.height, a.bins));
  }
  out.metaText = formatJson(meta, out.where + ": meta");
  out.record = Json::object();
  out.record["time_step"] = e.timeStep;
  out.record["time"] = e.time;
  out.record["view"] = e.view;
  out.record["path"] = out.dirname;
  return out;
}

/// Writes a prepared entry into `parent` as parent/<dirname>: files into
/// `.<dirname>.partial-<random>`, meta.json last, then one rename. Returns the final path.
std::string writeEntryDirectory(const std::string& parent, const PreparedEntry& e)
{
  const std::string final = (fs::path(parent) / e.dirname).string();
  const std::string tmp = (fs::path(parent) / ("." + e.dirname + ".partial-" + files::randomToken())).string();
  files::makeDirectory(tmp, final);
  try
  {
    files::markWriter(tmp);
    std::set<std::string> subdirs;
    for (const auto& [rel, bytes] : e.files)
    {
      const fs::path target = fs::path(tmp) / rel;
      const std::string sub = target.parent_path().string();
      if (sub != tmp && subdirs.insert(sub).second)
      {
        std::error_code ec;
        fs::create_directories(sub, ec);
        if (ec)
        {
          storeFail(final + ": cannot create the directory " + sub + ": " + ec.message());
        }
      }
      files::writeNewFile(target.string(), bytes);
    }
    files::writeNewFile((fs::path(tmp) / layout::MetaFile).string(), e.metaText);
    for (const auto& sub : subdirs)
    {
      files::syncDirectory(sub);
    }
    files::unmarkWriter(tmp);
    files::syncDirectory(tmp);
    files::renamePath(tmp, final, final);
  }
  catch (...)
  {
    files::removeTree(tmp);
    throw;
  }
  files::syncDirectory(parent);
  return final;
}

/// The text of raf.json: `base` (another store's index, or nothing) with format, version and the
/// records sorted by (time_step, view).
std::string indexText(std::vector<Json> records, const Json& base)
{
  Json doc = base.is_object() ? base : Json::object();
  doc["format"] = layout::StoreFormat;
  doc["format_version"] = layout::FormatVersion;
  std::stable_sort(records.begin(), records.end(),
    [](const Json& a, const Json& b)
    {
      return std::make_pair(a["time_step"].get<long long>(), a["view"].get<long long>()) <
        std::make_pair(b["time_step"].get<long long>(), b["view"].get<long long>());
    });
  doc["entries"] = records;
  return formatJson(doc, layout::IndexFile);
}

bool pathExists(const fs::path& p)
{
  std::error_code ec;
  return fs::symlink_status(p, ec).type() != fs::file_type::not_found && !ec;
}

/// `path` without a trailing separator ("out.raf/" -> "out.raf").
fs::path cleanPath(const std::string& path)
{
  fs::path p = fs::path(path).lexically_normal();
  if (!p.has_filename() && p.has_parent_path())
  {
    p = p.parent_path();
  }
  return p;
}

void checkTarget(const fs::path& path, bool overwrite)
{
  if (!pathExists(path))
  {
    return;
  }
  if (!isStoreDirectory(path.string()))
  {
    storeFail(path.string() + ": exists and is not a RAF store (no raf.json); refusing to replace it");
  }
  if (!overwrite)
  {
    storeFail(path.string() + ": a RAF store already exists there; pass overwrite to replace it, "
                              "or use appendEntry to add entries to it");
  }
}
}

std::string defaultGenerator()
{
  return std::string("raf-cxx ") + RAF_VERSION;
}

void validateEntry(const EntryData& entry, const Encoding& encoding)
{
  validate(entry, encoding);
}

Json entryMetadata(const EntryData& entry, const Encoding& encoding)
{
  return Json::parse(prepare(entry, encoding).metaText);
}

StoreWriter::StoreWriter(const std::string& path, bool overwrite, Encoding encoding)
  : Overwrite(overwrite)
  , Enc(std::move(encoding))
{
  const fs::path p = cleanPath(path);
  this->Path = p.string();
  checkEncodingParams(this->Enc.name, this->Enc.params, layout::MaxBins, this->Path + ": store encoding");
  checkTarget(p, overwrite);
  const fs::path parent = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
  {
    storeFail(this->Path + ": cannot create the store, directory " + parent.string() +
      " does not exist");
  }
  files::removeStalePartials(parent.string(), p.filename().string()); // of killed writers
  this->Temporary =
    (parent / ("." + p.filename().string() + ".partial-" + files::randomToken())).string();
  files::makeDirectory(this->Temporary, this->Path);
  this->Open = true;
  try
  {
    files::markWriter(this->Temporary);
  }
  catch (...)
  {
    this->abort();
    throw;
  }
}

StoreWriter::~StoreWriter()
{
  this->abort();
}

std::string StoreWriter::add(const EntryData& entry)
{
  if (!this->Open)
  {
    storeFail(this->Path + ": the StoreWriter is already committed or aborted");
  }
  const auto key = std::make_pair(entry.timeStep, entry.view);
  if (this->Records.count(key))
  {
    bad(this->Path + ": time step " + std::to_string(entry.timeStep) + ", view " +
      std::to_string(entry.view) + " was already added");
  }
  const PreparedEntry e = prepare(entry, this->Enc);
  writeEntryDirectory(this->Temporary, e);
  this->Records[key] = e.record;
  return e.dirname;
}

void StoreWriter::commit()
{
  if (!this->Open)
  {
    storeFail(this->Path + ": the StoreWriter is already committed or aborted");
  }
  try
  {
    const fs::path p(this->Path);
    checkTarget(p, this->Overwrite);
    std::vector<Json> records;
    Json list = Json::array();
    for (const auto& [key, r] : this->Records)
    {
      records.push_back(r);
      list.push_back(r);
    }
    files::replaceFile((fs::path(this->Temporary) / layout::IndexFile).string(), indexText(records, Json()));
    files::replaceFile((fs::path(this->Temporary) / layout::CinemaFile).string(),
      cinemaCsv(list, this->Temporary));
    files::unmarkWriter(this->Temporary);
    files::syncDirectory(this->Temporary);
    // Publish: the old store (if replaced) aside, the new one in, the old one removed.
    std::string old;
    if (pathExists(p))
    {
      old = (p.parent_path() / ("." + p.filename().string() + ".old-" + files::randomToken())).string();
      files::renamePath(this->Path, old, this->Path);
    }
    try
    {
      files::renamePath(this->Temporary, this->Path, this->Path + ": cannot publish the store");
    }
    catch (...)
    {
      if (!old.empty())
      {
        std::rename(old.c_str(), this->Path.c_str());
      }
      throw;
    }
    files::syncDirectory(p.parent_path().empty() ? "." : p.parent_path().string());
    if (!old.empty())
    {
      files::removeTree(old);
    }
  }
  catch (...)
  {
    this->abort();
    throw;
  }
  this->Open = false;
}

void StoreWriter::abort() noexcept
{
  if (this->Open)
  {
    this->Open = false;
    files::removeTree(this->Temporary);
  }
}

void writeStore(const std::string& path, const std::vector<EntryData>& entries,
  const Encoding& encoding, bool overwrite)
{
  std::set<std::pair<int, int>> seen;
  for (const auto& e : entries)
  {
    validate(e, encoding);
    if (!seen.insert({ e.timeStep, e.view }).second)
    {
      bad(path + ": time step " + std::to_string(e.timeStep) + ", view " + std::to_string(e.view) +
        " is given twice");
    }
  }
  StoreWriter writer(path, overwrite, encoding);
  for (const auto& e : entries)
  {
    writer.add(e);
  }
  writer.commit();
}

std::string appendEntry(const std::string& storePath, const EntryData& entry, const Encoding& encoding)
{
  const PreparedEntry e = prepare(entry, encoding);
  const fs::path path = cleanPath(storePath);
  const std::string p = path.string();
  if (!pathExists(path))
  {
    try
    {
      StoreWriter(p).commit();
    }
    catch (const StoreError&)
    {
      if (!isStoreDirectory(p)) // not merely created by another process meanwhile
      {
        throw;
      }
    }
  }
  if (!isStoreDirectory(p))
  {
    storeFail(p + ": not a RAF store (no raf.json); refusing to add an entry to it");
  }
  files::DirectoryLock lock(p);
  files::removeStalePartials(p); // entries of killed appenders
  const Json doc = readStoreIndex(p);
  std::vector<Json> records(doc["entries"].begin(), doc["entries"].end());
  for (const auto& r : records)
  {
    if (r["time_step"].get<long long>() == e.timeStep && r["view"].get<long long>() == e.view)
    {
      storeFail(p + ": already holds time step " + std::to_string(e.timeStep) + ", view " +
        std::to_string(e.view));
    }
    if (fs::path(r["path"].get<std::string>()).lexically_normal() == fs::path(e.dirname))
    {
      storeFail(p + ": the index already uses the directory " + e.dirname + " for another entry");
    }
  }
  const fs::path leftover = path / e.dirname;
  if (pathExists(leftover))
  {
    // Not in the index, so the leftover of an interrupted append: replaced.
    std::error_code ec;
    fs::remove_all(leftover, ec);
    if (ec)
    {
      storeFail(leftover.string() + ": cannot remove the leftover of an interrupted append: " +
        ec.message());
    }
  }
  const std::string final = writeEntryDirectory(p, e);
  records.push_back(e.record);
  try
  {
    files::replaceFile((path / layout::IndexFile).string(), indexText(records, doc));
  }
  catch (...)
  {
    files::removeTree(final);
    throw;
  }
  // After the index: data.csv is derived from raf.json; a crash between the two leaves it one
  // entry behind until the next write, never ahead.
  Json list(records);
  files::replaceFile((path / layout::CinemaFile).string(), cinemaCsv(list, p));
  return final;
}
}
