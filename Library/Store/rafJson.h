/**
 * JSON in and out for the RAF store, the C++ twin of Python/raf/jsonio.py.
 *
 * Documents are nlohmann::ordered_json (ParaView's bundled nlohmann json), so keys keep the order
 * in which they were written, as Python's dicts do. formatJson() writes exactly the text the
 * Python package writes for the same document (two-space indented objects, lists of scalars on
 * one line, floats as Python's repr), so that a store does not change its look with the language
 * that wrote it, and refuses NaN and infinity, which strict JSON readers (browsers, jq) reject.
 */
#ifndef rafJson_h
#define rafJson_h

// clang-format off
#include "vtk_nlohmannjson.h"
#include VTK_NLOHMANN_JSON(json.hpp)
// clang-format on

#include <string>

namespace raf
{
using Json = nlohmann::ordered_json;

/// Parses the JSON file at `path`; any failure (missing, unreadable, not JSON, not an object at
/// the top level) is a StoreError naming the file. The file must be a regular file (no link,
/// FIFO or device; rafStoreFiles.h) of at most layout::MaxJsonBytes.
Json readJsonObject(const std::string& path);
/// The JSON object of file `name` inside trusted `directory`, under the reader contract
/// (docs/format.md): a regular file reached without links, at most layout::MaxJsonBytes, UTF-8
/// (a leading byte-order mark is ignored), nested at most layout::MaxJsonDepth deep, strict JSON
/// (no NaN or Infinity), an object at the top level.
Json readStoreJson(const std::string& directory, const std::string& name);
/// Parses `text` as readStoreJson() does; `where` names it in errors.
Json parseStoreJson(std::string text, const std::string& where);
/// The deepest nesting of '[' and '{' in JSON `text` (strings skipped), without recursion.
int jsonDepth(const std::string& text);

/// The text of `doc` as Python's raf.jsonio.to_json writes it, with a final newline. Throws
/// std::invalid_argument naming `what` and the key (e.g. "camera.position[2]") of the first NaN
/// or infinity, and of a string that is not valid UTF-8.
std::string formatJson(const Json& doc, const std::string& what);

/// Python's repr() of a finite double: the shortest text that reads back as the same double,
/// in exponent form below 1e-4 and from 1e16 on ("0.1", "1.0", "1e-05", "1e+16").
std::string pythonFloatRepr(double value);

/// True for a JSON integer (JSON true/false are not integers, nor is 1.0).
bool isJsonInt(const Json& value);

/// True for a finite JSON number, integer or not (booleans excluded).
bool isJsonNumber(const Json& value);

/// The JSON text of `value`, cut to about 80 characters, for error messages.
std::string shortJson(const Json& value);
}

#endif
