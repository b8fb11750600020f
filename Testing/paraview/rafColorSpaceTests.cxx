// The C++ core's colour spaces (Library/Core/rafColorSpace.h) against VTK's own
// vtkColorTransferFunction, for a preset of each colour space and the HSV wrap.
#include "rafColorSpace.h"
#include "rafTransferFunction.h"

#include <vtkColorTransferFunction.h>
#include <vtkNew.h>

#include <gtest/gtest.h>

#include <vector>

namespace
{
struct Case
{
  raf::ColorSpace space;
  bool wrap;
  std::vector<std::array<double, 4>> points;
};

const std::vector<Case> Cases = {
  { raf::ColorSpace::RGB, false, { { 0, 0.1, 0.2, 0.9 }, { 0.4, 0.9, 0.9, 0.2 }, { 1, 0.8, 0.1, 0.1 } } },
  { raf::ColorSpace::HSV, false, { { 0, 0, 0, 1 }, { 0.5, 0, 1, 0 }, { 1, 1, 0, 0 } } },
  { raf::ColorSpace::HSV, true, { { 0, 0.9, 0.1, 0.2 }, { 1, 0.2, 0.1, 0.9 } } },
  { raf::ColorSpace::Lab, false, { { 0, 0.23, 0.299, 0.754 }, { 1, 0.706, 0.016, 0.15 } } },
  { raf::ColorSpace::Diverging, false,
    { { 0, 0.23, 0.299, 0.754 }, { 0.5, 0.865, 0.865, 0.865 }, { 1, 0.706, 0.016, 0.15 } } },
  { raf::ColorSpace::Diverging, false, { { -3, 0.23, 0.299, 0.754 }, { 5, 0.706, 0.016, 0.15 } } },
};
}

TEST(ColorSpace, InterpolatesAsVtkColorTransferFunction)
{
  for (const Case& c : Cases)
  {
    vtkNew<vtkColorTransferFunction> vtk;
    vtk->SetColorSpace(static_cast<int>(c.space));
    vtk->SetHSVWrap(c.wrap ? 1 : 0);
    std::vector<double> xs;
    std::vector<raf::ColorFunction::RGB> rgb;
    for (const auto& p : c.points)
    {
      vtk->AddRGBPoint(p[0], p[1], p[2], p[3]);
      xs.push_back(p[0]);
      rgb.push_back({ p[1], p[2], p[3] });
    }
    const raf::ColorFunction f = raf::ColorFunction::piecewise(xs, rgb, c.space, c.wrap);
    const double lo = xs.front(), hi = xs.back();
    double worst = 0.0, worstSegment = 0.0;
    for (int i = 0; i <= 2000; ++i)
    {
      const double v = lo - 0.1 * (hi - lo) + 1.2 * (hi - lo) * i / 2000.0;
      double want[3];
      vtk->GetColor(v, want);
      const auto got = f.ofValue(v);
      for (int ch = 0; ch < 3; ++ch)
      {
        worst = std::max(worst, std::fabs(got[ch] - want[ch]));
      }
      if (v < lo || v > hi)
      {
        continue; // beyond the ends VTK returns the end colours as given (no round trip)
      }
      // the exact two-point interpolation too
      std::size_t k = 1;
      while (k + 1 < xs.size() && xs[k] < v)
      {
        ++k;
      }
      const double t = std::min(1.0, std::max(0.0, (v - xs[k - 1]) / (xs[k] - xs[k - 1])));
      const auto exact = raf::interpolateColor(c.space, rgb[k - 1], rgb[k], t, c.wrap);
      for (int ch = 0; ch < 3; ++ch)
      {
        worstSegment = std::max(worstSegment, std::fabs(exact[ch] - want[ch]));
      }
    }
    EXPECT_LE(worst, 1.0 / 255.0) << "space " << static_cast<int>(c.space);
    EXPECT_LT(worstSegment, 1e-9) << "space " << static_cast<int>(c.space);
  }
}

TEST(ColorSpace, NamesAndRefusals)
{
  EXPECT_EQ(raf::colorSpaceNamed("diverging"), raf::ColorSpace::Diverging);
  EXPECT_EQ(raf::colorSpaceNamed("Lab"), raf::ColorSpace::Lab);
  EXPECT_THROW(raf::colorSpaceNamed("Step"), std::invalid_argument);
}
