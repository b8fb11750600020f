/**
 * preview.png, the small picture of an entry without a ground-truth image, so that every row of
 * data.csv (the Cinema index) shows one (docs/format.md, "data.csv"); the C++ twin of
 * Python/raf/writer/preview.py.
 *
 * The preview is the unmodulated reconstruction sum_k C(k) F(k) + T B with the default colour
 * map (rafDefaultColormap.h, generated from Python/raf/colormaps.json) sampled at the bin centres
 * (k + 0.5) / N, over a black background, reduced by f = ceil(max(W, H) / 256) with a box filter
 * (blocks of f x f pixels, smaller at the far edges), rounded to 8 bits (halves up).
 */
#ifndef rafPreview_h
#define rafPreview_h

#include <cstdint>
#include <vector>

namespace raf
{
namespace preview
{
/// The longest side of a preview, in pixels.
inline constexpr int MaxSide = 256;

/// The reduction factor of a width x height entry's preview.
int factor(int width, int height);

/// The (N, 3) colours of the default colour map at the centres of `bins` bins, row-major.
std::vector<double> binColours(int bins);

/// The 8-bit RGB preview of F (H x W x N) and T (H x W); `outWidth` and `outHeight` receive its
/// size.
std::vector<std::uint8_t> image(const float* attenuation, const float* transmittance, int width,
  int height, int bins, int& outWidth, int& outHeight);

/// The bytes of preview.png.
std::vector<std::uint8_t> png(
  const float* attenuation, const float* transmittance, int width, int height, int bins);
}
}

#endif
