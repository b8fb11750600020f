/**
 * Encoding png-light (docs/format.md, "png-light"): F and T as codes of a curve of the light,
 * with steps as fine as opacity modulation needs; the C++ twin of
 * Python/raf/encodings/light.py.
 *
 * A value x = T, or x = F_k + T^ (the least light that can reach bin k), is coded uniformly in
 *     G(x) = x^a                            x <= x0
 *     G(x) = x0^a + a x0^(a-1) (x - x0)     x >  x0        (a = 0.2, x0 = 0.1^(1/(1-a)))
 * T's code qT = round(G(T) / w); F_k's code q = round((G(F_k + T^) - qT w) / w) with
 * T^ = G^-1(qT w), so F^_k = G^-1((qT + q) w) - T^ and zero light is code 0. A plane is an
 * 8-bit gray PNG of W x H (every code below 256) or W x 2H (low bytes, then high bytes).
 */
#ifndef rafLight_h
#define rafLight_h

#include "rafEncodings.h"
#include "rafJson.h"
#include "rafPlanes.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace raf
{
namespace light
{
inline constexpr const char* Encoding = "png-light";
inline constexpr double Power = 0.2;
/// 0.1^(1 / (1 - Power)): where the slope of x^a is 2.
double knee();
inline constexpr double DefaultStep = 0.003;
inline constexpr double MinStep = 1e-4;
inline constexpr double MaxStep = 0.1;
inline constexpr int MaxCode = 65535;

double curve(double x, double a, double knee);
double inverse(double y, double a, double knee);

/// Codes of F (pixels x bins) and T (pixels) and the step used (the given one, or larger when
/// the largest value would need more than MaxCode codes).
struct Codes
{
  std::vector<std::uint16_t> f;
  std::vector<std::uint16_t> t;
  double step = 0.0;
};
Codes quantize(const float* attenuation, const float* transmittance, std::size_t pixels,
  std::size_t bins, double step);

/// F^ of code q against T's code qT (double, before rounding to float32).
double decodeF(std::uint16_t q, std::uint16_t qT, double step, double a, double knee);
/// T^ of T's code.
double decodeT(std::uint16_t qT, double step, double a, double knee);

/// Records of F ("attenuation") and T ("transmittance") in png-light, their files appended.
std::pair<Json, Json> encode(const float* attenuation, const float* transmittance, int width,
  int height, int bins, const Json& params, EncodedFiles& files);

/// What a reader decodes for F and T (float32 values), for the channels' encoders.
void decoded(const float* attenuation, const float* transmittance, std::size_t pixels,
  std::size_t bins, double step, std::vector<float>& f, std::vector<float>& t);

/// The 8-bit PNG of a plane of codes: W x H when every code is below 256, else W x 2H (low
/// bytes, then high bytes).
std::vector<std::uint8_t> planePng(
  const std::vector<std::uint16_t>& codes, int width, int height, int level);
/// The codes of such a plane (file `name` in `directory`, `rows` high: H or 2H); a damaged file
/// throws StoreError starting with `where`.
std::vector<std::uint16_t> readCodes(const std::string& directory, const std::string& name,
  int width, int height, int rows, const std::string& where);

/// A validated png-light array record (its PNG headers checked).
std::unique_ptr<ArrayPayload> open(const std::filesystem::path& directory, const Json& record,
  const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where);
}
}

#endif
