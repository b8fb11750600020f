// The configuration of the in-situ adaptor: the same keys, defaults and rules as the Catalyst
// script's (Python/catalyst/raf_catalyst_support.py), checked completely at initialize.
#include "rafInsituInternal.h"

#include "rafEncodings.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

extern char** environ;

namespace raf
{
namespace insitu
{
namespace
{
const char* const EnvConfig = "RAF_CATALYST_CONFIG";
const char* const EnvPrefix = "RAF_CATALYST_";

const std::vector<std::string>& knownKeys()
{
  static const std::vector<std::string> keys = { "mode", "script", "channel", "array",
    "component", "bins", "size", "range", "cameras", "views", "azimuth", "elevation", "zoom",
    "parallel", "opacity", "sample_distance", "unit_distance", "channels", "encoding",
    "encoding_params", "output", "overwrite", "frequency", "start", "threads", "compositing",
    "boundary_exchange", "separate_phases", "report", "pieces_as_given", "sampling_dimensions" };
  return keys;
}

const std::vector<std::string> Encodings = { "float32", "png16", "png8", "gmm", "gmm-fixed", "kde",
  "png16-log" };

std::string shortText(const Json& v)
{
  std::string s = v.dump();
  if (s.size() > 80)
  {
    s = s.substr(0, 77) + "...";
  }
  return s;
}

bool isInt(const Json& v)
{
  return v.is_number_integer();
}

bool isNumber(const Json& v)
{
  return v.is_number() && std::isfinite(v.get<double>());
}

bool fileExists(const std::string& p)
{
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool dirExists(const std::string& p)
{
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool exists(const std::string& p)
{
  struct stat st;
  return ::lstat(p.c_str(), &st) == 0;
}

std::string absolute(const std::string& p)
{
  if (!p.empty() && p[0] == '/')
  {
    return p;
  }
  char buf[4096];
  if (!::getcwd(buf, sizeof(buf)))
  {
    return p;
  }
  std::string cwd(buf);
  std::string rel = p;
  while (rel.rfind("./", 0) == 0)
  {
    rel = rel.substr(2);
  }
  return cwd + "/" + rel;
}

std::string dirName(const std::string& p)
{
  const auto i = p.find_last_of('/');
  if (i == std::string::npos)
  {
    return ".";
  }
  return i == 0 ? "/" : p.substr(0, i);
}

std::string readFile(const std::string& path, const std::string& what)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    fail(RAF_INSITU_ERROR_CONFIG,
      what + ": cannot read the configuration file: " + std::strerror(errno));
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Json parse(const std::string& text, const std::string& where)
{
  try
  {
    return Json::parse(text);
  }
  catch (const std::exception& e)
  {
    fail(RAF_INSITU_ERROR_CONFIG, where + ": not valid JSON: " + e.what());
  }
}

[[noreturn]] void bad(const std::string& where, const std::string& key, const std::string& wanted,
  const Json& got)
{
  fail(RAF_INSITU_ERROR_CONFIG,
    where + ": '" + key + "' must be " + wanted + ", got " + shortText(got));
}

CameraSpec checkCamera(const Json& c, const std::string& where)
{
  if (!c.is_object())
  {
    fail(RAF_INSITU_ERROR_CONFIG, where + ": a camera must be a JSON object, got " + shortText(c));
  }
  CameraSpec cam;
  Vec3* fields[3] = { &cam.position, &cam.focalPoint, &cam.viewUp };
  const char* names[3] = { "position", "focal_point", "view_up" };
  for (int i = 0; i < 3; ++i)
  {
    const Json v = c.contains(names[i]) ? c[names[i]] : Json();
    if (!v.is_array() || v.size() != 3 || !isNumber(v[0]) || !isNumber(v[1]) || !isNumber(v[2]))
    {
      fail(RAF_INSITU_ERROR_CONFIG, where + ": camera '" + names[i] +
          "' must be 3 finite numbers, got " + shortText(v));
    }
    *fields[i] = Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  }
  for (auto it = c.begin(); it != c.end(); ++it)
  {
    static const std::set<std::string> known = { "position", "focal_point", "view_up",
      "view_angle", "parallel_projection", "parallel_scale" };
    if (!known.count(it.key()))
    {
      fail(RAF_INSITU_ERROR_CONFIG, where + ": unknown camera field '" + it.key() +
          "' (fields: position, focal_point, view_up, view_angle, parallel_projection, "
          "parallel_scale)");
    }
  }
  if (c.contains("view_angle"))
  {
    const Json& a = c["view_angle"];
    if (!isNumber(a) || !(a.get<double>() > 0.0 && a.get<double>() < 180.0))
    {
      fail(RAF_INSITU_ERROR_CONFIG, where +
          ": camera 'view_angle' must lie strictly between 0 and 180 degrees, got " +
          shortText(a));
    }
    cam.viewAngle = a.get<double>();
  }
  if (c.contains("parallel_projection"))
  {
    if (!c["parallel_projection"].is_boolean())
    {
      fail(RAF_INSITU_ERROR_CONFIG, where +
          ": camera 'parallel_projection' must be true or false, got " +
          shortText(c["parallel_projection"]));
    }
    cam.parallelProjection = c["parallel_projection"].get<bool>();
  }
  if (c.contains("parallel_scale"))
  {
    const Json& s = c["parallel_scale"];
    if (!isNumber(s) || !(s.get<double>() > 0.0))
    {
      fail(RAF_INSITU_ERROR_CONFIG, where +
          ": camera 'parallel_scale' must be a positive number, got " + shortText(s));
    }
    cam.parallelScale = s.get<double>();
  }
  const Vec3 d = cam.focalPoint - cam.position;
  if (!(norm(d) > 0))
  {
    fail(RAF_INSITU_ERROR_CONFIG,
      where + ": camera position equals the focal point: the view direction is undefined");
  }
  if (!(norm(cam.viewUp) > 0))
  {
    fail(RAF_INSITU_ERROR_CONFIG, where + ": camera view_up is the zero vector");
  }
  if (!(norm(cross((1.0 / norm(d)) * d, cam.viewUp)) > 1e-9 * norm(cam.viewUp)))
  {
    fail(RAF_INSITU_ERROR_CONFIG, where +
        ": camera view_up is parallel to the view direction (focal_point - position)");
  }
  return cam;
}

/// A flat list of numbers from a ParaView preset, grouped by 4 (x, a, midpoint, sharpness).
std::vector<std::array<double, 4>> presetPoints(const Json& doc, const std::string& where)
{
  std::vector<std::array<double, 4>> nodes;
  if (!doc.contains("Points"))
  {
    return nodes;
  }
  const Json& flat = doc["Points"];
  if (!flat.is_array() || flat.empty())
  {
    fail(RAF_INSITU_ERROR_CONFIG,
      where + ": 'Points' must be a non-empty list of numbers, got " + shortText(flat));
  }
  if (flat.size() % 4)
  {
    fail(RAF_INSITU_ERROR_CONFIG, where + ": 'Points' has " + std::to_string(flat.size()) +
        " numbers, not a multiple of 4 (x, a, midpoint, sharpness per point)");
  }
  for (std::size_t i = 0; i < flat.size(); ++i)
  {
    if (!isNumber(flat[i]))
    {
      fail(RAF_INSITU_ERROR_CONFIG, where + ": 'Points' must hold finite numbers only; element " +
          std::to_string(i) + " is " + shortText(flat[i]));
    }
  }
  for (std::size_t i = 0; i < flat.size(); i += 4)
  {
    std::array<double, 4> n;
    for (int k = 0; k < 4; ++k)
    {
      n[static_cast<std::size_t>(k)] = flat[i + static_cast<std::size_t>(k)].get<double>();
    }
    for (int k = 1; k < 4; ++k)
    {
      if (!(n[static_cast<std::size_t>(k)] >= 0.0 && n[static_cast<std::size_t>(k)] <= 1.0))
      {
        fail(RAF_INSITU_ERROR_CONFIG, where + ": 'Points' point " + std::to_string(i / 4) +
            ": a, midpoint and sharpness must lie in [0, 1]");
      }
    }
    if (!nodes.empty() && n[0] < nodes.back()[0])
    {
      fail(RAF_INSITU_ERROR_CONFIG, where + ": 'Points' must be sorted by x");
    }
    nodes.push_back(n);
  }
  return nodes;
}

void loadOpacityFile(const std::string& path, const std::string& where, Config& c)
{
  const std::string what = where + ": 'opacity' " + path;
  if (!fileExists(path))
  {
    fail(RAF_INSITU_ERROR_CONFIG, what + ": transfer function file does not exist");
  }
  Json doc = parse(readFile(path, what), what);
  if (doc.is_array())
  {
    if (doc.empty())
    {
      fail(RAF_INSITU_ERROR_CONFIG, what + ": the preset list is empty");
    }
    Json first = doc[0];
    doc = first;
  }
  if (!doc.is_object())
  {
    fail(RAF_INSITU_ERROR_CONFIG, what + ": expected a preset object (or a list of them)");
  }
  c.opacity = presetPoints(doc, what);
  if (c.opacity.empty())
  {
    fail(RAF_INSITU_ERROR_CONFIG, what + ": the preset has no opacity 'Points'");
  }
}

void checkEncodingParams(Config& c, const std::string& where)
{
  if (!c.encodingParams.is_null() && !c.encodingParams.is_object())
  {
    bad(where, "encoding_params", "an object", c.encodingParams);
  }
  try
  {
    raf::checkEncodingParams(c.encoding, c.encodingParams, c.bins, where + ": 'encoding_params'");
  }
  catch (const std::exception& e)
  {
    fail(RAF_INSITU_ERROR_CONFIG, e.what());
  }
}

/// The script for mode "catalyst": the configured one, or Python/catalyst/raf_pipeline.py of
/// an installation beside the library, or of the source tree the library was built from.
std::string findScript(const Json& given, const std::string& where, const std::string& libdir)
{
  if (given.is_string())
  {
    const std::string p = absolute(given.get<std::string>());
    if (!fileExists(p))
    {
      fail(RAF_INSITU_ERROR_CONFIG, where + ": 'script' " + p + " does not exist");
    }
    return p;
  }
  std::vector<std::string> candidates;
  if (!libdir.empty())
  {
    candidates.push_back(libdir + "/../share/raf/catalyst/raf_pipeline.py");
  }
#ifdef RAF_INSITU_SOURCE_SCRIPT
  candidates.push_back(RAF_INSITU_SOURCE_SCRIPT);
#endif
  for (const auto& p : candidates)
  {
    if (fileExists(p))
    {
      return p;
    }
  }
  std::string list;
  for (const auto& p : candidates)
  {
    list += (list.empty() ? "" : ", ") + p;
  }
  fail(RAF_INSITU_ERROR_CONFIG, where +
      ": mode 'catalyst' needs the pipeline script raf_pipeline.py; none found at " + list +
      "; set 'script'");
}
}


std::string libraryDirectory();

Config readConfig(const std::string& specIn)
{
  std::string spec = specIn;
  std::string where = "configuration";
  if (spec.empty())
  {
    const char* env = std::getenv(EnvConfig);
    spec = env ? env : "";
    where = std::string("$") + EnvConfig;
  }
  std::size_t first = spec.find_first_not_of(" \t\r\n");
  Json doc = Json::object();
  if (first != std::string::npos)
  {
    if (spec[first] == '{')
    {
      doc = parse(spec, where == "configuration" ? "configuration text" : where);
    }
    else
    {
      where = spec;
      doc = parse(readFile(spec, spec), spec);
    }
  }
  else
  {
    where = "defaults";
  }
  if (!doc.is_object())
  {
    fail(RAF_INSITU_ERROR_CONFIG, where + ": the configuration must be a JSON object, got " +
        shortText(doc));
  }
  for (char** e = environ; e && *e; ++e)
  {
    const std::string kv = *e;
    if (kv.rfind(EnvPrefix, 0) != 0)
    {
      continue;
    }
    const auto eq = kv.find('=');
    const std::string name = kv.substr(0, eq);
    if (eq == std::string::npos || name == EnvConfig)
    {
      continue;
    }
    std::string key = name.substr(std::strlen(EnvPrefix));
    for (auto& ch : key)
    {
      ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    }
    const std::string value = kv.substr(eq + 1);
    try
    {
      doc[key] = Json::parse(value);
    }
    catch (const std::exception&)
    {
      doc[key] = value;
    }
    where += " + $" + name;
  }

  Config c;
  c.where = where;
  std::vector<std::string> unknown;
  for (auto it = doc.begin(); it != doc.end(); ++it)
  {
    bool ok = false;
    for (const auto& k : knownKeys())
    {
      ok = ok || k == it.key();
    }
    if (!ok)
    {
      unknown.push_back("'" + it.key() + "'");
    }
  }
  if (!unknown.empty())
  {
    std::string u, k;
    for (const auto& s : unknown)
    {
      u += (u.empty() ? "" : ", ") + s;
    }
    std::vector<std::string> sorted = knownKeys();
    std::sort(sorted.begin(), sorted.end());
    for (const auto& s : sorted)
    {
      k += (k.empty() ? "" : ", ") + s;
    }
    fail(RAF_INSITU_ERROR_CONFIG, where + ": unknown key(s) " + u + "; known keys: " + k);
  }
  auto get = [&](const char* key) -> Json { return doc.contains(key) ? doc[key] : Json(); };
  auto has = [&](const char* key) { return doc.contains(key) && !doc[key].is_null(); };

  if (has("mode"))
  {
    const Json m = get("mode");
    if (!m.is_string() || (m != "catalyst" && m != "native"))
    {
      bad(where, "mode", "'catalyst' or 'native'", m);
    }
    c.mode = m.get<std::string>();
  }
  if (has("channel"))
  {
    const Json v = get("channel");
    if (!v.is_string() || v.get<std::string>().empty())
    {
      bad(where, "channel", "a non-empty string", v);
    }
    c.channel = v.get<std::string>();
  }
  if (has("array"))
  {
    const Json v = get("array");
    if (!v.is_string() || v.get<std::string>().empty())
    {
      bad(where, "array", "a point array name (or null for the first array)", v);
    }
    c.array = v.get<std::string>();
  }
  if (has("component"))
  {
    const Json v = get("component");
    if (v == "magnitude")
    {
      c.component = -1;
    }
    else if (isInt(v) && v.get<long long>() >= 0 && v.get<long long>() < 1000000)
    {
      c.component = v.get<int>();
    }
    else
    {
      bad(where, "component", "an integer >= 0 or 'magnitude'", v);
    }
  }
  if (has("bins"))
  {
    const Json v = get("bins");
    if (!isInt(v) || v.get<long long>() < 1 || v.get<long long>() > 256)
    {
      bad(where, "bins", "an integer in 1..256", v);
    }
    c.bins = v.get<int>();
  }
  if (has("size"))
  {
    const Json v = get("size");
    if (!v.is_array() || v.size() != 2 || !isInt(v[0]) || !isInt(v[1]) || v[0].get<long long>() < 1 ||
      v[1].get<long long>() < 1 || v[0].get<long long>() > 16384 || v[1].get<long long>() > 16384)
    {
      bad(where, "size", "[W, H], each 1..16384 pixels", v);
    }
    c.width = v[0].get<int>();
    c.height = v[1].get<int>();
  }
  if (has("channels"))
  {
    Json v = get("channels");
    std::vector<std::string> names;
    if (v.is_string())
    {
      std::stringstream ss(v.get<std::string>());
      std::string item;
      while (std::getline(ss, item, ','))
      {
        const auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
        if (b != std::string::npos)
        {
          names.push_back(item.substr(b, e - b + 1));
        }
      }
    }
    else if (v.is_array())
    {
      for (const auto& s : v)
      {
        if (!s.is_string())
        {
          bad(where, "channels", "a list of 'depth_moment', 'optical_depth'", v);
        }
        names.push_back(s.get<std::string>());
      }
    }
    else
    {
      bad(where, "channels", "a list of 'depth_moment', 'optical_depth'", v);
    }
    for (const auto& s : names)
    {
      if (s == "depth" || s == "depth_moment")
      {
        c.depthMoment = true;
      }
      else if (s == "tau" || s == "optical_depth")
      {
        c.opticalDepth = true;
      }
      else
      {
        fail(RAF_INSITU_ERROR_CONFIG, where + ": 'channels': unknown channel '" + s +
            "' (use depth_moment, optical_depth)");
      }
    }
  }
  {
    const double perPixel =
      4.0 * (c.bins * (1 + (c.depthMoment ? 1 : 0) + (c.opticalDepth ? 1 : 0)) + 1);
    const double need = perPixel * c.width * c.height;
    if (need > 8.0 * 1024 * 1024 * 1024)
    {
      std::ostringstream m;
      m << where << ": 'size' " << c.width << " x " << c.height << " with " << c.bins
        << " bins would need " << need / (1024.0 * 1024 * 1024)
        << " GiB of output; the limit is 8 GiB";
      fail(RAF_INSITU_ERROR_CONFIG, m.str());
    }
  }
  if (has("range"))
  {
    const Json v = get("range");
    if (!v.is_array() || v.size() != 2 || !isNumber(v[0]) || !isNumber(v[1]) ||
      !(v[0].get<double>() < v[1].get<double>()))
    {
      bad(where, "range", "[s0, s1] with finite s0 < s1 (or null for automatic)", v);
    }
    c.customRange = true;
    c.range[0] = v[0].get<double>();
    c.range[1] = v[1].get<double>();
  }
  double azimuth = 0.0;
  for (const char* key : { "azimuth", "elevation" })
  {
    if (has(key))
    {
      if (!isNumber(get(key)))
      {
        bad(where, key, "a finite number (degrees)", get(key));
      }
      (std::string(key) == "azimuth" ? azimuth : c.elevation) = get(key).get<double>();
    }
  }
  if (has("zoom"))
  {
    if (!isNumber(get("zoom")) || !(get("zoom").get<double>() > 0))
    {
      bad(where, "zoom", "a number > 0", get("zoom"));
    }
    c.zoom = get("zoom").get<double>();
  }
  if (has("parallel"))
  {
    if (!get("parallel").is_boolean())
    {
      bad(where, "parallel", "true or false", get("parallel"));
    }
    c.parallel = get("parallel").get<bool>();
  }
  int views = 1;
  if (has("views"))
  {
    const Json v = get("views");
    if (!isInt(v) || v.get<long long>() < 1 || v.get<long long>() > 100000)
    {
      bad(where, "views", "an integer >= 1", v);
    }
    views = v.get<int>();
  }
  if (has("cameras"))
  {
    Json cams = get("cameras");
    if (cams.is_object())
    {
      cams = Json::array({ cams });
    }
    if (!cams.is_array() || cams.empty())
    {
      bad(where, "cameras", "a non-empty list of camera objects", get("cameras"));
    }
    if (views != 1)
    {
      fail(RAF_INSITU_ERROR_CONFIG,
        where + ": 'views' cannot be combined with 'cameras': list one camera per view");
    }
    for (std::size_t i = 0; i < cams.size(); ++i)
    {
      View v;
      v.explicitCamera = true;
      v.camera = checkCamera(cams[i], where + ": 'cameras'[" + std::to_string(i) + "]");
      c.views.push_back(v);
    }
  }
  else
  {
    for (int v = 0; v < views; ++v)
    {
      View view;
      view.azimuth = azimuth + 360.0 * v / views;
      c.views.push_back(view);
    }
  }
  if (has("opacity"))
  {
    const Json op = get("opacity");
    if (op.is_string())
    {
      loadOpacityFile(op.get<std::string>(), where, c);
    }
    else if (op.is_array() && !op.empty())
    {
      for (std::size_t i = 0; i < op.size(); ++i)
      {
        const Json& p = op[i];
        if (!p.is_array() || p.size() != 2 || !isNumber(p[0]) || !isNumber(p[1]) ||
          !(p[1].get<double>() >= 0 && p[1].get<double>() <= 1))
        {
          fail(RAF_INSITU_ERROR_CONFIG, where + ": 'opacity'[" + std::to_string(i) +
              "] must be [v, a] with 0 <= a <= 1, got " + shortText(p));
        }
        if (!c.opacity.empty() && p[0].get<double>() < c.opacity.back()[0])
        {
          fail(RAF_INSITU_ERROR_CONFIG, where + ": 'opacity' points must be sorted by v");
        }
        c.opacity.push_back({ p[0].get<double>(), p[1].get<double>(), 0.5, 0.0 });
      }
    }
    else
    {
      bad(where, "opacity", "a ParaView preset file or a list of [v, a] points", op);
    }
    for (std::size_t i = 0; i + 1 < c.opacity.size(); ++i)
    {
      c.opacityNeedsResampling =
        c.opacityNeedsResampling || c.opacity[i][2] != 0.5 || c.opacity[i][3] != 0.0;
    }
  }
  if (has("sample_distance"))
  {
    const Json v = get("sample_distance");
    if (!isNumber(v) || v.get<double>() < 0)
    {
      bad(where, "sample_distance", "a number >= 0 (0: half the smallest spacing)", v);
    }
    c.sampleDistance = v.get<double>();
  }
  if (has("unit_distance"))
  {
    const Json v = get("unit_distance");
    if (!isNumber(v) || !(v.get<double>() > 0))
    {
      bad(where, "unit_distance", "a number > 0", v);
    }
    c.unitDistance = v.get<double>();
  }
  if (has("encoding"))
  {
    const Json v = get("encoding");
    bool ok = false;
    for (const auto& e : Encodings)
    {
      ok = ok || (v.is_string() && v.get<std::string>() == e);
    }
    if (!ok)
    {
      bad(where, "encoding", "one of float32, png16, png8, gmm, gmm-fixed, kde, png16-log", v);
    }
    c.encoding = v.get<std::string>();
  }
  if (has("encoding_params"))
  {
    c.encodingParams = get("encoding_params");
  }
  checkEncodingParams(c, where);
  {
    const Json v = has("output") ? get("output") : Json("insitu.raf");
    if (!v.is_string() || v.get<std::string>().empty())
    {
      bad(where, "output", "the path of the store directory", v);
    }
    c.output = absolute(v.get<std::string>());
    while (c.output.size() > 1 && c.output.back() == '/')
    {
      c.output.pop_back();
    }
    const std::string parent = dirName(c.output);
    if (!dirExists(parent))
    {
      fail(RAF_INSITU_ERROR_CONFIG, where + ": 'output' " + v.get<std::string>() +
          ": directory " + parent + " does not exist");
    }
    if (::access(parent.c_str(), W_OK) != 0)
    {
      fail(RAF_INSITU_ERROR_CONFIG, where + ": 'output' " + v.get<std::string>() +
          ": directory " + parent + " is not writable");
    }
    if (exists(c.output) && !fileExists(c.output + "/raf.json"))
    {
      fail(RAF_INSITU_ERROR_CONFIG,
        where + ": 'output' " + c.output + " exists and is not a RAF store");
    }
  }
  for (const char* key : { "overwrite", "separate_phases", "report", "pieces_as_given" })
  {
    if (has(key))
    {
      if (!get(key).is_boolean())
      {
        bad(where, key, "true or false", get(key));
      }
      const bool b = get(key).get<bool>();
      const std::string k = key;
      (k == "overwrite"       ? c.overwrite
          : k == "report"        ? c.report
          : k == "pieces_as_given" ? c.piecesAsGiven
                                 : c.separatePhases) = b;
    }
  }
  if (has("sampling_dimensions"))
  {
    // Catalyst path only (the native path's block is already image data).
    const Json v = get("sampling_dimensions");
    bool ok = v.is_array() && v.size() == 3;
    for (std::size_t i = 0; ok && i < 3; ++i)
    {
      ok = v[i].is_number_integer() && v[i].get<long long>() >= 0 && v[i].get<long long>() <= 4096;
    }
    if (!ok)
    {
      bad(where, "sampling_dimensions", "[nx, ny, nz], each 0..4096 (0: automatic)", v);
    }
  }
  if (has("frequency"))
  {
    const Json v = get("frequency");
    if (!isInt(v) || v.get<long long>() < 1)
    {
      bad(where, "frequency", "an integer >= 1", v);
    }
    c.frequency = v.get<std::int64_t>();
  }
  if (has("start"))
  {
    const Json v = get("start");
    if (!isInt(v) || v.get<long long>() < 0)
    {
      bad(where, "start", "an integer >= 0", v);
    }
    c.start = v.get<std::int64_t>();
  }
  if (has("threads"))
  {
    const Json v = get("threads");
    if (!isInt(v) || v.get<long long>() < 0 || v.get<long long>() > 4096)
    {
      bad(where, "threads", "an integer >= 0 (0: all cores)", v);
    }
    c.threads = v.get<int>();
  }
  if (has("compositing"))
  {
    const Json v = get("compositing");
    if (v == "2-3 swap")
    {
      c.strategy = CompositeStrategy::TwoThreeSwap;
    }
    else if (v == "direct send")
    {
      c.strategy = CompositeStrategy::DirectSend;
    }
    else if (v == "gather")
    {
      c.strategy = CompositeStrategy::Gather;
    }
    else
    {
      bad(where, "compositing", "one of 2-3 swap, direct send, gather", v);
    }
  }
  if (has("boundary_exchange"))
  {
    const Json v = get("boundary_exchange");
    if (v == "automatic")
    {
      c.exchange = BoundaryExchangeMode::Automatic;
    }
    else if (v == "off")
    {
      c.exchange = BoundaryExchangeMode::Off;
    }
    else if (v == "on")
    {
      c.exchange = BoundaryExchangeMode::On;
    }
    else
    {
      bad(where, "boundary_exchange", "one of automatic, off, on", v);
    }
  }
  if (has("script") && !get("script").is_string())
  {
    bad(where, "script", "a path", get("script"));
  }
  if (c.mode == "catalyst")
  {
    c.script = findScript(get("script"), where, libraryDirectory());
  }
  else if (c.opacityNeedsResampling)
  {
    fail(RAF_INSITU_ERROR_CONFIG, where +
        ": 'opacity': the preset has points with midpoint != 0.5 or sharpness != 0, which only "
        "ParaView evaluates (mode 'catalyst'); the native path needs a piecewise-linear "
        "function (midpoint 0.5, sharpness 0)");
  }
  c.doc = doc;
  return c;
}
}
}
