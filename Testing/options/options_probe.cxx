// Runs the C++ in-situ key checks (Adaptor/src/rafInsituKeys.cxx) over values read from stdin,
// one "KEY<TAB>JSON" per line, and prints one line per value: "ok JSON" (the value in its one
// form) or "error MESSAGE"; "wanted KEY" prints what the key must be. test_keys_cxx.py compares
// every answer with Python's raf.options.
#include "rafInsituKeys.h"

#include <iostream>
#include <string>

int main()
{
  using raf::insitu::Json;
  std::string line;
  while (std::getline(std::cin, line))
  {
    const auto tab = line.find('\t');
    const std::string key = line.substr(0, tab);
    if (tab == std::string::npos)
    {
      if (key == "keys")
      {
        std::cout << Json(raf::insitu::configKeys()).dump() << "\n";
      }
      continue;
    }
    const std::string rest = line.substr(tab + 1);
    if (key == "wanted")
    {
      std::cout << raf::insitu::wanted(rest) << "\n";
      continue;
    }
    try
    {
      const Json got = raf::insitu::checkKey(key, Json::parse(rest), "probe");
      std::cout << "ok " << got.dump() << "\n";
    }
    catch (const raf::insitu::Error& e)
    {
      std::cout << "error " << e.what() << "\n";
    }
  }
  return 0;
}
