// The in-situ keys of the options table (Python/raf/options.json). The rules here are those of
// Python/raf/options.py (normalize, wanted); Testing/python/test_options.py runs both readers
// over every key with good and bad values and compares their answers.
#include "rafInsituKeys.h"

#include "rafOptionsTable.h"

#include <cmath>
#include <sstream>

namespace raf
{
namespace insitu
{
namespace
{
/// The "keys" of the table with their references filled in: "limit" (min/max of "limits")
/// and "choices_from": "encodings" (the names and the default encoding), as options._resolve.
const Json& keys()
{
  static const Json resolved = []
  {
    const Json table = Json::parse(options::TableJson);
    Json out = table.at("keys");
    for (auto it = out.begin(); it != out.end(); ++it)
    {
      Json& spec = it.value();
      if (spec.contains("limit"))
      {
        const Json& limit = table.at("limits").at(spec["limit"].get<std::string>());
        for (const char* bound : { "min", "max" })
        {
          if (limit.contains(bound) && !spec.contains(bound))
          {
            spec[bound] = limit[bound];
          }
        }
      }
      if (spec.value("choices_from", "") == "encodings")
      {
        spec["choices"] = table.at("encodings").at("names");
        if (!spec.contains("default"))
        {
          spec["default"] = table.at("encodings").at("default");
        }
      }
    }
    return out;
  }();
  return resolved;
}

const Json& spec(const std::string& key)
{
  return keys().at(key);
}

/// A number as Python's options._g writes it: 1 not 1.0.
std::string g(const Json& x)
{
  const double v = x.get<double>();
  if (v == std::floor(v) && std::fabs(v) < 1e15)
  {
    return std::to_string(static_cast<long long>(v));
  }
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string bounds(const Json& s, const std::string& noun)
{
  const bool lo = s.contains("min"), hi = s.contains("max");
  if (lo && hi)
  {
    return noun + " in " + g(s["min"]) + ".." + g(s["max"]);
  }
  if (lo)
  {
    return noun + (s.value("exclusive_min", false) ? " > " : " >= ") + g(s["min"]);
  }
  if (hi)
  {
    return noun + " <= " + g(s["max"]);
  }
  return "";
}

std::string scalarWanted(const Json& s, bool integer)
{
  if (integer)
  {
    std::string text = bounds(s, "an integer");
    text = text.empty() ? "an integer" : text;
    for (const auto& v : s.value("also", Json::array()))
    {
      text += " or '" + v.get<std::string>() + "'";
    }
    return text;
  }
  const std::string text = bounds(s, "a number");
  return text.empty() ? "a finite number" : text;
}

std::string joined(const Json& list, const std::string& sep, bool quoted)
{
  std::string out;
  for (const auto& v : list)
  {
    out += (out.empty() ? "" : sep) + (quoted ? "'" + v.get<std::string>() + "'" : v.get<std::string>());
  }
  return out;
}

bool inBounds(const Json& s, double v)
{
  if (s.contains("min"))
  {
    const double lo = s["min"].get<double>();
    if (s.value("exclusive_min", false) ? v <= lo : v < lo)
    {
      return false;
    }
  }
  return !s.contains("max") || v <= s["max"].get<double>();
}

bool scalarOk(const Json& s, bool integer, const Json& v)
{
  if (integer)
  {
    return v.is_number_integer() && inBounds(s, v.get<double>());
  }
  return v.is_number() && std::isfinite(v.get<double>()) && inBounds(s, v.get<double>());
}

bool contains(const Json& list, const Json& v)
{
  for (const auto& x : list)
  {
    if (x == v)
    {
      return true;
    }
  }
  return false;
}

/// The value in its one form, or a discarded Json when it is not a value of the key.
Json normalize(const Json& s, const Json& v)
{
  const Json no(Json::value_t::discarded);
  const std::string t = s.at("type").get<std::string>();
  if (t == "int" || t == "number")
  {
    return contains(s.value("also", Json::array()), v) || scalarOk(s, t == "int", v) ? v : no;
  }
  if (t == "ints" || t == "numbers")
  {
    if (!v.is_array() || v.size() != s.at("length").get<std::size_t>())
    {
      return no;
    }
    for (const auto& x : v)
    {
      if (!scalarOk(s, t == "ints", x))
      {
        return no;
      }
    }
    for (std::size_t i = 1; s.value("increasing", false) && i < v.size(); ++i)
    {
      if (!(v[i - 1].get<double>() < v[i].get<double>()))
      {
        return no;
      }
    }
    return v;
  }
  if (t == "bool")
  {
    return v.is_boolean() ? v : no;
  }
  if (t == "string" || t == "path")
  {
    return v.is_string() && !v.get<std::string>().empty() ? v : no;
  }
  if (t == "choice")
  {
    return v.is_string() && contains(s.at("choices"), v) ? v : no;
  }
  if (t == "choice_list")
  {
    Json items = Json::array();
    if (v.is_string())
    {
      std::stringstream ss(v.get<std::string>());
      std::string item;
      while (std::getline(ss, item, ','))
      {
        const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
        if (b != std::string::npos)
        {
          items.push_back(item.substr(b, e - b + 1));
        }
      }
    }
    else if (v.is_array())
    {
      items = v;
    }
    else
    {
      return no;
    }
    Json out = Json::array();
    const Json aliases = s.value("aliases", Json::object());
    for (const auto& item : items)
    {
      if (!item.is_string())
      {
        return no;
      }
      const Json name = aliases.contains(item.get<std::string>())
        ? aliases[item.get<std::string>()]
        : item;
      if (!contains(s.at("choices"), name))
      {
        return no;
      }
      if (!contains(out, name))
      {
        out.push_back(name);
      }
    }
    return out;
  }
  if (t == "object")
  {
    return v.is_object() ? v : no;
  }
  return v; // cameras, opacity: checked by their own code
}

std::string shortText(const Json& v)
{
  std::string s = v.dump();
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}
}

const std::vector<std::string>& configKeys()
{
  static const std::vector<std::string> names = []
  {
    std::vector<std::string> out;
    for (auto it = keys().begin(); it != keys().end(); ++it)
    {
      if (it.value().value("insitu", false))
      {
        out.push_back(it.key());
      }
    }
    return out;
  }();
  return names;
}

std::string wanted(const std::string& key)
{
  const Json& s = spec(key);
  const std::string t = s.at("type").get<std::string>();
  std::string text;
  if (t == "int" || t == "number")
  {
    text = scalarWanted(s, t == "int");
  }
  else if (t == "ints" || t == "numbers")
  {
    const std::string elem = scalarWanted(s, t == "ints");
    const std::string length = std::to_string(s.at("length").get<int>());
    if (s.value("increasing", false))
    {
      text = "[" + joined(s.at("names"), ", ", false) + "] of finite numbers with " +
        joined(s.at("names"), " < ", false);
    }
    else if (s.contains("names"))
    {
      text = "[" + joined(s.at("names"), ", ", false) + "], each " + elem;
    }
    else if (elem == "an integer" || elem == "a finite number")
    {
      text = length + " " + elem.substr(elem.find(' ') + 1) + "s";
    }
    else
    {
      const auto first = elem.find(' '), second = elem.find(' ', first + 1);
      text = length + " " + elem.substr(first + 1, second - first - 1) + "s, each " +
        elem.substr(second + 1);
    }
  }
  else if (t == "bool")
  {
    text = "true or false";
  }
  else if (t == "string")
  {
    text = "a non-empty string";
  }
  else if (t == "path")
  {
    text = "a path";
  }
  else if (t == "choice")
  {
    const Json& c = s.at("choices");
    text = c.size() == 2 ? joined(c, " or ", true) : "one of " + joined(c, ", ", true);
  }
  else if (t == "choice_list")
  {
    text = "a list of " + joined(s.at("choices"), ", ", true);
    if (s.contains("aliases") && !s["aliases"].empty())
    {
      std::string names;
      for (auto it = s["aliases"].begin(); it != s["aliases"].end(); ++it)
      {
        names += (names.empty() ? "" : ", ") + it.key();
      }
      text += " (or " + names + ")";
    }
  }
  else if (t == "object")
  {
    text = "an object";
  }
  else if (t == "key_value")
  {
    text = "KEY=VALUE";
  }
  else if (t == "cameras")
  {
    text = "a non-empty list of camera objects";
  }
  else if (t == "opacity")
  {
    text = "a ParaView preset file or a list of [v, a] points";
  }
  else
  {
    throw std::logic_error("options table: key '" + key + "' has the unknown type '" + t + "'");
  }
  std::string extras;
  for (const char* k : { "unit", "note" })
  {
    if (s.contains(k))
    {
      extras += (extras.empty() ? "" : "; ") + s[k].get<std::string>();
    }
  }
  if (s.value("nullable", false) && s.contains("null_means"))
  {
    extras += (extras.empty() ? "" : "; ") + std::string("or null: ") +
      s["null_means"].get<std::string>();
  }
  return extras.empty() ? text : text + " (" + extras + ")";
}

Json checkKey(const std::string& key, const Json& value, const std::string& where)
{
  const Json& s = spec(key);
  if (value.is_null())
  {
    return s.value("nullable", false) ? Json() : s.value("default", Json());
  }
  Json got = normalize(s, value);
  if (got.is_discarded())
  {
    fail(RAF_INSITU_ERROR_CONFIG,
      where + ": '" + key + "' must be " + wanted(key) + ", got " + shortText(value));
  }
  return got;
}
}
}
