#include "rafPreview.h"

#include "rafDefaultColormap.h"
#include "rafPng.h"

#include <algorithm>
#include <cmath>

namespace raf
{
namespace preview
{
int factor(int width, int height)
{
  const int side = std::max(width, height);
  return std::max(1, (side + MaxSide - 1) / MaxSide);
}

std::vector<double> binColours(int bins)
{
  // Linear interpolation in RGB between the table's points, constant beyond its ends (numpy's
  // interp, which raf.sample_colors uses).
  const double* p = DefaultColormapPoints;
  const int n = DefaultColormapPointCount;
  std::vector<double> out(3 * static_cast<std::size_t>(bins));
  for (int k = 0; k < bins; ++k)
  {
    const double x = (k + 0.5) / bins;
    int i = 1;
    while (i < n - 1 && p[4 * i] < x)
    {
      ++i;
    }
    const double x0 = p[4 * (i - 1)], x1 = p[4 * i];
    double t = x1 > x0 ? (x - x0) / (x1 - x0) : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    for (int c = 0; c < 3; ++c)
    {
      const double a = p[4 * (i - 1) + 1 + c], b = p[4 * i + 1 + c];
      out[3 * static_cast<std::size_t>(k) + c] = a + t * (b - a);
    }
  }
  return out;
}

std::vector<std::uint8_t> image(const float* attenuation, const float* transmittance, int width,
  int height, int bins, int& outWidth, int& outHeight)
{
  const int f = factor(width, height);
  outWidth = (width + f - 1) / f;
  outHeight = (height + f - 1) / f;
  const std::vector<double> colours = binColours(bins);
  const double background[3] = { 0.0, 0.0, 0.0 };
  std::vector<double> sums(3 * static_cast<std::size_t>(outWidth) * outHeight, 0.0);
  for (int y = 0; y < height; ++y)
  {
    for (int x = 0; x < width; ++x)
    {
      const std::size_t p = static_cast<std::size_t>(y) * width + x;
      double rgb[3];
      for (int c = 0; c < 3; ++c)
      {
        rgb[c] = static_cast<double>(transmittance[p]) * background[c];
      }
      const float* F = attenuation + p * static_cast<std::size_t>(bins);
      for (int k = 0; k < bins; ++k)
      {
        const double v = F[k];
        for (int c = 0; c < 3; ++c)
        {
          rgb[c] += v * colours[3 * static_cast<std::size_t>(k) + c];
        }
      }
      double* s = sums.data() + 3 * (static_cast<std::size_t>(y / f) * outWidth + x / f);
      for (int c = 0; c < 3; ++c)
      {
        s[c] += rgb[c];
      }
    }
  }
  std::vector<std::uint8_t> out(sums.size());
  for (int j = 0; j < outHeight; ++j)
  {
    const int rows = std::min(f, height - j * f);
    for (int i = 0; i < outWidth; ++i)
    {
      const int cols = std::min(f, width - i * f);
      const std::size_t o = 3 * (static_cast<std::size_t>(j) * outWidth + i);
      for (int c = 0; c < 3; ++c)
      {
        const double v = sums[o + c] / (static_cast<double>(rows) * cols);
        out[o + c] = static_cast<std::uint8_t>(std::floor(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5));
      }
    }
  }
  return out;
}

std::vector<std::uint8_t> png(
  const float* attenuation, const float* transmittance, int width, int height, int bins)
{
  int w = 0, h = 0;
  const std::vector<std::uint8_t> rgb = image(attenuation, transmittance, width, height, bins, w, h);
  return encodeRgb8Png(rgb.data(), w, h, 9);
}
}
}
