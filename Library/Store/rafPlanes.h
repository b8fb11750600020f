/**
 * Quantised gray PNG planes, the building block of every compact encoding (docs/format.md,
 * "Plane sets"); the C++ twin of Python/raf/encodings/planes.py.
 *
 * A plane set is C images of W x H integer codes, one gray PNG each, with a per-plane offset
 * and scale in meta.json:
 *
 *     value = offset + q * scale / Qf      Qf = 2^bits - 1, or 2^bits - 2 when posinf
 *     value = +inf                         when posinf and q = 2^bits - 1
 *
 * computed in double (the product first, then the division) and rounded to float32. Encoders take
 * offset = min and scale = max - min of the plane's finite values and round to nearest,
 * q = floor((v - offset) * (Qf / scale) + 0.5), exactly as the Python package does, so both write
 * the same codes for the same values.
 */
#ifndef rafPlanes_h
#define rafPlanes_h

#include "rafJson.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace raf
{
/// float32's largest finite value: the bound of every offset and scale.
inline constexpr double Float32Max = 3.4028234663852886e38;

/// Qf, the largest code of a finite value.
inline int planeLevels(int bits, bool posinf)
{
  return (1 << bits) - (posinf ? 2 : 1);
}

/// Encoded files of an entry: relative name -> bytes, in the order they were made.
using EncodedFiles = std::vector<std::pair<std::string, std::vector<std::uint8_t>>>;

struct QuantizedPlane
{
  std::vector<std::uint16_t> codes;
  double offset = 0.0;
  double scale = 0.0;
};

/// Codes, offset and scale of one plane of `count` values. Statistics are taken over the finite
/// values where `mask` is non-zero (all of them without a mask); masked-out pixels get code 0, +inf
/// gets the reserved top code when `posinf`; NaN and -inf (refused by the writer) get 0.
QuantizedPlane quantizePlane(
  const double* values, std::size_t count, int bits, bool posinf, const std::uint8_t* mask);

/// Codes of one plane of non-negative values quantised uniformly in ln(value) (encoding
/// png16-log, docs/format.md): code 0 is exactly 0, code q >= 1 is
/// exp(offset + (q - 1) * scale / (Qf - 1)) with a step w = scale / (Qf - 1) =
/// max(step, (ln max - ln min) / (Qf - 1)) and offset = ln max - ceil((ln max - ln min) / w) w
/// (the largest value comes back exactly); +inf gets the top code when `posinf`. The same codes
/// as Python's raf.encodings.planes.quantize_log.
QuantizedPlane quantizeLogPlane(const double* values, std::size_t count, int bits, double step,
  bool posinf);

/// The value a log plane's code decodes to (double; the reader rounds it to float32).
double logPlaneValue(std::uint16_t q, double offset, double scale, int bits, bool posinf);

/// ln of float32's largest value: a log plane's offset may not exceed it.
inline const double LogFloat32Max = 88.72283905206835;

/// Compresses already quantised planes into a plane-set record ("transform": "log" when `log`).
Json encodeCodePlanes(const std::vector<QuantizedPlane>& planes, int width, int height, int bits,
  const std::vector<std::string>& files, bool posinf, bool log, int level, EncodedFiles& out);

/// Fills `values` (and, for masked sets, `mask`) with plane `index`, W x H values, row 0 on top.
using PlaneSource =
  std::function<void(std::size_t index, std::vector<double>& values, std::vector<std::uint8_t>& mask)>;

/// Quantises and compresses `files.size()` planes produced by `source`; returns the plane-set
/// record {"bits", "files", "offset", "scale", "posinf"} and appends the PNGs to `out`.
Json encodePlanes(const PlaneSource& source, int width, int height, int bits,
  const std::vector<std::string>& files, bool posinf, int level, EncodedFiles& out);

/// A validated plane-set record of an entry, its files checked against their PNG headers.
class PlaneSet
{
public:
  PlaneSet() = default;
  /// Validates `record` (`count` planes, or as many as it lists when count < 0; `bits` 8 or 16,
  /// or exactly `requiredBits` when non-zero): numbers finite and inside float32, scale >= 0,
  /// every file inside `directory`, present, and a gray PNG of that depth and of width x height.
  /// Errors name `where` and `key` ("arrays.attenuation.weight").
  PlaneSet(const std::filesystem::path& directory, const Json& record, int count, int width,
    int height, const std::string& where, const std::string& key, bool allowPosinf = false,
    int requiredBits = 0, bool allowLog = false);

  std::size_t size() const { return this->Paths.size(); }
  int bits() const { return this->Bits; }
  bool posinf() const { return this->Posinf; }
  /// True for "transform": "log" (png16-log): values exp(...) instead of offset + q scale / Qf.
  bool log() const { return this->Log; }
  double offset(std::size_t i) const { return this->Offset.at(i); }
  double scale(std::size_t i) const { return this->Scale.at(i); }
  const std::vector<std::string>& paths() const { return this->Paths; }

  /// The codes of plane `i`, decoded from its PNG (StoreError naming the file on any damage).
  std::vector<std::uint16_t> codes(std::size_t i) const;
  /// The value of code `q` in plane `i`, in double (+inf for the reserved code when posinf).
  double value(std::size_t i, std::uint16_t q) const;
  /// Plane `i` decoded into out[p * stride] for each pixel p, as float32 or as double.
  void decode(std::size_t i, float* out, std::size_t stride) const;
  void decode(std::size_t i, double* out, std::size_t stride) const;

private:
  std::string Where;
  int Bits = 16;
  bool Posinf = false;
  bool Log = false;
  int Width = 0;
  int Height = 0;
  std::vector<double> Offset;
  std::vector<double> Scale;
  std::vector<std::string> Paths;
  std::string Directory;
  std::vector<std::string> Names;
};
}

#endif
