// Loading the Catalyst path: raf_insitu_catalyst.so, a module beside libraf_insitu (or named by
// $RAF_INSITU_CATALYST_MODULE), opened only when a configuration asks for mode "catalyst", so
// that the library itself never needs Python or ParaView.
#include "rafInsituInternal.h"

#include <dlfcn.h>

#include <cstdlib>

namespace raf
{
namespace insitu
{
std::string libraryDirectory()
{
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&raf_insitu_initialize), &info) && info.dli_fname)
  {
    std::string p = info.dli_fname;
    const auto i = p.find_last_of('/');
    return i == std::string::npos ? std::string(".") : p.substr(0, i);
  }
  return std::string();
}

std::unique_ptr<Backend> loadCatalyst()
{
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("RAF_INSITU_CATALYST_MODULE"))
  {
    candidates.push_back(env);
  }
  const std::string dir = libraryDirectory();
  if (!dir.empty())
  {
    candidates.push_back(dir + "/raf_insitu_catalyst.so");
  }
  std::string errors;
  for (const auto& path : candidates)
  {
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (!handle)
    {
      errors += std::string(errors.empty() ? "" : "; ") + ::dlerror();
      continue;
    }
    auto factory =
      reinterpret_cast<CatalystFactory>(::dlsym(handle, RAF_INSITU_CATALYST_FACTORY));
    if (!factory)
    {
      errors += (errors.empty() ? "" : "; ") + path + " has no " + RAF_INSITU_CATALYST_FACTORY;
      continue;
    }
    // Never dlclose: ParaView and Python keep state that must outlive the backend.
    return std::unique_ptr<Backend>(factory());
  }
  fail(RAF_INSITU_ERROR_CATALYST, "cannot load the Catalyst path (raf_insitu_catalyst.so): " +
      (errors.empty() ? std::string("not found") : errors) +
      "; set $RAF_INSITU_CATALYST_MODULE or use mode 'native'");
}
}
}
