// The core against Testing/data/test-vectors: cases computed by an independent numpy
// implementation of the conventions page (float64, stored as float32).
#include "rafTestHelpers.h"

#include <gtest/gtest.h>

#include "vtk_nlohmannjson.h"
#include VTK_NLOHMANN_JSON(json.hpp)

#include <cmath>
#include <fstream>

#ifndef RAF_TEST_VECTORS_DIR
#error "RAF_TEST_VECTORS_DIR must name Testing/data/test-vectors"
#endif

namespace
{
using nlohmann::json;

json readJson(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    throw std::runtime_error("cannot open " + path);
  }
  return json::parse(in);
}

raf::Vec3 vec3(const json& j)
{
  return { j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>() };
}

class TestVectors : public ::testing::TestWithParam<std::string>
{
};

TEST_P(TestVectors, MatchesIndependentImplementation)
{
  const std::string dir = RAF_TEST_VECTORS_DIR;
  const std::string name = GetParam();
  const json c = readJson(dir + "/" + name + ".json");

  const json& vol = c.at("volume");
  ASSERT_EQ(vol.at("dtype").get<std::string>(), "float32");
  raftest::Volume v(vol.at("dims").at(0).get<int>(), vol.at("dims").at(1).get<int>(),
    vol.at("dims").at(2).get<int>(), vec3(vol.at("origin")), vec3(vol.at("spacing")));
  v.values = raftest::readFloats(dir + "/" + vol.at("file").get<std::string>());
  ASSERT_EQ(static_cast<std::int64_t>(v.values.size()), v.grid.pointCount());

  const json& cam = c.at("camera");
  raf::CameraSpec spec;
  spec.position = vec3(cam.at("position"));
  spec.focalPoint = vec3(cam.at("focal_point"));
  spec.viewUp = vec3(cam.at("view_up"));
  spec.viewAngle = cam.at("view_angle").get<double>();
  spec.parallelProjection = cam.at("parallel_projection").get<bool>();
  spec.parallelScale = cam.at("parallel_scale").get<double>();
  const int W = c.at("size").at(0).get<int>(), H = c.at("size").at(1).get<int>();
  const int N = c.at("bins").get<int>();

  std::vector<std::array<double, 2>> points;
  for (const auto& p : c.at("opacity"))
  {
    points.push_back({ p.at(0).get<double>(), p.at(1).get<double>() });
  }
  raf::SamplingSettings sampling;
  sampling.sampleDistance = c.at("sample_distance").get<double>();
  sampling.unitDistance = c.at("unit_distance").get<double>();

  const raf::Renderer renderer(raf::RayCamera(spec, W, H), v.block(), sampling,
    raf::OpacityFunction(points));
  const raf::BinSpec bins(N, c.at("range").at(0).get<double>(), c.at("range").at(1).get<double>());
  raf::RafImage img(W, H, N, true, true);
  const std::uint64_t samples = raftest::renderWhole(renderer, bins, img);
  EXPECT_EQ(samples, c.at("samples").get<std::uint64_t>());

  const std::vector<float> F = raftest::readFloats(dir + "/" + name + ".F.f32");
  const std::vector<float> T = raftest::readFloats(dir + "/" + name + ".T.f32");
  const std::vector<float> D = raftest::readFloats(dir + "/" + name + ".D.f32");
  const std::vector<float> Tau = raftest::readFloats(dir + "/" + name + ".Tau.f32");
  ASSERT_EQ(F.size(), img.attenuation.size());
  ASSERT_EQ(T.size(), img.transmittance.size());
  double maxF = 0, maxT = 0, maxD = 0, maxTau = 0;
  for (std::size_t i = 0; i < F.size(); ++i)
  {
    maxF = std::max(maxF, std::abs(double(F[i]) - img.attenuation[i]));
    maxD = std::max(maxD, std::abs(double(D[i]) - img.depthMoment[i]) / std::max(1.0, std::abs(double(D[i]))));
    maxTau = std::max(maxTau, std::abs(double(Tau[i]) - img.opticalDepth[i]) / std::max(1.0, std::abs(double(Tau[i]))));
  }
  for (std::size_t i = 0; i < T.size(); ++i)
  {
    maxT = std::max(maxT, std::abs(double(T[i]) - img.transmittance[i]));
  }
  EXPECT_LT(maxF, 1e-5) << "F";
  EXPECT_LT(maxT, 1e-5) << "T";
  EXPECT_LT(maxD, 1e-5) << "D (relative)";
  EXPECT_LT(maxTau, 1e-5) << "Tau (relative)";
}

INSTANTIATE_TEST_SUITE_P(Copied, TestVectors,
  ::testing::Values("persp_8bins", "parallel_5bins_narrow_range", "persp_inside_16bins_channels"));
}
