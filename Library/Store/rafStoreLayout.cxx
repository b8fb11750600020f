#include "rafStoreLayout.h"

#include "rafStoreError.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace raf
{
namespace layout
{
namespace
{
std::string quoted(const std::string& key)
{
  return "'" + key + "'";
}

bool isNumberArray(const Json& value, std::size_t length)
{
  if (!value.is_array() || value.size() != length)
  {
    return false;
  }
  for (const auto& v : value)
  {
    if (!isJsonNumber(v))
    {
      return false;
    }
  }
  return true;
}
}

const std::vector<std::string>& payloadNames()
{
  static const std::vector<std::string> names = { "attenuation", "transmittance", "depth_moment",
    "optical_depth", "optical_depth_moment1", "optical_depth_moment2" };
  return names;
}

const std::vector<std::string>& channelNames()
{
  static const std::vector<std::string> names = { "depth_moment", "optical_depth",
    "optical_depth_moments" };
  return names;
}

std::string channelOf(const std::string& payload)
{
  if (payload == "optical_depth_moment1" || payload == "optical_depth_moment2")
  {
    return "optical_depth_moments";
  }
  return payload == "depth_moment" || payload == "optical_depth" ? payload : std::string();
}

std::vector<std::string> payloadsOf(const std::vector<std::string>& channels)
{
  std::vector<std::string> out;
  for (const auto& name : payloadNames())
  {
    const std::string c = channelOf(name);
    if (c.empty() || std::find(channels.begin(), channels.end(), c) != channels.end())
    {
      out.push_back(name);
    }
  }
  return out;
}

bool allowsPosinf(const std::string& name)
{
  return name == "optical_depth" || name == "optical_depth_moment1" ||
    name == "optical_depth_moment2";
}

std::string float32File(const std::string& name)
{
  return name + ".f32";
}

std::string groundTruthFile(const std::string& name)
{
  return "ground_truth_" + name + ".f32";
}

std::string entryDirName(long long timeStep, long long view)
{
  char buf[64];
  std::snprintf(buf, sizeof buf, "t%06lld_v%03lld", timeStep, view);
  return buf;
}

std::vector<std::int64_t> payloadShape(const std::string& name, int width, int height, int bins)
{
  if (name == "transmittance")
  {
    return { height, width };
  }
  return { height, width, bins };
}

std::vector<std::int64_t> groundTruthShape(const std::string& name, int width, int height)
{
  if (name == "rgb")
  {
    return { height, width, 3 };
  }
  return { height, width };
}

std::size_t shapeSize(const std::vector<std::int64_t>& shape)
{
  std::uint64_t n = 1;
  for (auto d : shape)
  {
    if (d < 0 || (d > 0 && n > MaxValues / static_cast<std::uint64_t>(d)))
    {
      storeFail("array shape " + shapeText(shape) + " holds more than the " +
        std::to_string(MaxValues) + " values a store may hold");
    }
    n *= static_cast<std::uint64_t>(d);
  }
  if (n > MaxValues)
  {
    storeFail("array shape " + shapeText(shape) + " holds more than the " +
      std::to_string(MaxValues) + " values a store may hold");
  }
  return static_cast<std::size_t>(n);
}

std::string shapeText(const std::vector<std::int64_t>& shape)
{
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i)
  {
    out += (i ? ", " : "") + std::to_string(shape[i]);
  }
  return out + "]";
}

int checkFormat(const Json& doc, const std::string& format, const std::string& where,
  std::initializer_list<int> versions)
{
  const auto got = doc.find("format");
  if (got == doc.end() || !got->is_string() || got->get<std::string>() != format)
  {
    storeFail(where + ": 'format' must be \"" + format + "\", got " +
      (got == doc.end() ? std::string("nothing") : shortJson(*got)));
  }
  const auto version = doc.find("format_version");
  if (version == doc.end() || !isJsonInt(*version))
  {
    storeFail(where + ": 'format_version' must be an integer, got " +
      (version == doc.end() ? std::string("nothing") : shortJson(*version)));
  }
  const long long v = version->get<long long>();
  std::string known;
  int newest = 0;
  for (int k : versions)
  {
    if (k == v)
    {
      return k;
    }
    known += (known.empty() ? "" : " and ") + std::to_string(k);
    newest = k > newest ? k : newest;
  }
  storeFail(where + ": format_version " + std::to_string(v) +
    " is not supported; this reader reads version" + (versions.size() > 1 ? "s " : " ") + known +
    (v > newest ? " (a newer writer made it; upgrade the RAF reader)" : ""));
}

void requireKeys(const Json& doc, std::initializer_list<const char*> keys, const std::string& where)
{
  std::string missing;
  int count = 0;
  for (const char* k : keys)
  {
    if (!doc.is_object() || !doc.contains(k))
    {
      missing += (missing.empty() ? "" : ", ") + quoted(k);
      ++count;
    }
  }
  if (count)
  {
    storeFail(where + ": missing required key" + (count > 1 ? "s " : " ") + missing);
  }
}

long long checkInt(const Json& value, const std::string& key, const std::string& where,
  long long minimum, long long maximum)
{
  bool ok = isJsonInt(value);
  long long v = 0;
  if (ok)
  {
    if (value.is_number_unsigned() &&
      value.get<unsigned long long>() >
        static_cast<unsigned long long>(std::numeric_limits<long long>::max()))
    {
      ok = false;
    }
    else
    {
      v = value.get<long long>();
      ok = v >= minimum && v <= maximum;
    }
  }
  if (!ok)
  {
    const std::string bound = maximum == IntMax
      ? ">= " + std::to_string(minimum)
      : "in " + std::to_string(minimum) + ".." + std::to_string(maximum);
    storeFail(
      where + ": " + quoted(key) + " must be an integer " + bound + ", got " + shortJson(value));
  }
  return v;
}

std::array<double, 2> checkRange(const Json& value, const std::string& key, const std::string& where)
{
  if (!isNumberArray(value, 2) || !(value[0].get<double>() < value[1].get<double>()))
  {
    storeFail(where + ": " + quoted(key) + " must be [s0, s1] with finite s0 < s1, got " +
      shortJson(value));
  }
  return { { value[0].get<double>(), value[1].get<double>() } };
}

Geometry checkGeometry(const Json& meta, const std::string& where)
{
  Geometry g;
  const Json size = meta.contains("size") ? meta["size"] : Json();
  bool ok = size.is_array() && size.size() == 2;
  for (std::size_t i = 0; ok && i < 2; ++i)
  {
    ok = isJsonInt(size[i]) && !(size[i].is_number_unsigned() &&
      size[i].get<unsigned long long>() > static_cast<unsigned long long>(MaxSide)) &&
      size[i].get<long long>() > 0 && size[i].get<long long>() <= MaxSide;
  }
  if (!ok)
  {
    storeFail(where + ": 'size' must be [W, H] with integers in 1.." + std::to_string(MaxSide) +
      ", got " + shortJson(size));
  }
  g.width = size[0].get<int>();
  g.height = size[1].get<int>();
  g.bins = static_cast<int>(
    checkInt(meta.contains("bins") ? meta["bins"] : Json(), "bins", where, 1, MaxBins));
  const std::uint64_t values = static_cast<std::uint64_t>(g.width) *
    static_cast<std::uint64_t>(g.height) * static_cast<std::uint64_t>(g.bins);
  if (values > MaxValues)
  {
    storeFail(where + ": 'size' " + std::to_string(g.width) + "x" + std::to_string(g.height) +
      " with " + std::to_string(g.bins) + " bins makes " + std::to_string(values) +
      " values per array, more than the " + std::to_string(MaxValues) + " a store may hold");
  }
  g.range = checkRange(meta.contains("range") ? meta["range"] : Json(), "range", where);
  return g;
}

std::vector<std::vector<double>> checkPointList(const Json& points,
  const std::vector<std::string>& labels, const std::string& key, const std::string& where)
{
  std::string form = "[";
  std::string rest;
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    form += (i ? ", " : "") + labels[i];
    if (i)
    {
      rest += (i > 1 ? ", " : "") + labels[i];
    }
  }
  form += "]";
  if (!points.is_array())
  {
    storeFail(where + ": " + quoted(key) + " must be a list of " + form + " points, got " +
      shortJson(points));
  }
  std::vector<std::vector<double>> out;
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const Json& p = points[i];
    if (!isNumberArray(p, labels.size()))
    {
      storeFail(where + ": " + quoted(key) + " point " + std::to_string(i) + " must be " + form +
        " of finite numbers, got " + shortJson(p));
    }
    std::vector<double> values;
    for (const auto& v : p)
    {
      values.push_back(v.get<double>());
    }
    for (std::size_t c = 1; c < values.size(); ++c)
    {
      if (!(values[c] >= 0.0 && values[c] <= 1.0))
      {
        storeFail(where + ": " + quoted(key) + " point " + std::to_string(i) + ": " + rest +
          " must lie in [0, 1], got " + shortJson(p));
      }
    }
    if (i && values[0] < out.back()[0])
    {
      storeFail(where + ": " + quoted(key) + " is not sorted by " + labels[0] + ": point " +
        std::to_string(i) + " has " + shortJson(p[0]) + " after " + shortJson(points[i - 1][0]));
    }
    out.push_back(values);
  }
  return out;
}

std::array<double, 3> checkColor(const Json& value, const std::string& key, const std::string& where)
{
  bool ok = isNumberArray(value, 3);
  for (std::size_t i = 0; ok && i < 3; ++i)
  {
    const double v = value[i].get<double>();
    ok = v >= 0.0 && v <= 1.0;
  }
  if (!ok)
  {
    storeFail(where + ": " + quoted(key) + " must be [r, g, b] with values in [0, 1], got " +
      shortJson(value));
  }
  return { { value[0].get<double>(), value[1].get<double>(), value[2].get<double>() } };
}

std::vector<std::string> checkChannels(const Json& value, const std::string& where)
{
  std::vector<std::string> out;
  std::set<std::string> seen;
  bool ok = value.is_array();
  for (std::size_t i = 0; ok && i < value.size(); ++i)
  {
    ok = value[i].is_string();
    if (ok)
    {
      const auto name = value[i].get<std::string>();
      const auto& known = channelNames();
      ok = std::find(known.begin(), known.end(), name) != known.end() && seen.insert(name).second;
      out.push_back(name);
    }
  }
  if (!ok)
  {
    storeFail(where + ": 'channels' must be a list of distinct names among depth_moment, "
                      "optical_depth, optical_depth_moments, got " +
      shortJson(value));
  }
  if (seen.count("optical_depth_moments") && !seen.count("optical_depth"))
  {
    storeFail(where + ": 'channels' lists optical_depth_moments without optical_depth (the "
                      "moments are of the optical depth), got " +
      shortJson(value));
  }
  return out;
}

std::vector<double> checkVector(
  const Json& value, const std::string& key, const std::string& where, std::size_t length)
{
  if (!isNumberArray(value, length))
  {
    storeFail(where + ": " + quoted(key) + " must be " + std::to_string(length) +
      " finite numbers, got " + shortJson(value));
  }
  std::vector<double> out;
  for (const auto& v : value)
  {
    out.push_back(v.get<double>());
  }
  return out;
}

double checkPositive(const Json& value, const std::string& key, const std::string& where)
{
  if (!isJsonNumber(value) || !(value.get<double>() > 0.0))
  {
    storeFail(where + ": " + quoted(key) + " must be a finite number > 0, got " + shortJson(value));
  }
  return value.get<double>();
}

void checkCamera(const Json& camera, const std::string& where)
{
  if (!camera.is_object())
  {
    storeFail(where + ": 'camera' must be an object, got " + shortJson(camera));
  }
  requireKeys(camera,
    { "position", "focal_point", "view_up", "view_angle", "parallel_projection", "parallel_scale" },
    where + ": camera");
  for (const char* name : { "position", "focal_point", "view_up" })
  {
    checkVector(camera[name], std::string("camera.") + name, where);
  }
  const Json& parallel = camera["parallel_projection"];
  if (!parallel.is_boolean())
  {
    storeFail(where + ": 'camera.parallel_projection' must be true or false, got " +
      shortJson(parallel));
  }
  // Only the field the projection uses is constrained, as VTK keeps both whatever the projection.
  const Json& angle = camera["view_angle"];
  const Json& scale = camera["parallel_scale"];
  const bool isParallel = parallel.get<bool>();
  if (!isJsonNumber(angle) ||
    (!isParallel && !(angle.get<double>() > 0.0 && angle.get<double>() < 180.0)))
  {
    storeFail(where + ": 'camera.view_angle' must be a number of degrees in (0, 180), got " +
      shortJson(angle));
  }
  if (isParallel)
  {
    checkPositive(scale, "camera.parallel_scale", where);
  }
  else if (!isJsonNumber(scale))
  {
    storeFail(
      where + ": 'camera.parallel_scale' must be a finite number, got " + shortJson(scale));
  }
}

void checkComponent(const Json& value, const std::string& where)
{
  const bool magnitude = value.is_string() && value.get<std::string>() == "magnitude";
  const bool index = isJsonInt(value) && value.get<long long>() >= 0;
  if (!magnitude && !index)
  {
    storeFail(where + ": 'component' must be an integer >= 0 or \"magnitude\", got " +
      shortJson(value));
  }
}

std::string plainRelative(const Json& value, const std::string& key, const std::string& where)
{
  if (!value.is_string() || value.get<std::string>().empty())
  {
    storeFail(where + ": " + quoted(key) + " must be a non-empty string, got " + shortJson(value));
  }
  const std::string path = value.get<std::string>();
  bool ok = path.find('\\') == std::string::npos && path.find('\0') == std::string::npos;
  std::size_t start = 0;
  while (ok && start <= path.size())
  {
    const auto end = std::min(path.find('/', start), path.size());
    const std::string part = path.substr(start, end - start);
    ok = !part.empty() && part != "." && part != "..";
    start = end + 1;
  }
  if (!ok)
  {
    storeFail(where + ": " + quoted(key) + " must be a relative path inside the directory, got " +
      shortJson(value));
  }
  return path;
}
}
}
