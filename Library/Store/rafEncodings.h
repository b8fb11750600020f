/**
 * The payload encodings of a RAF entry (docs/format.md, "Encodings"); the C++ twin of
 * Python/raf/encodings/__init__.py.
 *
 *     entry encoding   attenuation   transmittance, depth_moment, optical_depth
 *     float32          float32       float32        (lossless, format version 1)
 *     png16 / png8     png16 / png8  png16 / png8   (one gray PNG per bin)
 *     gmm              gmm           png16          (w, mu, sigma per component)
 *     gmm-fixed        gmm-fixed     png16          (w, mu; one sigma per entry)
 *     kde              kde           png16          (M kernel estimates)
 *     png16-log        png16-log     png16-log      (16-bit codes of ln(value) per bin)
 *     png-light        png-light     png-light      (F and T as codes of a curve of the light)
 *     png-depth        png-depth     png-depth      (F and T as optical depths front to back)
 * png-light and png-depth keep F and T in their own codes only without depth channels: with
 * them every array is png16-log; png-depth writes F and T in png-light where they are not an
 * attenuation function.
 *
 * checkEncodingParams() fills in and validates an encoding's parameters, encodeArray() turns a
 * validated float32 array into its meta.json record and file bytes, and openArray() validates a
 * stored record against the files on disk and returns a payload whose load() gives the float32
 * array back. Writer and reader share these, so what one writes the other reads.
 */
#ifndef rafEncodings_h
#define rafEncodings_h

#include "rafJson.h"
#include "rafPlanes.h"

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace raf
{
/// float32, png16, png8, gmm, gmm-fixed, kde, png16-log, png-light, png-depth (the options
/// table's order, Python/raf/options.json).
const std::vector<std::string>& encodingNames();
bool isKnownEncoding(const std::string& encoding);
/// Entry format version of an encoding: 1 for float32, 2 for the others.
int encodingVersion(const std::string& encoding);
/// The encoding of array `name` in an entry of `encoding` (png16 for T and the channels of the
/// model encodings; png-light and png-depth: F and T in their own codes when the entry has no
/// depth `channels` (png-depth: when they form an attenuation function, else png-light), every
/// array in png16-log when it has).
std::string arrayEncoding(
  const std::string& entryEncoding, const std::string& name, bool channels = false);

/// `params` (a JSON object or null) of `encoding` for an entry of `bins` bins, validated and
/// completed with the defaults, in the order the Python package writes them:
///   png16, png8:  level (zlib 0..9, default 9)
///   png16-log:    level (zlib 0..9, default 6), step (ln units per code, 1e-5..0.1, 0.004)
///   png-light:    level (zlib 0..9, default 9), step (light-curve units per code, 1e-4..0.1,
///                 0.003)
///   png-depth:    level (zlib 0..9, default 6), step (largest colour move per code, 1e-4..0.1,
///                 0.006)
///   gmm:          components (1..32, 4), iterations (0..1000, 10), bits (8/16, 16), level
///   gmm-fixed:    components, sigma ("auto" or bins in (0, 256], "auto"), iterations, bits, level
///   kde:          estimates (1..N, ceil(N/2)), bandwidth (> 0, 0.3 N/M), bits, level
/// Unknown encodings and parameter names throw std::invalid_argument listing the valid ones.
Json checkEncodingParams(
  const std::string& encoding, const Json& params, int bins, const std::string& where);

/// Encodes validated float32 array `name` (C order of `shape`, row 0 on top) as array encoding
/// `encoding` with completed `params`; returns its meta.json record, appends its files.
/// In png16-log the depth moment's codes depend on the attenuation (so that decoded mean depths
/// keep their order, docs/format.md): pass the entry's F (same pixels, same bins) as
/// `attenuation` for `depth_moment`.
Json encodeArray(const std::string& name, const float* values, const std::vector<std::int64_t>& shape,
  const std::string& encoding, const Json& params, const std::string& where, EncodedFiles& files,
  const float* attenuation = nullptr);

/// A validated array of an entry, decoded on demand.
class ArrayPayload
{
public:
  virtual ~ArrayPayload() = default;
  /// The float32 values in C order of the array's shape, row 0 at the top. Checks what opening
  /// could not (compressed data, component counts, NaN) and throws StoreError naming the file.
  virtual std::vector<float> load() const = 0;
  /// Every file the payload is made of.
  const std::vector<std::string>& paths() const { return this->Paths; }
  const std::vector<std::int64_t>& shape() const { return this->Shape; }
  const std::string& encoding() const { return this->Encoding; }

protected:
  std::vector<std::string> Paths;
  std::vector<std::int64_t> Shape;
  std::string Encoding;
  std::string Where;
};

/// Validates the record of array `name` (its files and their PNG headers included) against the
/// `shape` that size and bins give; in entry format version 1 a record is float32 and needs no
/// `encoding` key. Throws StoreError naming `where` and the key.
std::unique_ptr<ArrayPayload> openArray(const std::filesystem::path& directory, const Json& record,
  const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where,
  int version);

/// The optical-depth moments in the quantising encodings (docs/format.md, "Optical-depth
/// moments"): optical_depth_moment1 is stored in the form "mean", mu = M1 / Tau, and
/// optical_depth_moment2 in the form "sd", sqrt(max(M2 / Tau - mu^2, 0)), computed in double
/// from the float32 Tau, M1, M2 (0 where Tau is 0 or not finite, +inf where Tau is +inf);
/// quantising M1 and M2 themselves would lose the variance, a difference of nearly equal
/// numbers. Python: raf.encodings.MOMENT_FORMS, moment_forms, moments_from_forms.
std::string momentFormName(const std::string& name);
std::vector<float> momentForm(const std::string& name, const float* tau, const float* m1,
  const float* m2, std::size_t count);

/// `files` (array name -> payload of an entry or layer, opened from `records`) with the moments
/// stored in their forms replaced by payloads that decode the form, Tau and the mean and give
/// back M1 = Tau mu and M2 = Tau (sd^2 + mu^2) (in double, then float32). Refuses (StoreError
/// naming `where`) a moment with another form or without its companion's form, and forms
/// without optical_depth. Moments without `form` (float32) are left as they are.
void openMoments(std::map<std::string, std::shared_ptr<const ArrayPayload>>& files,
  const Json& records, const std::string& where);

/// The bytes of float32 values in little-endian order (the float32 payload format).
std::vector<std::uint8_t> float32Bytes(const float* values, std::size_t count);
}

#endif
