#include "rafStoreReader.h"

#include "rafStoreError.h"
#include "rafStoreFiles.h"
#include "rafStoreLayout.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <set>
#include <system_error>

namespace fs = std::filesystem;

namespace raf
{
namespace
{
bool isFile(const fs::path& p)
{
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool isDirectory(const fs::path& p)
{
  std::error_code ec;
  return fs::is_directory(p, ec);
}

/// Opens float32 record arrays[name] of a ground truth (float32 in every entry version).
std::shared_ptr<const ArrayPayload> groundTruthArray(const fs::path& directory, const Json& arrays,
  const std::string& name, const std::vector<std::int64_t>& shape, const std::string& where)
{
  const auto it = arrays.find(name);
  if (it == arrays.end() || !it->is_object())
  {
    storeFail(where + ": 'arrays." + name + "' must be an object with file, dtype and shape, got " +
      (it == arrays.end() ? std::string("nothing") : shortJson(*it)));
  }
  layout::requireKeys(*it, { "file", "dtype", "shape" }, where + ": arrays." + name);
  Json record = *it;
  if (record.contains("encoding"))
  {
    if (!record["encoding"].is_string() || record["encoding"].get<std::string>() != "float32")
    {
      storeFail(where + ": arrays." + name + ": ground-truth arrays are float32, got encoding " +
        shortJson(record["encoding"]));
    }
    record.erase("encoding");
  }
  return openArray(directory, record, shape, name, where, 1);
}

template <typename T, std::size_t N>
std::vector<std::array<T, N>> toArrays(const std::vector<std::vector<double>>& points)
{
  std::vector<std::array<T, N>> out;
  for (const auto& p : points)
  {
    std::array<T, N> a{};
    std::copy(p.begin(), p.end(), a.begin());
    out.push_back(a);
  }
  return out;
}
}

StoreEntry::StoreEntry(const std::string& directory)
  : Directory(directory)
{
  const fs::path dir(directory);
  const std::string metaPath = (dir / layout::MetaFile).string();
  this->Where = metaPath;
  this->Meta = readJsonObject(metaPath);
  const Json& meta = this->Meta;
  this->Version = layout::checkFormat(meta, layout::EntryFormat, this->Where,
    { layout::FormatVersion, layout::EncodedVersion });
  layout::requireKeys(meta,
    { "time_step", "time", "view", "size", "bins", "range", "row_order", "encoding", "arrays" },
    this->Where);
  this->TimeStep = static_cast<int>(layout::checkInt(meta["time_step"], "time_step", this->Where));
  this->View = static_cast<int>(layout::checkInt(meta["view"], "view", this->Where));
  if (!isJsonNumber(meta["time"]))
  {
    storeFail(this->Where + ": 'time' must be a finite number, got " + shortJson(meta["time"]));
  }
  this->Time = meta["time"].get<double>();
  this->Where = metaPath + " (entry time step " + std::to_string(this->TimeStep) + ", view " +
    std::to_string(this->View) + ")";
  const std::string& where = this->Where;
  if (!meta["row_order"].is_string() || meta["row_order"].get<std::string>() != layout::RowOrder)
  {
    storeFail(where + ": 'row_order' must be \"top_to_bottom\", got " + shortJson(meta["row_order"]));
  }
  const Json& encoding = meta["encoding"];
  if (!encoding.is_string() || !isKnownEncoding(encoding.get<std::string>()))
  {
    std::string known;
    for (const auto& n : encodingNames())
    {
      known += (known.empty() ? "" : ", ") + n;
    }
    storeFail(where + ": unknown encoding " + shortJson(encoding) + "; this reader reads " + known);
  }
  this->Encoding = encoding.get<std::string>();
  if (encodingVersion(this->Encoding) > this->Version)
  {
    storeFail(where + ": encoding \"" + this->Encoding + "\" needs format_version " +
      std::to_string(encodingVersion(this->Encoding)) + ", the entry says " +
      std::to_string(this->Version));
  }
  this->EncodingParams = meta.contains("encoding_params") ? meta["encoding_params"] : Json::object();
  if (!this->EncodingParams.is_object())
  {
    storeFail(where + ": 'encoding_params' must be an object, got " + shortJson(this->EncodingParams));
  }
  const layout::Geometry g = layout::checkGeometry(meta, where);
  this->Width = g.width;
  this->Height = g.height;
  this->Bins = g.bins;
  this->Range = g.range;
  const Json& arrays = meta["arrays"];
  if (!arrays.is_object())
  {
    storeFail(where + ": 'arrays' must be an object, got " + shortJson(arrays));
  }
  this->Channels =
    layout::checkChannels(meta.contains("channels") ? meta["channels"] : Json::array(), where);
  for (const auto& name : layout::payloadsOf(this->Channels))
  {
    if (!arrays.contains(name))
    {
      storeFail(where + ": 'arrays' has no record of '" + name + "'");
    }
    this->Payloads[name] = openArray(dir, arrays[name],
      layout::payloadShape(name, this->Width, this->Height, this->Bins), name, where, this->Version);
  }
  openMoments(this->Payloads, arrays, where);
  if (this->hasArray("optical_depth_moment1"))
  {
    // the view depth the moments are measured from (docs/format.md, "meta.json")
    if (!meta.contains("moment_origin") || !isJsonNumber(meta["moment_origin"]))
    {
      storeFail(where + ": 'moment_origin' must be a finite number (the view depth the moments' "
                        "positions are measured from), got " +
        (meta.contains("moment_origin") ? shortJson(meta["moment_origin"]) : std::string("none")));
    }
    this->MomentOrigin = meta["moment_origin"].get<double>();
  }
  if (meta.contains("ground_truth") && !meta["ground_truth"].is_null())
  {
    const std::string gwhere = where + ": ground_truth";
    const Json& gt = meta["ground_truth"];
    if (!gt.is_object())
    {
      storeFail(gwhere + " must be an object, got " + shortJson(gt));
    }
    layout::requireKeys(gt, { "arrays", "color", "opacity", "background" }, gwhere);
    if (!gt["arrays"].is_object())
    {
      storeFail(gwhere + ": 'arrays' must be an object, got " + shortJson(gt["arrays"]));
    }
    for (const char* name : { "rgb", "transmittance" })
    {
      this->Payloads[std::string("ground_truth_") + name] = groundTruthArray(
        dir, gt["arrays"], name, layout::groundTruthShape(name, this->Width, this->Height), gwhere);
    }
    layout::checkPointList(gt["color"], { "v", "r", "g", "b" }, "color", gwhere);
    layout::checkPointList(gt["opacity"], { "v", "a" }, "opacity", gwhere);
    layout::checkColor(gt["background"], "background", gwhere);
    if (gt.contains("png") && !gt["png"].is_null())
    {
      const std::string rel = layout::plainRelative(gt["png"], "png", gwhere);
      const fs::path png = dir / rel;
      files::fileSize(dir.string(), rel, gwhere);
      this->GroundTruthPngPath = png.string();
    }
    this->HasGroundTruth = true;
  }
  if (meta.contains("depth_layers") && !meta["depth_layers"].is_null())
  {
    this->openLayers(meta["depth_layers"]);
  }
}

void StoreEntry::openLayers(const Json& spec)
{
  // The rules of Python's store._open_layers, so that both readers take the same decision.
  const std::string lwhere = this->Where + ": depth_layers";
  if (!spec.is_object())
  {
    storeFail(lwhere + " must be an object, got " + shortJson(spec));
  }
  layout::requireKeys(spec, { "count", "depth", "boundaries", "arrays" }, lwhere);
  const auto count = static_cast<std::size_t>(
    layout::checkInt(spec["count"], "count", lwhere, 2, options::MaxDepthLayers));
  if (!spec["depth"].is_string() || spec["depth"].get<std::string>() != "view")
  {
    storeFail(lwhere + ": 'depth' must be \"view\", got " + shortJson(spec["depth"]));
  }
  const Json& bounds = spec["boundaries"];
  bool numbers = bounds.is_array() && bounds.size() == count + 1;
  for (std::size_t i = 0; numbers && i < bounds.size(); ++i)
  {
    numbers = isJsonNumber(bounds[i]);
  }
  if (!numbers)
  {
    storeFail(lwhere + ": 'boundaries' must be a list of " + std::to_string(count + 1) +
      " finite numbers (one more than the layers), got " + shortJson(bounds));
  }
  std::vector<double> b;
  for (const Json& v : bounds)
  {
    b.push_back(v.get<double>());
    if (b.size() > 1 && b.back() < b[b.size() - 2])
    {
      storeFail(lwhere + ": 'boundaries' must not decrease, got " + shortJson(bounds));
    }
  }
  const Json& records = spec["arrays"];
  if (!records.is_array() || records.size() != count)
  {
    storeFail(lwhere + ": 'arrays' must be a list of " + std::to_string(count) +
      " objects (one per layer), got " + shortJson(records));
  }
  const std::vector<std::string> names = layout::payloadsOf(this->Channels);
  const fs::path dir(this->Directory);
  std::vector<std::map<std::string, std::shared_ptr<const ArrayPayload>>> layers;
  for (std::size_t l = 0; l < count; ++l)
  {
    const std::string awhere = lwhere + ": arrays[" + std::to_string(l) + "]";
    const Json& arrays = records[l];
    if (!arrays.is_object())
    {
      storeFail(awhere + " must be an object, got " + shortJson(arrays));
    }
    std::string extra;
    for (auto it = arrays.begin(); it != arrays.end(); ++it)
    {
      if (std::find(names.begin(), names.end(), it.key()) == names.end())
      {
        extra += (extra.empty() ? "" : ", ") + it.key();
      }
    }
    if (!extra.empty())
    {
      std::string channels;
      for (const auto& c : this->Channels)
      {
        channels += (channels.empty() ? "" : ", ") + c;
      }
      storeFail(awhere + ": unexpected arrays " + extra + " (the entry's channels are [" +
        channels + "])");
    }
    std::map<std::string, std::shared_ptr<const ArrayPayload>> payloads;
    for (const auto& name : names)
    {
      if (!arrays.contains(name))
      {
        storeFail(awhere + ": has no record of '" + name + "'");
      }
      payloads[name] = openArray(dir, arrays[name],
        layout::payloadShape(name, this->Width, this->Height, this->Bins), name, awhere,
        this->Version);
    }
    openMoments(payloads, arrays, awhere);
    layers.push_back(std::move(payloads));
  }
  this->LayerPayloads = std::move(layers);
  this->LayerBoundaries = std::move(b);
}

EntryMeta StoreEntry::describe() const
{
  return describeEntryMeta(this->Meta);
}

EntryMeta describeEntryMeta(const Json& m)
{
  EntryMeta d;
  if (!m.is_object())
  {
    return d;
  }
  auto valid = [&](auto check) -> bool
  {
    try
    {
      check();
      return true;
    }
    catch (const StoreError&)
    {
      return false;
    }
  };
  auto text = [&](const char* key) -> std::optional<std::string>
  {
    if (m.contains(key) && m[key].is_string())
    {
      return m[key].get<std::string>();
    }
    return std::nullopt;
  };
  if (m.contains("range") && valid([&]() { layout::checkRange(m["range"], "range", ""); }))
  {
    d.range = { { m["range"][0].get<double>(), m["range"][1].get<double>() } };
  }
  d.rangeMode = text("range_mode");
  d.array = text("array");
  d.generator = text("generator");
  if (m.contains("component") && valid([&]() { layout::checkComponent(m["component"], ""); }))
  {
    d.component = m["component"].is_string() ? -1 : m["component"].get<int>();
  }
  if (m.contains("camera") && valid([&]() { layout::checkCamera(m["camera"], ""); }))
  {
    const Json& c = m["camera"];
    StoreCamera cam;
    for (int i = 0; i < 3; ++i)
    {
      cam.position[i] = c["position"][i].get<double>();
      cam.focalPoint[i] = c["focal_point"][i].get<double>();
      cam.viewUp[i] = c["view_up"][i].get<double>();
    }
    cam.viewAngle = c["view_angle"].get<double>();
    cam.parallelProjection = c["parallel_projection"].get<bool>();
    cam.parallelScale = c["parallel_scale"].get<double>();
    d.camera = cam;
  }
  if (m.contains("opacity"))
  {
    try
    {
      d.opacity =
        toArrays<double, 2>(layout::checkPointList(m["opacity"], { "v", "a" }, "opacity", ""));
    }
    catch (const StoreError&)
    {
      d.opacity.clear();
    }
  }
  for (const auto& [key, target] :
    { std::pair<const char*, std::optional<double>*>{ "sample_distance", &d.sampleDistance },
      std::pair<const char*, std::optional<double>*>{ "unit_distance", &d.unitDistance } })
  {
    if (m.contains(key) && isJsonNumber(m[key]) && m[key].get<double>() > 0)
    {
      *target = m[key].get<double>();
    }
  }
  if (m.contains("moment_origin") && isJsonNumber(m["moment_origin"]))
  {
    d.momentOrigin = m["moment_origin"].get<double>();
  }
  if (m.contains("timings") && m["timings"].is_object())
  {
    d.timings = m["timings"];
  }
  if (m.contains("source") && m["source"].is_object())
  {
    d.source = m["source"];
  }
  static const std::set<std::string> described = { "format", "format_version", "time_step", "time",
    "view", "size", "bins", "channels", "row_order", "encoding", "encoding_params", "arrays",
    "ground_truth", "range", "range_mode", "array", "component", "camera", "opacity",
    "sample_distance", "unit_distance", "timings", "source", "generator", "depth_layers",
    "moment_origin" };
  for (auto it = m.begin(); it != m.end(); ++it)
  {
    if (!described.count(it.key()))
    {
      if (d.extra.is_null())
      {
        d.extra = Json::object();
      }
      d.extra[it.key()] = it.value();
    }
  }
  return d;
}

bool StoreEntry::hasArray(const std::string& name) const
{
  return this->Payloads.count(name) > 0;
}

std::vector<std::string> StoreEntry::arrayNames() const
{
  std::vector<std::string> names;
  for (const auto& name : { "attenuation", "transmittance", "depth_moment", "optical_depth",
         "optical_depth_moment1", "optical_depth_moment2", "ground_truth_rgb",
         "ground_truth_transmittance" })
  {
    if (this->hasArray(name))
    {
      names.emplace_back(name);
    }
  }
  return names;
}

const ArrayPayload& StoreEntry::payload(const std::string& name) const
{
  const auto it = this->Payloads.find(name);
  if (it == this->Payloads.end())
  {
    std::string held;
    for (const auto& n : this->arrayNames())
    {
      held += (held.empty() ? "" : ", ") + n;
    }
    storeFail(this->Where + ": the entry holds no array '" + name + "' (it holds " + held + ")");
  }
  return *it->second;
}

std::vector<std::int64_t> StoreEntry::arrayShape(const std::string& name) const
{
  return this->payload(name).shape();
}

std::vector<float> StoreEntry::readArray(const std::string& name) const
{
  const ArrayPayload& p = this->payload(name);
  try
  {
    return p.load();
  }
  catch (const std::bad_alloc&)
  {
    storeFail(this->Where + ": not enough memory to decode '" + name + "' (" +
      layout::shapeText(p.shape()) + " float32 values)");
  }
  catch (const std::length_error&)
  {
    storeFail(this->Where + ": not enough memory to decode '" + name + "' (" +
      layout::shapeText(p.shape()) + " float32 values)");
  }
}

std::uintmax_t StoreEntry::arrayBytes(const std::string& name) const
{
  std::uintmax_t total = 0;
  for (const auto& p : this->payload(name).paths())
  {
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    total += ec ? 0 : size;
  }
  return total;
}

EntryArrays StoreEntry::readArrays() const
{
  EntryArrays a;
  a.width = this->Width;
  a.height = this->Height;
  a.bins = this->Bins;
  for (const auto& name : layout::payloadNames())
  {
    if (this->hasArray(name))
    {
      a.payload(name) = this->readArray(name);
    }
  }
  return a;
}

const ArrayPayload& StoreEntry::layerPayload(int layer, const std::string& name) const
{
  if (layer < 0 || layer >= static_cast<int>(this->LayerPayloads.size()))
  {
    storeFail(this->Where + ": the entry holds no depth layer " + std::to_string(layer) + " (it has " +
      (this->LayerPayloads.empty() ? std::string("no layers")
                                   : std::to_string(this->LayerPayloads.size()) + " layers") + ")");
  }
  const auto& payloads = this->LayerPayloads[static_cast<std::size_t>(layer)];
  const auto it = payloads.find(name);
  if (it == payloads.end())
  {
    storeFail(this->Where + ": depth layer " + std::to_string(layer) + " holds no array '" + name + "'");
  }
  return *it->second;
}

std::vector<float> StoreEntry::readLayerArray(int layer, const std::string& name) const
{
  const ArrayPayload& p = this->layerPayload(layer, name);
  try
  {
    return p.load();
  }
  catch (const std::bad_alloc&)
  {
  }
  catch (const std::length_error&)
  {
  }
  storeFail(this->Where + ": not enough memory to decode '" + name + "' of depth layer " +
    std::to_string(layer) + " (" + layout::shapeText(p.shape()) + " float32 values)");
}

EntryArrays StoreEntry::readLayer(int layer) const
{
  EntryArrays a;
  a.width = this->Width;
  a.height = this->Height;
  a.bins = this->Bins;
  for (const auto& name : layout::payloadNames())
  {
    if (this->hasArray(name))
    {
      a.payload(name) = this->readLayerArray(layer, name);
    }
  }
  return a;
}

std::uintmax_t StoreEntry::layerArrayBytes(int layer, const std::string& name) const
{
  std::uintmax_t total = 0;
  for (const auto& p : this->layerPayload(layer, name).paths())
  {
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    total += ec ? 0 : size;
  }
  return total;
}

GroundTruth StoreEntry::readGroundTruth() const
{
  if (!this->HasGroundTruth)
  {
    storeFail(this->Where + ": the entry has no ground truth");
  }
  const Json& gt = this->Meta["ground_truth"];
  const std::string gwhere = this->Where + ": ground_truth";
  GroundTruth out;
  out.rgb = this->readArray("ground_truth_rgb");
  out.transmittance = this->readArray("ground_truth_transmittance");
  out.color =
    toArrays<double, 4>(layout::checkPointList(gt["color"], { "v", "r", "g", "b" }, "color", gwhere));
  out.opacity =
    toArrays<double, 2>(layout::checkPointList(gt["opacity"], { "v", "a" }, "opacity", gwhere));
  out.background = layout::checkColor(gt["background"], "background", gwhere);
  if (gt.contains("opacity_scale") && gt["opacity_scale"].is_array())
  {
    for (const auto& v : gt["opacity_scale"])
    {
      if (isJsonNumber(v))
      {
        out.opacityScale.push_back(v.get<double>());
      }
    }
  }
  out.png = this->GroundTruthPngPath.empty() ? GroundTruth::Png::None : GroundTruth::Png::Composite;
  return out;
}

Json readStoreIndex(const std::string& directory)
{
  const std::string where = (fs::path(directory) / layout::IndexFile).string();
  Json doc = readJsonObject(where);
  layout::checkFormat(doc, layout::StoreFormat, where, { layout::FormatVersion });
  layout::requireKeys(doc, { "entries" }, where);
  const Json& records = doc["entries"];
  if (!records.is_array())
  {
    storeFail(where + ": 'entries' must be a list, got " + shortJson(records));
  }
  std::set<std::pair<long long, long long>> seen;
  for (std::size_t i = 0; i < records.size(); ++i)
  {
    const std::string rwhere = where + ": entries[" + std::to_string(i) + "]";
    const Json& r = records[i];
    if (!r.is_object())
    {
      storeFail(rwhere + " must be an object, got " + shortJson(r));
    }
    layout::requireKeys(r, { "time_step", "view", "path" }, rwhere);
    const auto key = std::make_pair(layout::checkInt(r["time_step"], "time_step", rwhere),
      layout::checkInt(r["view"], "view", rwhere));
    if (r.contains("time") && !isJsonNumber(r["time"]))
    {
      storeFail(rwhere + ": 'time' must be a finite number, got " + shortJson(r["time"]));
    }
    layout::plainRelative(r["path"], "path", rwhere);
    if (!seen.insert(key).second)
    {
      storeFail(where + ": time step " + std::to_string(key.first) + ", view " +
        std::to_string(key.second) + " is listed twice");
    }
  }
  return doc;
}

bool isStoreDirectory(const std::string& path)
{
  return isDirectory(path) && isFile(fs::path(path) / layout::IndexFile);
}

StoreReader::StoreReader(const std::string& path)
{
  const fs::path p(path);
  fs::path dir;
  if (isFile(p))
  {
    const std::string name = p.filename().string();
    if (name != layout::IndexFile && name != layout::MetaFile)
    {
      storeFail(path + ": not a RAF store or entry (expected a directory, raf.json or meta.json)");
    }
    this->IsStore = name == layout::IndexFile;
    dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  }
  else if (isDirectory(p))
  {
    if (isFile(p / layout::IndexFile))
    {
      this->IsStore = true;
    }
    else if (!isFile(p / layout::MetaFile))
    {
      storeFail(path + ": holds neither raf.json (a store) nor meta.json (an entry)");
    }
    dir = p;
  }
  else
  {
    storeFail(path + ": no such file or directory");
  }
  this->Path = dir.string();
  if (!this->IsStore)
  {
    this->Entries.emplace_back(this->Path);
    return;
  }
  this->Index = readStoreIndex(this->Path);
  const std::string where = (dir / layout::IndexFile).string();
  const Json& records = this->Index["entries"];
  for (std::size_t i = 0; i < records.size(); ++i)
  {
    const Json& r = records[i];
    files::checkDirectory(dir.string(), r["path"].get<std::string>(),
      where + ": entries[" + std::to_string(i) + "]");
    StoreEntry e((dir / r["path"].get<std::string>()).string());
    const long long ts = r["time_step"].get<long long>(), view = r["view"].get<long long>();
    if (e.timeStep() != ts || e.view() != view)
    {
      storeFail(where + ": entries[" + std::to_string(i) + "] lists time step " +
        std::to_string(ts) + ", view " + std::to_string(view) + " but " + e.directory() +
        "/meta.json says time step " + std::to_string(e.timeStep()) + ", view " +
        std::to_string(e.view()));
    }
    this->Entries.push_back(std::move(e));
  }
  std::sort(this->Entries.begin(), this->Entries.end(),
    [](const StoreEntry& a, const StoreEntry& b)
    { return std::make_pair(a.timeStep(), a.view()) < std::make_pair(b.timeStep(), b.view()); });
}

const StoreEntry& StoreReader::entry(int timeStep, int view) const
{
  std::vector<const StoreEntry*> found;
  std::string all, matching;
  for (const auto& e : this->Entries)
  {
    const std::string pair =
      "(" + std::to_string(e.timeStep()) + ", " + std::to_string(e.view()) + ")";
    all += (all.empty() ? "" : ", ") + pair;
    if ((timeStep < 0 || e.timeStep() == timeStep) && (view < 0 || e.view() == view))
    {
      found.push_back(&e);
      matching += (matching.empty() ? "" : ", ") + pair;
    }
  }
  if (found.size() == 1)
  {
    return *found[0];
  }
  const std::string ts = timeStep < 0 ? "any" : std::to_string(timeStep);
  const std::string v = view < 0 ? "any" : std::to_string(view);
  if (found.empty())
  {
    storeFail(this->Path + ": no entry for time step " + ts + ", view " + v +
      "; available (time_step, view): " + (all.empty() ? std::string("none") : all));
  }
  storeFail(this->Path + ": " + std::to_string(found.size()) + " entries match time step " + ts +
    ", view " + v + "; choose one of (time_step, view): " + matching);
}

std::vector<int> StoreReader::timeSteps() const
{
  std::set<int> s;
  for (const auto& e : this->Entries)
  {
    s.insert(e.timeStep());
  }
  return { s.begin(), s.end() };
}

std::vector<int> StoreReader::views() const
{
  std::set<int> s;
  for (const auto& e : this->Entries)
  {
    s.insert(e.view());
  }
  return { s.begin(), s.end() };
}
}
