// Colour interpolation between two control points as vtkColorTransferFunction does it, without
// VTK: RGB, HSV (VTK's hue in [0, 1); HSVWrap as asked, ParaView's colour maps have it off),
// CIE L*a*b* (sRGB gamma, D65 white 0.9505, 1, 1.089, the result clipped into the RGB cube as
// VTK clips it) and Moreland's Diverging (Msh, a white midpoint between distinct saturated ends).
// The same formulas are in Python/raf/colorspace.py and Web/src/colorspace.ts; tests hold all
// three to VTK's own class.
#ifndef rafColorSpace_h
#define rafColorSpace_h

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace raf
{
enum class ColorSpace
{
  RGB = 0,
  HSV = 1,
  Lab = 2,
  Diverging = 3
};

/// "RGB", "HSV", "Lab", "Diverging" (any case) -> the colour space; throws otherwise.
ColorSpace colorSpaceNamed(const std::string& name);

namespace colorspace
{
using RGB = std::array<double, 3>;

inline RGB rgbToXyz(const RGB& c)
{
  RGB l;
  for (int i = 0; i < 3; ++i)
  {
    l[i] = c[i] > 0.04045 ? std::pow((c[i] + 0.055) / 1.055, 2.4) : c[i] / 12.92;
  }
  return { l[0] * 0.4124 + l[1] * 0.3576 + l[2] * 0.1805,
    l[0] * 0.2126 + l[1] * 0.7152 + l[2] * 0.0722, l[0] * 0.0193 + l[1] * 0.1192 + l[2] * 0.9505 };
}

constexpr double WhiteX = 0.9505, WhiteY = 1.000, WhiteZ = 1.089;

inline RGB xyzToLab(const RGB& xyz)
{
  const double w[3] = { WhiteX, WhiteY, WhiteZ };
  double f[3];
  for (int i = 0; i < 3; ++i)
  {
    const double t = xyz[i] / w[i];
    f[i] = t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0;
  }
  return { 116.0 * f[1] - 16.0, 500.0 * (f[0] - f[1]), 200.0 * (f[1] - f[2]) };
}

inline RGB labToXyz(const RGB& lab)
{
  const double fy = (lab[0] + 16.0) / 116.0;
  const double f[3] = { lab[1] / 500.0 + fy, fy, fy - lab[2] / 200.0 };
  const double w[3] = { WhiteX, WhiteY, WhiteZ };
  RGB out;
  for (int i = 0; i < 3; ++i)
  {
    const double c = f[i] * f[i] * f[i];
    out[i] = (c > 0.008856 ? c : (f[i] - 16.0 / 116.0) / 7.787) * w[i];
  }
  return out;
}

inline RGB xyzToRgb(const RGB& xyz)
{
  const double x = xyz[0], y = xyz[1], z = xyz[2];
  RGB c = { x * 3.2406 + y * -1.5372 + z * -0.4986, x * -0.9689 + y * 1.8758 + z * 0.0415,
    x * 0.0557 + y * -0.2040 + z * 1.0570 };
  for (double& v : c)
  {
    v = v > 0.0031308 ? 1.055 * std::pow(v, 1.0 / 2.4) - 0.055 : 12.92 * v;
  }
  const double top = std::max({ c[0], c[1], c[2] });
  for (double& v : c)
  {
    if (top > 1.0)
    {
      v /= top;
    }
    v = std::max(v, 0.0);
  }
  return c;
}

inline RGB rgbToLab(const RGB& c)
{
  return xyzToLab(rgbToXyz(c));
}

inline RGB labToRgb(const RGB& c)
{
  return xyzToRgb(labToXyz(c));
}

inline RGB rgbToHsv(const RGB& c)
{
  const double cmax = std::max({ c[0], c[1], c[2] }), cmin = std::min({ c[0], c[1], c[2] });
  const double s = cmax > 0.0 ? (cmax - cmin) / cmax : 0.0;
  if (!(s > 0.0))
  {
    return { 0.0, s, cmax };
  }
  const double d = cmax - cmin;
  double h = c[0] == cmax ? (c[1] - c[2]) / d / 6.0
                          : (c[1] == cmax ? 1.0 / 3.0 + (c[2] - c[0]) / d / 6.0
                                          : 2.0 / 3.0 + (c[0] - c[1]) / d / 6.0);
  if (h < 0.0)
  {
    h += 1.0;
  }
  return { h, s, cmax };
}

inline RGB hsvToRgb(const RGB& hsv)
{
  const double h = hsv[0], s = hsv[1], v = hsv[2], six = 1.0 / 6.0;
  RGB c;
  if (h > six && h <= 2 * six)
  {
    c = { (2 * six - h) / six, 1.0, 0.0 };
  }
  else if (h > 2 * six && h <= 0.5)
  {
    c = { 0.0, 1.0, (h - 2 * six) / six };
  }
  else if (h > 0.5 && h <= 4 * six)
  {
    c = { 0.0, (4 * six - h) / six, 1.0 };
  }
  else if (h > 4 * six && h <= 5 * six)
  {
    c = { (h - 4 * six) / six, 0.0, 1.0 };
  }
  else if (h > 5 * six && h <= 1.0)
  {
    c = { 1.0, 0.0, (1.0 - h) / six };
  }
  else
  {
    c = { 1.0, h / six, 0.0 };
  }
  for (double& x : c)
  {
    x = (s * x + (1.0 - s)) * v;
  }
  return c;
}

inline RGB labToMsh(const RGB& lab)
{
  const double M = std::sqrt(lab[0] * lab[0] + lab[1] * lab[1] + lab[2] * lab[2]);
  const double s = M > 0.001 ? std::acos(std::max(-1.0, std::min(1.0, lab[0] / M))) : 0.0;
  const double h = s > 0.001 ? std::atan2(lab[2], lab[1]) : 0.0;
  return { M, s, h };
}

inline RGB mshToLab(const RGB& m)
{
  return { m[0] * std::cos(m[1]), m[0] * std::sin(m[1]) * std::cos(m[2]),
    m[0] * std::sin(m[1]) * std::sin(m[2]) };
}

inline double angleDiff(double a1, double a2)
{
  const double pi = 3.14159265358979323846;
  double d = std::fmod(std::fabs(a1 - a2), 2.0 * pi);
  return d > pi ? 2.0 * pi - d : d;
}

inline double adjustHue(const RGB& msh, double unsatM)
{
  const double pi = 3.14159265358979323846;
  if (msh[0] >= unsatM - 0.1)
  {
    return msh[2];
  }
  const double spin =
    msh[1] * std::sqrt(unsatM * unsatM - msh[0] * msh[0]) / (msh[0] * std::sin(msh[1]));
  return msh[2] > -0.3 * pi ? msh[2] + spin : msh[2] - spin;
}

inline RGB diverging(const RGB& c1, const RGB& c2, double t)
{
  const double pi = 3.14159265358979323846;
  RGB m1 = labToMsh(rgbToLab(c1)), m2 = labToMsh(rgbToLab(c2));
  if (m1[1] > 0.05 && m2[1] > 0.05 && angleDiff(m1[2], m2[2]) > 0.33 * pi)
  {
    const double mid = std::max({ m1[0], m2[0], 88.0 });
    if (t < 0.5)
    {
      m2 = { mid, 0.0, 0.0 };
      t = 2.0 * t;
    }
    else
    {
      m1 = { mid, 0.0, 0.0 };
      t = 2.0 * t - 1.0;
    }
  }
  if (m1[1] < 0.05 && m2[1] > 0.05)
  {
    m1[2] = adjustHue(m2, m1[0]);
  }
  else if (m2[1] < 0.05 && m1[1] > 0.05)
  {
    m2[2] = adjustHue(m1, m2[0]);
  }
  RGB m;
  for (int i = 0; i < 3; ++i)
  {
    m[i] = (1.0 - t) * m1[i] + t * m2[i];
  }
  return labToRgb(mshToLab(m));
}
}

/// Colour at fraction t in [0, 1] between c1 and c2, interpolated in `space`.
inline std::array<double, 3> interpolateColor(ColorSpace space, const std::array<double, 3>& c1,
  const std::array<double, 3>& c2, double t, bool hsvWrap = false)
{
  using namespace colorspace;
  auto lerp = [t](const RGB& a, const RGB& b)
  {
    return RGB{ (1 - t) * a[0] + t * b[0], (1 - t) * a[1] + t * b[1], (1 - t) * a[2] + t * b[2] };
  };
  switch (space)
  {
    case ColorSpace::RGB:
      return lerp(c1, c2);
    case ColorSpace::HSV:
    {
      RGB h1 = rgbToHsv(c1), h2 = rgbToHsv(c2);
      if (hsvWrap && std::fabs(h1[0] - h2[0]) > 0.5)
      {
        (h1[0] > h2[0] ? h1[0] : h2[0]) -= 1.0;
      }
      RGB h = lerp(h1, h2);
      if (h[0] < 0.0)
      {
        h[0] += 1.0;
      }
      return hsvToRgb(h);
    }
    case ColorSpace::Lab:
      return labToRgb(lerp(rgbToLab(c1), rgbToLab(c2)));
    default:
      return diverging(c1, c2, t);
  }
}
}

#endif
