// What both paths put into an entry beside the RAF itself: the source's description, the
// generator's version, and the entry's size on disk.
#include "rafInsituInternal.h"

#include <dirent.h>
#include <sys/stat.h>

namespace raf
{
namespace insitu
{
const char* version()
{
  return RAF_INSITU_VERSION;
}

double directoryBytes(const std::string& path)
{
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0)
  {
    return 0.0;
  }
  if (!S_ISDIR(st.st_mode))
  {
    return static_cast<double>(st.st_size);
  }
  double total = 0.0;
  if (DIR* d = ::opendir(path.c_str()))
  {
    while (dirent* e = ::readdir(d))
    {
      const std::string n = e->d_name;
      if (n != "." && n != "..")
      {
        total += directoryBytes(path + "/" + n);
      }
    }
    ::closedir(d);
  }
  return total;
}

Json sourceMeta(const Config& c, const PreparedBlock& b)
{
  Json s = Json::object();
  s["input"] = "in situ channel '" + c.channel + "'";
  Json dims = Json::array(), bounds = Json::array(), origin = Json::array(),
       spacing = Json::array();
  for (int a = 0; a < 3; ++a)
  {
    const auto lo = b.whole[static_cast<std::size_t>(2 * a)];
    const auto hi = b.whole[static_cast<std::size_t>(2 * a + 1)];
    dims.push_back(hi - lo + 1);
    bounds.push_back(b.origin[a] + b.spacing[a] * lo);
    bounds.push_back(b.origin[a] + b.spacing[a] * hi);
    origin.push_back(b.origin[a]);
    spacing.push_back(b.spacing[a]);
  }
  s["dims"] = dims;
  s["bounds"] = bounds;
  s["origin"] = origin;
  s["spacing"] = spacing;
  s["dtype"] = insituTypeName(b.type);
  return s;
}

}
}
