/**
 * Encoding png-depth (docs/format.md, "png-depth"): each bin's optical depth as a layer in bin
 * order, coded front to back with a step that follows how far opacity factors 0.2..2 can move a
 * pixel; T is the light the decoded bins leave. The C++ twin of Python/raf/encodings/depth.py
 * (the same operations in the same order, so both write the same codes).
 *
 * Per pixel, front to back from L^_0 = 1:
 *     scale_k = max(L^_k, 1e-300)^0.2 / step,  top_k = ceil(PHI_INF scale_k)
 *     tau^_k  = inf if q_k >= top_k, else phi^-1(q_k / scale_k)
 *     F^_k    = L^_k (1 - exp(-tau^_k)),       L^_(k+1) = L^_k exp(-tau^_k),   T^ = L^_N
 * Planes are stored as png-light's (8-bit gray, W x H, or W x 2H: low bytes, then high bytes).
 */
#ifndef rafPngDepth_h
#define rafPngDepth_h

#include "rafEncodings.h"
#include "rafJson.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace raf
{
namespace pngdepth
{
inline constexpr const char* Encoding = "png-depth";
inline constexpr double DefaultStep = 0.006;
/// Default zlib level: planes 1.8-3.3 % larger than at level 9 on the real volumes, written
/// 1.5-3x faster (docs/format.md, "png-depth").
inline constexpr int DefaultLevel = 6;
inline constexpr double MinStep = 1e-4;
inline constexpr double MaxStep = 0.1;
/// How far T + sum F may be from 1 for the coding to apply; further, F and T go to png-light.
inline constexpr double SumTolerance = 1e-3;

/// The code curve of an optical depth and its inverse (docs/format.md).
double phi(double t);
double phiInverse(double u);

/// Whether every pixel of F (pixels x bins) and T is an attenuation function.
bool applies(const float* attenuation, const float* transmittance, std::size_t pixels,
  std::size_t bins);

/// Codes (pixels x bins) of an attenuation function at `step`.
std::vector<std::uint16_t> quantize(const float* attenuation, const float* transmittance,
  std::size_t pixels, std::size_t bins, double step);

/// F^ (pixels x bins) and T^ (pixels) of codes (pixels x bins), in double.
void decode(const std::uint16_t* codes, std::size_t pixels, std::size_t bins, double step,
  double* attenuation, double* transmittance);

/// Records of F ("attenuation") and T ("transmittance") in png-depth, their files appended.
std::pair<Json, Json> encode(const float* attenuation, const float* transmittance, int width,
  int height, int bins, const Json& params, EncodedFiles& files);

/// A validated png-depth array record (its PNG headers checked).
std::unique_ptr<ArrayPayload> open(const std::filesystem::path& directory, const Json& record,
  const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where);
}
}

#endif
