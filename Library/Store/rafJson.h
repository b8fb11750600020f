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
/// the top level) is a StoreError naming the file.
Json readJsonObject(const std::string& path);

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
