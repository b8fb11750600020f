#include "rafCinemaIndex.h"

#include "rafStoreLayout.h"

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <vector>

namespace raf
{
namespace
{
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
  std::string out = "time,time_step,view,FILE,FILE_meta\n";
  for (const Json* r : rows)
  {
    const std::string base = (*r)["path"].get<std::string>();
    const double time = r->contains("time") ? (*r)["time"].get<double>()
                                             : static_cast<double>((*r)["time_step"].get<long long>());
    const std::string png = base + "/" + layout::GroundTruthPng;
    std::error_code ec;
    const bool hasPng =
      std::filesystem::is_regular_file(std::filesystem::path(storePath) / png, ec);
    out += field(pythonFloatRepr(time)) + "," + std::to_string((*r)["time_step"].get<long long>()) +
      "," + std::to_string((*r)["view"].get<long long>()) + "," + field(hasPng ? png : "") + "," +
      field(base + "/" + layout::MetaFile) + "\n";
  }
  return out;
}
}
