// The configuration of the in-situ adaptor: the keys of the options table
// (Python/raf/options.json, checked by rafInsituKeys.cxx with the same rules and messages as
// the Catalyst script's Python/catalyst/raf_catalyst_support.py), checked completely at
// initialize.
#include "rafInsituInternal.h"

#include "rafEncodings.h"
#include "rafInsituKeys.h"
#include "rafOptions.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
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

std::string shortText(const Json& v)
{
  std::string s = v.dump();
  if (s.size() > 80)
  {
    s = s.substr(0, 77) + "...";
  }
  return s;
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
    // the installation's script folder, relative to the library's (or absolute, when the
    // installation's folders were given absolute)
    const std::string scripts = RAF_INSITU_SCRIPT_FROM_LIBDIR;
    candidates.push_back(
      (scripts.front() == '/' ? scripts : libdir + "/" + scripts) + "/raf_pipeline.py");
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
    const auto& known = configKeys();
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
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
    std::vector<std::string> sorted = configKeys();
    std::sort(sorted.begin(), sorted.end());
    for (const auto& s : sorted)
    {
      k += (k.empty() ? "" : ", ") + s;
    }
    fail(RAF_INSITU_ERROR_CONFIG, where + ": unknown key(s) " + u + "; known keys: " + k);
  }

  // Every key of the table: type, range, allowed values and default checked by checkKey (one
  // message naming the key and the file), then stored. What is special about a key, or about
  // keys together, follows the loop.
  std::map<std::string, Json> v;
  for (const auto& key : configKeys())
  {
    v[key] = checkKey(key, doc.contains(key) ? doc[key] : Json(), where);
  }
  auto text = [&](const char* key) { return v[key].is_null() ? std::string() : v[key].get<std::string>(); };
  c.mode = text("mode");
  c.channel = text("channel");
  c.array = text("array");
  c.component = v["component"] == "magnitude" ? -1
    : static_cast<int>(std::min<long long>(v["component"].get<long long>(), 1 << 30));
  c.bins = v["bins"].get<int>();
  c.depthLayers = v["depth_layers"].get<int>();
  c.width = v["size"][0].get<int>();
  c.height = v["size"][1].get<int>();
  for (const auto& name : v["channels"])
  {
    if (name == "optical_depth_moments")
    {
      c.opticalDepthMoments = c.opticalDepth = true; // the moments are of the optical depth
      continue;
    }
    (name == "depth_moment" ? c.depthMoment : c.opticalDepth) = true;
  }
  c.customRange = !v["range"].is_null();
  if (c.customRange)
  {
    c.range[0] = v["range"][0].get<double>();
    c.range[1] = v["range"][1].get<double>();
  }
  const double azimuth = v["azimuth"].get<double>();
  c.elevation = v["elevation"].get<double>();
  c.zoom = v["zoom"].get<double>();
  c.parallel = v["parallel"].get<bool>();
  c.sampleDistance = v["sample_distance"].get<double>();
  c.unitDistance = v["unit_distance"].get<double>();
  c.encoding = text("encoding");
  c.encodingParams = v["encoding_params"];
  c.overwrite = v["overwrite"].get<bool>();
  c.separatePhases = v["separate_phases"].get<bool>();
  c.report = v["report"].get<bool>();
  c.piecesAsGiven = v["pieces_as_given"].get<bool>();
  c.frequency = v["frequency"].get<std::int64_t>();
  c.start = v["start"].get<std::int64_t>();
  c.threads = v["threads"].get<int>();
  c.strategy = v["compositing"] == "direct send" ? CompositeStrategy::DirectSend
    : v["compositing"] == "gather"               ? CompositeStrategy::Gather
                                                 : CompositeStrategy::TwoThreeSwap;
  c.exchange = v["boundary_exchange"] == "off" ? BoundaryExchangeMode::Off
    : v["boundary_exchange"] == "on"           ? BoundaryExchangeMode::On
                                               : BoundaryExchangeMode::Automatic;
  // sampling_dimensions: the Catalyst path only (the native path's block is already image
  // data); checked here, read by the pipeline script from the configuration.

  // The output of one step in memory.
  {
    // the whole ray's RAF, and with depth layers one interval RAF per layer besides
    const double perPixel =
      4.0 * (c.bins * (1 + (c.depthMoment ? 1 : 0) + (c.opticalDepth ? 1 : 0) +
                 (c.opticalDepthMoments ? 2 : 0)) + 1) *
      (c.depthLayers > 1 ? 1 + c.depthLayers : 1);
    const double need = perPixel * c.width * c.height;
    if (need > options::MaxOutputBytes)
    {
      std::ostringstream m;
      m << where << ": 'size' " << c.width << " x " << c.height << " with " << c.bins
        << " bins would need " << need / (1024.0 * 1024 * 1024) << " GiB of output; the limit is "
        << options::MaxOutputBytes / (1024.0 * 1024 * 1024) << " GiB";
      fail(RAF_INSITU_ERROR_CONFIG, m.str());
    }
  }
  // Views: explicit cameras, or `views` azimuths around the default view.
  const int views = v["views"].get<int>();
  if (!v["cameras"].is_null())
  {
    Json cams = v["cameras"];
    if (cams.is_object())
    {
      cams = Json::array({ cams });
    }
    if (!cams.is_array() || cams.empty())
    {
      bad(where, "cameras", wanted("cameras"), v["cameras"]);
    }
    if (views != 1)
    {
      fail(RAF_INSITU_ERROR_CONFIG,
        where + ": 'views' cannot be combined with 'cameras': list one camera per view");
    }
    for (std::size_t i = 0; i < cams.size(); ++i)
    {
      View view;
      view.explicitCamera = true;
      view.camera = checkCamera(cams[i], where + ": 'cameras'[" + std::to_string(i) + "]");
      c.views.push_back(view);
    }
  }
  else
  {
    for (int i = 0; i < views; ++i)
    {
      View view;
      view.azimuth = azimuth + 360.0 * i / views;
      c.views.push_back(view);
    }
  }
  // Opacity: a ParaView preset file, or [v, a] points.
  if (!v["opacity"].is_null())
  {
    const Json op = v["opacity"];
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
      bad(where, "opacity", wanted("opacity"), op);
    }
    for (std::size_t i = 0; i + 1 < c.opacity.size(); ++i)
    {
      c.opacityNeedsResampling =
        c.opacityNeedsResampling || c.opacity[i][2] != 0.5 || c.opacity[i][3] != 0.0;
    }
  }
  checkEncodingParams(c, where);
  // Output: the store directory, in a writable directory, a store if it exists.
  {
    const std::string given = text("output");
    c.output = absolute(given);
    while (c.output.size() > 1 && c.output.back() == '/')
    {
      c.output.pop_back();
    }
    const std::string parent = dirName(c.output);
    if (!dirExists(parent))
    {
      fail(RAF_INSITU_ERROR_CONFIG,
        where + ": 'output' " + given + ": directory " + parent + " does not exist");
    }
    if (::access(parent.c_str(), W_OK) != 0)
    {
      fail(RAF_INSITU_ERROR_CONFIG,
        where + ": 'output' " + given + ": directory " + parent + " is not writable");
    }
    if (exists(c.output) && !fileExists(c.output + "/raf.json"))
    {
      fail(RAF_INSITU_ERROR_CONFIG,
        where + ": 'output' " + c.output + " exists and is not a RAF store");
    }
  }
  if (c.mode == "catalyst")
  {
    c.script = findScript(v["script"], where, libraryDirectory());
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
