#include "rafJson.h"

#include "rafStoreError.h"
#include "rafStoreFiles.h"
#include "rafStoreLayout.h"

#include <algorithm>

#include <charconv>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace raf
{
int jsonDepth(const std::string& text)
{
  int depth = 0, deepest = 0;
  bool inString = false, escaped = false;
  for (const char c : text)
  {
    if (inString)
    {
      if (escaped)
      {
        escaped = false;
      }
      else if (c == '\\')
      {
        escaped = true;
      }
      else if (c == '"')
      {
        inString = false;
      }
    }
    else if (c == '"')
    {
      inString = true;
    }
    else if (c == '[' || c == '{')
    {
      deepest = std::max(deepest, ++depth);
    }
    else if (c == ']' || c == '}')
    {
      --depth;
    }
  }
  return deepest;
}

Json parseStoreJson(std::string text, const std::string& where)
{
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0)
  {
    text.erase(0, 3); // a UTF-8 byte-order mark is ignored, as Python's utf-8-sig does
  }
  const int depth = jsonDepth(text);
  if (depth > layout::MaxJsonDepth)
  {
    storeFail(where + ": not valid JSON for a store: nested " + std::to_string(depth) +
      " levels deep, more than " + std::to_string(layout::MaxJsonDepth));
  }
  Json doc;
  try
  {
    doc = Json::parse(text);
  }
  catch (const std::exception& e)
  {
    // The parser quotes what it last read, which may be any bytes: keep the message one line
    // of printable ASCII.
    std::string what = e.what();
    for (auto& c : what)
    {
      const auto u = static_cast<unsigned char>(c);
      c = (u < 0x20 || u > 0x7e) ? '?' : c;
    }
    storeFail(where + ": not valid JSON: " + what);
  }
  if (!doc.is_object())
  {
    storeFail(where + ": must hold a JSON object, got a " + std::string(doc.type_name()));
  }
  return doc;
}

Json readStoreJson(const std::string& directory, const std::string& name)
{
  const std::vector<std::uint8_t> bytes =
    files::readBytes(directory, name, "", layout::MaxJsonBytes);
  return parseStoreJson(std::string(bytes.begin(), bytes.end()),
    (std::filesystem::path(directory) / name).string());
}

Json readJsonObject(const std::string& path)
{
  const auto [directory, name] = files::splitPath(path);
  return readStoreJson(directory, name);
}

std::string pythonFloatRepr(double value)
{
  if (!std::isfinite(value))
  {
    throw std::invalid_argument("pythonFloatRepr: not a finite number");
  }
  // Shortest round-trip digits, as "d[.ddd]e[+-]XX"; then Python's layout rules.
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::scientific);
  std::string sci(buf, res.ptr);
  std::string sign;
  if (!sci.empty() && sci[0] == '-')
  {
    sign = "-";
    sci.erase(0, 1);
  }
  const auto e = sci.find('e');
  std::string mantissa = sci.substr(0, e);
  const int exponent = std::stoi(sci.substr(e + 1));
  std::string digits;
  for (char c : mantissa)
  {
    if (c != '.')
    {
      digits += c;
    }
  }
  // Python (format_float_short, mode 'r'): exponent form when decpt <= -4 or decpt > 16, with
  // decpt the position of the decimal point after the first digit's place.
  const int decpt = exponent + 1;
  if (decpt <= -4 || decpt > 16)
  {
    std::string out = sign + digits.substr(0, 1);
    if (digits.size() > 1)
    {
      out += "." + digits.substr(1);
    }
    const int mag = exponent < 0 ? -exponent : exponent;
    out += exponent < 0 ? "e-" : "e+";
    if (mag < 10)
    {
      out += "0";
    }
    return out + std::to_string(mag);
  }
  if (decpt <= 0)
  {
    return sign + "0." + std::string(static_cast<std::size_t>(-decpt), '0') + digits;
  }
  const auto point = static_cast<std::size_t>(decpt);
  if (point >= digits.size())
  {
    return sign + digits + std::string(point - digits.size(), '0') + ".0";
  }
  return sign + digits.substr(0, point) + "." + digits.substr(point);
}

bool isJsonInt(const Json& value)
{
  return value.is_number_integer();
}

bool isJsonNumber(const Json& value)
{
  if (value.is_number_integer())
  {
    return true;
  }
  return value.is_number_float() && std::isfinite(value.get<double>());
}

std::string shortJson(const Json& value)
{
  std::string text;
  try
  {
    text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  }
  catch (const std::exception&)
  {
    text = "<unprintable>";
  }
  return text.size() <= 80 ? text : text.substr(0, 77) + "...";
}

namespace
{
bool isFlat(const Json& value)
{
  for (const auto& v : value)
  {
    if (v.is_array() || v.is_object())
    {
      return false;
    }
  }
  return true;
}

std::string childPath(const std::string& path, const std::string& key)
{
  return path.empty() ? key : path + "." + key;
}

std::string scalarText(const Json& value, const std::string& what, const std::string& path)
{
  if (value.is_number_float())
  {
    const double v = value.get<double>();
    if (!std::isfinite(v))
    {
      throw std::invalid_argument(what + ": " + (path.empty() ? "the value" : path) +
        " is NaN or infinite; JSON metadata must be finite");
    }
    return pythonFloatRepr(v);
  }
  try
  {
    // ensure_ascii, as Python's json.dumps escapes every character outside ASCII.
    return value.dump(-1, ' ', true, Json::error_handler_t::strict);
  }
  catch (const std::exception& e)
  {
    throw std::invalid_argument(
      what + ": " + (path.empty() ? "a value" : path) + " cannot be written as JSON: " + e.what());
  }
}

void format(const Json& value, int indent, const std::string& what, const std::string& path,
  std::string& out)
{
  const std::string pad(2 * static_cast<std::size_t>(indent), ' ');
  const std::string inner(2 * static_cast<std::size_t>(indent + 1), ' ');
  if (value.is_object())
  {
    if (value.empty())
    {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it)
    {
      if (!first)
      {
        out += ",\n";
      }
      first = false;
      out += inner + scalarText(Json(it.key()), what, path) + ": ";
      format(it.value(), indent + 1, what, childPath(path, it.key()), out);
    }
    out += "\n" + pad + "}";
    return;
  }
  if (value.is_array())
  {
    if (value.empty())
    {
      out += "[]";
      return;
    }
    const bool flat = isFlat(value);
    out += flat ? "[" : "[\n";
    for (std::size_t i = 0; i < value.size(); ++i)
    {
      if (i)
      {
        out += flat ? ", " : ",\n";
      }
      const std::string sub = path + "[" + std::to_string(i) + "]";
      if (flat)
      {
        out += scalarText(value[i], what, sub);
      }
      else
      {
        out += inner;
        format(value[i], indent + 1, what, sub, out);
      }
    }
    out += flat ? "]" : "\n" + pad + "]";
    return;
  }
  out += scalarText(value, what, path);
}
}

std::string formatJson(const Json& doc, const std::string& what)
{
  std::string out;
  format(doc, 0, what, "", out);
  return out + "\n";
}
}
