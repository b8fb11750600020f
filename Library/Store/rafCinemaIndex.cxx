#include "rafCinemaIndex.h"

#include "rafStoreLayout.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace raf
{
namespace
{
using V3 = std::array<double, 3>;

/// A CSV field as Python's csv module writes it (QUOTE_MINIMAL).
std::string field(const std::string& text)
{
  if (text.find_first_of(",\"\r\n") == std::string::npos)
  {
    return text;
  }
  std::string out = "\"";
  for (char c : text)
  {
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return out + "\"";
}

V3 sub(const V3& a, const V3& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}

double dot(const V3& a, const V3& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

V3 scaled(const V3& a, double s)
{
  return { a[0] * s, a[1] * s, a[2] * s };
}

std::optional<V3> norm(const V3& a)
{
  const double length = std::sqrt(dot(a, a));
  if (!(length > 0))
  {
    return std::nullopt;
  }
  return V3{ a[0] / length, a[1] / length, a[2] / length };
}

V3 cross(const V3& a, const V3& b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}

std::optional<V3> vec(const Json& camera, const char* key)
{
  if (!camera.is_object() || !camera.contains(key) || !camera[key].is_array() ||
    camera[key].size() != 3)
  {
    return std::nullopt;
  }
  V3 v{};
  for (int i = 0; i < 3; ++i)
  {
    if (!camera[key][i].is_number() || !std::isfinite(camera[key][i].get<double>()))
    {
      return std::nullopt;
    }
    v[i] = camera[key][i].get<double>();
  }
  return v;
}

std::optional<std::pair<V3, V3>> axes(const Json& camera)
{
  const auto p = vec(camera, "position");
  const auto f = vec(camera, "focal_point");
  const auto u = vec(camera, "view_up");
  if (!p || !f || !u)
  {
    return std::nullopt;
  }
  const auto d = norm(sub(*p, *f));
  const auto up = norm(*u);
  if (!d || !up)
  {
    return std::nullopt;
  }
  return std::make_pair(*d, *up);
}

double degrees(double radians)
{
  return radians * (180.0 / M_PI);
}

/// Four decimals, as Python's repr of the rounded number (0 and 360 written as 0.0).
std::string angleText(double value)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.4f", value);
  double v = std::strtod(text, nullptr);
  if (v == 0 || v == 360.0)
  {
    v = 0.0;
  }
  return pythonFloatRepr(v);
}

Json cameraOf(const std::string& storePath, const std::string& entryPath)
{
  std::ifstream in(std::filesystem::path(storePath) / entryPath / layout::MetaFile);
  if (!in)
  {
    return Json();
  }
  std::stringstream text;
  text << in.rdbuf();
  const Json meta = Json::parse(text.str(), nullptr, false);
  return meta.is_object() && meta.contains("camera") ? meta["camera"] : Json();
}
}

std::vector<std::optional<std::pair<double, double>>> viewAngles(const std::vector<Json>& cameras)
{
  std::vector<std::optional<std::pair<V3, V3>>> all;
  for (const auto& c : cameras)
  {
    all.push_back(axes(c));
  }
  std::vector<std::optional<std::pair<double, double>>> out(all.size());
  const auto first = std::find_if(all.begin(), all.end(), [](const auto& a) { return a.has_value(); });
  if (first == all.end())
  {
    return out;
  }
  const V3 d0 = (*first)->first;
  const V3 u0 = (*first)->second;
  const auto up = norm(sub(u0, scaled(d0, dot(u0, d0))));
  if (!up)
  {
    return out;
  }
  auto flat = [&](const V3& d) { return norm(sub(d, scaled(*up, dot(d, *up)))); };
  const auto ref = flat(d0);
  for (std::size_t i = 0; i < all.size(); ++i)
  {
    if (!all[i])
    {
      continue;
    }
    const V3 d = all[i]->first;
    const double theta = degrees(std::asin(std::max(-1.0, std::min(1.0, dot(d, *up)))));
    const auto p = flat(d);
    double phi = 0.0;
    if (p)
    {
      phi = degrees(std::atan2(dot(cross(*ref, *p), *up), dot(*ref, *p)));
      if (phi < 0)
      {
        phi += 360.0;
      }
    }
    out[i] = std::make_pair(phi, theta);
  }
  return out;
}

std::string cinemaCsv(const Json& records, const std::string& storePath)
{
  std::vector<const Json*> rows;
  for (const auto& r : records)
  {
    rows.push_back(&r);
  }
  std::stable_sort(rows.begin(), rows.end(),
    [](const Json* a, const Json* b)
    {
      return std::make_pair((*a)["time_step"].get<long long>(), (*a)["view"].get<long long>()) <
        std::make_pair((*b)["time_step"].get<long long>(), (*b)["view"].get<long long>());
    });
  std::vector<Json> cameras;
  for (const Json* r : rows)
  {
    cameras.push_back(cameraOf(storePath, (*r)["path"].get<std::string>()));
  }
  const auto angles = viewAngles(cameras);
  std::string out = "time,time_step,view,phi,theta,FILE,FILE_meta\n";
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    const Json* r = rows[i];
    const std::string base = (*r)["path"].get<std::string>();
    const double time = r->contains("time") ? (*r)["time"].get<double>()
                                             : static_cast<double>((*r)["time_step"].get<long long>());
    std::string image;
    for (const char* name : { layout::GroundTruthPng, layout::PreviewPng })
    {
      std::error_code ec;
      if (std::filesystem::is_regular_file(
            std::filesystem::path(storePath) / (base + "/" + name), ec))
      {
        image = base + "/" + name;
        break;
      }
    }
    const auto& a = angles[i];
    out += field(pythonFloatRepr(time)) + "," + std::to_string((*r)["time_step"].get<long long>()) +
      "," + std::to_string((*r)["view"].get<long long>()) + "," +
      (a ? angleText(a->first) : std::string()) + "," + (a ? angleText(a->second) : std::string()) +
      "," + field(image) + "," + field(base + "/" + layout::MetaFile) + "\n";
  }
  return out;
}
}
