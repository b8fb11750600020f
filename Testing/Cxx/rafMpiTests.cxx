// The distributed computation under MPI against the serial result of the same volume: random k-d
// decompositions with uneven blocks that share their boundary points or do not (then the
// boundary exchange runs), ranks without data, cameras from several sides and between the
// blocks' planes, RAF with both channels and DVR, for 2-3 swap, direct send and gather, one
// configuration with synchronous sends. Run by CTest with 1 to 8 processes.
#include "rafDistributedRaf.h"
#include "rafImage.h"
#include "rafMpiCompositor.h"
#include "rafMpiErrors.h"
#include "rafPieceLayout.h"
#include "rafScalarField.h"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace
{
int Rank = 0, Size = 1;

struct Volume
{
  int dims[3] = { 23, 19, 17 };
  double origin[3] = { -1.0, 0.5, 2.0 };
  double spacing[3] = { 0.11, 0.13, 0.12 };
  std::vector<float> values;
  Volume()
  {
    values.resize(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
    for (int k = 0; k < dims[2]; ++k)
      for (int j = 0; j < dims[1]; ++j)
        for (int i = 0; i < dims[0]; ++i)
        {
          const double x = origin[0] + spacing[0] * i, y = origin[1] + spacing[1] * j,
                       z = origin[2] + spacing[2] * k;
          values[i + static_cast<std::size_t>(dims[0]) * (j + static_cast<std::size_t>(dims[1]) * k)] =
            static_cast<float>(std::sin(1.7 * x) * std::cos(1.3 * y) + 0.6 * (z - 3) + 0.3 * x * y);
        }
  }
  raf::Extent whole() const { return { 0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1 }; }
  std::vector<float> sub(const raf::Extent& e) const
  {
    std::vector<float> out;
    for (int k = e[4]; k <= e[5]; ++k)
      for (int j = e[2]; j <= e[3]; ++j)
        for (int i = e[0]; i <= e[1]; ++i)
        {
          out.push_back(values[i + static_cast<std::size_t>(dims[0]) * (j + static_cast<std::size_t>(dims[1]) * k)]);
        }
    return out;
  }
  /// A block of this volume that holds no points (an empty rank).
  raf::LocalBlock emptyBlock() const
  {
    raf::LocalBlock b;
    b.type = raf::ScalarType::Float32;
    b.whole = whole();
    for (int a = 0; a < 3; ++a)
    {
      b.grid.origin[a] = origin[a];
      b.grid.spacing[a] = spacing[a];
    }
    b.empty = true;
    return b;
  }
  /// The block of extent e; its values are copied into `storage`, which must outlive it.
  raf::LocalBlock block(const raf::Extent& e, std::vector<float>& storage) const
  {
    raf::LocalBlock b = emptyBlock();
    b.empty = false;
    storage = sub(e);
    b.values = storage.data();
    std::copy(e.begin(), e.end(), b.grid.extent);
    return b;
  }
  /// The whole volume as one block (the serial reference).
  raf::LocalBlock wholeBlock() const
  {
    raf::LocalBlock b = emptyBlock();
    b.empty = false;
    b.values = values.data();
    const raf::Extent e = whole();
    std::copy(e.begin(), e.end(), b.grid.extent);
    return b;
  }
};

/// A random k-d decomposition of the points into `blocks` boxes. shared: neighbours share the
/// boundary layer of points (ParaView pieces); otherwise each point is in exactly one block.
std::vector<raf::Extent> decompose(const raf::Extent& whole, int blocks, bool shared, unsigned seed)
{
  std::mt19937 rng(seed);
  std::vector<raf::Extent> out{ whole };
  while (static_cast<int>(out.size()) < blocks)
  {
    // Split the block with the most points along its longest axis at a random place.
    std::size_t pick = 0;
    long best = -1;
    for (std::size_t b = 0; b < out.size(); ++b)
    {
      long n = 1;
      for (int a = 0; a < 3; ++a)
      {
        n *= out[b][2 * a + 1] - out[b][2 * a] + 1;
      }
      if (n > best)
      {
        best = n;
        pick = b;
      }
    }
    raf::Extent e = out[pick];
    int axis = 0;
    for (int a = 1; a < 3; ++a)
    {
      if (e[2 * a + 1] - e[2 * a] > e[2 * axis + 1] - e[2 * axis])
      {
        axis = a;
      }
    }
    const int lo = e[2 * axis], hi = e[2 * axis + 1];
    if (hi - lo < 3)
    {
      break;
    }
    std::uniform_int_distribution<int> cutAt(lo + 1, hi - 1);
    const int cut = cutAt(rng);
    raf::Extent a = e, b = e;
    a[2 * axis + 1] = shared ? cut : cut - 1;
    b[2 * axis] = cut;
    out[pick] = a;
    out.push_back(b);
  }
  return out;
}

struct Case
{
  const char* name;
  bool shared;
  int emptyRanks; ///< ranks left without data (when there are enough ranks)
  raf::CameraSpec camera;
  raf::CompositeStrategy strategy;
  bool dvr = false;
  bool synchronous = false;
  int overlap = 0;       ///< cells each piece reaches into its neighbours (ghost layers)
  int piecesPerRank = 1; ///< each rank's part split again into this many adjacent pieces
};

/// `e` grown by `cells` on every side, inside `whole`.
raf::Extent grow(raf::Extent e, const raf::Extent& whole, int cells)
{
  for (int a = 0; a < 3; ++a)
  {
    e[2 * a] = std::max(whole[2 * a], e[2 * a] - cells);
    e[2 * a + 1] = std::min(whole[2 * a + 1], e[2 * a + 1] + cells);
  }
  return e;
}

raf::CameraSpec perspective(raf::Vec3 eye, raf::Vec3 focal, raf::Vec3 up, double angle = 35)
{
  raf::CameraSpec c;
  c.position = eye;
  c.focalPoint = focal;
  c.viewUp = up;
  c.viewAngle = angle;
  return c;
}

raf::CameraSpec parallel(raf::Vec3 eye, raf::Vec3 focal, raf::Vec3 up, double scale)
{
  raf::CameraSpec c = perspective(eye, focal, up);
  c.parallelProjection = true;
  c.parallelScale = scale;
  return c;
}

raf::RafRequest request(const Case& c)
{
  raf::RafRequest r;
  r.dvr = c.dvr;
  r.bins = 7;
  r.customRange = true;
  r.range[0] = -2.4;
  r.range[1] = 3.9;
  r.width = 29;
  r.height = 21;
  r.explicitCamera = true;
  r.camera = c.camera;
  r.sampleDistance = 0.037;
  r.unitDistance = 0.5;
  r.opacity = { { -2.0, 0.0 }, { 0.0, 0.15 }, { 1.5, 0.6 } };
  r.depthMoment = !c.dvr;
  r.opticalDepth = !c.dvr;
  r.opticalDepthMoments = !c.dvr;
  r.colorX = { -2.0, 1.0, 3.0 };
  r.colorRGB = { { 0.1, 0.2, 0.9 }, { 0.9, 0.9, 0.1 }, { 0.8, 0.1, 0.1 } };
  r.strategy = c.strategy;
  r.synchronousSends = c.synchronous;
  return r;
}

double maxDiff(const std::vector<float>& a, const std::vector<float>& b, std::size_t from,
  std::size_t count)
{
  double m = 0;
  for (std::size_t i = 0; i < count; ++i)
  {
    m = std::max(m, std::abs(double(a[from + i]) - double(b[i])) / std::max(1.0, std::abs(double(a[from + i]))));
  }
  return m;
}

void runCase(const Case& c, unsigned seed)
{
  const Volume vol;
  const raf::RafRequest req = request(c);
  // The serial result, on every rank: the whole volume on one process.
  const raf::LocalBlock whole = vol.wholeBlock();
  const raf::Extent we = vol.whole();
  const raf::RafResult serial =
    raf::computeDistributedRaf(MPI_COMM_NULL, whole, req, raf::threadPool(1));

  // The distributed result.
  const int empties = Size > c.emptyRanks + 1 ? c.emptyRanks : 0;
  const std::vector<raf::Extent> parts = decompose(we, Size - empties, c.shared, seed);
  // Empty ranks are spread: the last `empties` ranks hold nothing. A rank's part may be split
  // again into adjacent pieces, and every piece may reach `overlap` cells into its neighbours.
  std::vector<raf::Extent> pieces;
  if (Rank < static_cast<int>(parts.size()))
  {
    pieces = c.piecesPerRank > 1
      ? decompose(parts[static_cast<std::size_t>(Rank)], c.piecesPerRank, c.shared, seed + 100u * static_cast<unsigned>(Rank))
      : std::vector<raf::Extent>{ parts[static_cast<std::size_t>(Rank)] };
  }
  // Ghost layers thinner than the pieces (as simulations and ParaView make them): with a
  // random decomposition into very thin pieces the layers are left out for this rank count.
  int thinnest = 1 << 20;
  for (const raf::Extent& e : pieces)
  {
    for (int a = 0; a < 3; ++a)
    {
      thinnest = std::min(thinnest, e[2 * a + 1] - e[2 * a]);
    }
  }
  int globalThinnest = thinnest;
  MPI_Allreduce(&thinnest, &globalThinnest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  const int overlap = globalThinnest >= 2 * c.overlap + 2 ? c.overlap : 0;
  std::vector<std::vector<float>> values(pieces.size());
  std::vector<raf::LocalBlock> mine(std::max<std::size_t>(1, pieces.size()));
  for (std::size_t p = 0; p < mine.size(); ++p)
  {
    mine[p] = p < pieces.size() ? vol.block(grow(pieces[p], we, overlap), values[p]) : vol.emptyBlock();
  }
  const raf::RafResult got = raf::computeDistributedRaf(MPI_COMM_WORLD, mine, req, raf::threadPool(2));

  const raf::RowSpan rows = got.piece.rows;
  const std::size_t N = c.dvr ? 3 : req.bins;
  const std::size_t W = static_cast<std::size_t>(req.width);
  const std::size_t at = static_cast<std::size_t>(rows.begin) * W;
  const std::size_t px = static_cast<std::size_t>(rows.size()) * W;
  EXPECT_LT(maxDiff(serial.piece.image.attenuation, got.piece.image.attenuation, at * N, px * N), 1e-5) << c.name;
  EXPECT_LT(maxDiff(serial.piece.image.transmittance, got.piece.image.transmittance, at, px), 1e-5) << c.name;
  if (!c.dvr)
  {
    EXPECT_LT(maxDiff(serial.piece.image.depthMoment, got.piece.image.depthMoment, at * N, px * N), 1e-5) << c.name;
    EXPECT_LT(maxDiff(serial.piece.image.opticalDepth, got.piece.image.opticalDepth, at * N, px * N), 1e-5) << c.name;
    // the optical-depth moments add over the ranks like Tau, from the same origin
    EXPECT_EQ(got.momentOrigin, serial.momentOrigin) << c.name;
    ASSERT_EQ(got.piece.image.moment1.size(), px * N) << c.name;
    EXPECT_LT(maxDiff(serial.piece.image.moment1, got.piece.image.moment1, at * N, px * N), 1e-5) << c.name;
    EXPECT_LT(maxDiff(serial.piece.image.moment2, got.piece.image.moment2, at * N, px * N), 1e-5) << c.name;
    const auto positive = [](const std::vector<float>& v)
    { return std::count_if(v.begin(), v.end(), [](float x) { return x > 0.0f; }); };
    EXPECT_GT(positive(serial.piece.image.moment1), 0) << c.name;
  }
  // No sample lost or counted twice at a seam, and every row is somewhere.
  EXPECT_EQ(got.totalSamples, serial.totalSamples) << c.name;
  int held = rows.size(), all = 0;
  MPI_Allreduce(&held, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(all, req.height) << c.name;
  if (Size > 1 && Size - empties > 1)
  {
    EXPECT_EQ(got.exchanged, !c.shared && overlap == 0) << c.name;
  }
}

const raf::Vec3 Center{ 0.2, 1.7, 3.0 };

class Distributed : public ::testing::TestWithParam<raf::CompositeStrategy>
{
};

TEST_P(Distributed, SharedPiecesPerspective)
{
  runCase({ "shared, perspective", true, 0, perspective({ 4.0, 5.0, 9.0 }, Center, { 0, 1, 0 }), GetParam() }, 11);
}

TEST_P(Distributed, DisjointBlocksParallelFromBelow)
{
  runCase({ "disjoint, parallel from below", false, 0,
            parallel({ 0.4, -6.0, 3.2 }, Center, { 0.3, 0, 1 }, 1.6), GetParam() }, 12);
}

TEST_P(Distributed, DisjointWithEmptyRanksEyeBetweenPlanes)
{
  // The eye sits inside the volume, between the blocks' planes.
  runCase({ "disjoint, empty ranks, eye inside", false, 2,
            perspective({ 0.15, 1.63, 2.9 }, { 1.0, 2.0, 3.5 }, { 0, 0, 1 }, 70), GetParam() }, 13);
}

TEST_P(Distributed, SharedWithEmptyRankFromTheSide)
{
  runCase({ "shared, empty rank, side", true, 1, perspective({ -7.0, 1.2, 2.5 }, Center, { 0, 1, 0 }), GetParam() }, 14);
}

TEST_P(Distributed, OverlapByOneCellLikeParaViewsImageExample)
{
  Case c{ "overlap by one cell", true, 0, perspective({ 4.0, 5.0, 9.0 }, Center, { 0, 1, 0 }), GetParam() };
  c.overlap = 1;
  runCase(c, 16);
}

TEST_P(Distributed, DisjointOverlappingByTwoCellsWithEmptyRank)
{
  Case c{ "disjoint grown by two cells", false, 1, parallel({ 0.4, -6.0, 3.2 }, Center, { 0.3, 0, 1 }, 1.6), GetParam() };
  c.overlap = 2;
  runCase(c, 17);
}

TEST_P(Distributed, SeveralPiecesPerRankDisjoint)
{
  Case c{ "three disjoint pieces per rank", false, 1, perspective({ -7.0, 1.2, 2.5 }, Center, { 0, 1, 0 }), GetParam() };
  c.piecesPerRank = 3;
  runCase(c, 18);
}

TEST_P(Distributed, SeveralOverlappingPiecesPerRank)
{
  Case c{ "two overlapping pieces per rank", true, 0, perspective({ 3.0, -4.0, 8.0 }, Center, { 0, 0, 1 }), GetParam() };
  c.piecesPerRank = 2;
  c.overlap = 1;
  runCase(c, 19);
}

TEST_P(Distributed, GroundTruthDvr)
{
  Case c{ "dvr", false, 0, perspective({ 3.0, -4.0, 8.0 }, Center, { 0, 0, 1 }), GetParam() };
  c.dvr = true;
  runCase(c, 15);
}

INSTANTIATE_TEST_SUITE_P(AllStrategies, Distributed,
  ::testing::Values(raf::CompositeStrategy::TwoThreeSwap, raf::CompositeStrategy::DirectSend,
    raf::CompositeStrategy::Gather),
  [](const ::testing::TestParamInfo<raf::CompositeStrategy>& i)
  {
    return std::string(i.param == raf::CompositeStrategy::TwoThreeSwap ? "TwoThreeSwap"
        : i.param == raf::CompositeStrategy::DirectSend                ? "DirectSend"
                                                                       : "Gather");
  });

// Depth layers (docs/conventions.md item 16) over 1-8 ranks: each layer composited over the
// ranks equals the serial layer, the layers composed front to back equal the unlayered serial RAF
// within 1e-6, and the whole ray's RAF of a layered run is the unlayered run's.
void runLayeredCase(const raf::CameraSpec& camera, bool shared, int layers, unsigned seed)
{
  const Volume vol;
  Case c{ "layered", shared, 0, camera, raf::CompositeStrategy::TwoThreeSwap };
  raf::RafRequest plainReq = request(c);
  raf::RafRequest req = plainReq;
  req.depthLayers = layers;
  const raf::LocalBlock whole = vol.wholeBlock();
  const raf::Extent we = vol.whole();
  const raf::RafResult plain = raf::computeDistributedRaf(MPI_COMM_NULL, whole, plainReq, raf::threadPool(1));
  const raf::RafResult serial = raf::computeDistributedRaf(MPI_COMM_NULL, whole, req, raf::threadPool(1));
  ASSERT_EQ(serial.layers.size(), static_cast<std::size_t>(layers));
  ASSERT_EQ(serial.layerBoundaries.size(), static_cast<std::size_t>(layers + 1));
  EXPECT_EQ(serial.piece.image.attenuation, plain.piece.image.attenuation);
  EXPECT_EQ(serial.piece.image.transmittance, plain.piece.image.transmittance);
  EXPECT_EQ(serial.piece.image.depthMoment, plain.piece.image.depthMoment);
  EXPECT_EQ(serial.piece.image.opticalDepth, plain.piece.image.opticalDepth);
  EXPECT_EQ(serial.piece.image.moment1, plain.piece.image.moment1);
  EXPECT_EQ(serial.piece.image.moment2, plain.piece.image.moment2);
  EXPECT_TRUE(plain.layers.empty() && plain.layerBoundaries.empty());

  const std::vector<raf::Extent> parts = decompose(we, Size, shared, seed);
  std::vector<float> values;
  const raf::LocalBlock mine = Rank < static_cast<int>(parts.size())
    ? vol.block(parts[static_cast<std::size_t>(Rank)], values)
    : vol.emptyBlock();
  const raf::RafResult got = raf::computeDistributedRaf(MPI_COMM_WORLD, mine, req, raf::threadPool(2));
  ASSERT_EQ(got.layers.size(), static_cast<std::size_t>(layers));
  EXPECT_EQ(got.layerBoundaries, serial.layerBoundaries);
  const raf::RowSpan rows = got.piece.rows;
  const std::size_t N = static_cast<std::size_t>(req.bins), W = static_cast<std::size_t>(req.width);
  const std::size_t at = static_cast<std::size_t>(rows.begin) * W, px = static_cast<std::size_t>(rows.size()) * W;
  raf::RafImage composed(req.width, rows.size(), req.bins, true, true, true);
  for (int l = 0; l < layers; ++l)
  {
    const raf::RafPiece& gl = got.layers[static_cast<std::size_t>(l)];
    const raf::RafImage& sl = serial.layers[static_cast<std::size_t>(l)].image;
    EXPECT_EQ(gl.rows.begin, rows.begin);
    EXPECT_EQ(gl.rows.end, rows.end);
    EXPECT_LT(maxDiff(sl.attenuation, gl.image.attenuation, at * N, px * N), 1e-6) << "layer " << l;
    EXPECT_LT(maxDiff(sl.transmittance, gl.image.transmittance, at, px), 1e-6) << "layer " << l;
    EXPECT_LT(maxDiff(sl.depthMoment, gl.image.depthMoment, at * N, px * N), 1e-6) << "layer " << l;
    EXPECT_LT(maxDiff(sl.opticalDepth, gl.image.opticalDepth, at * N, px * N), 1e-6) << "layer " << l;
    EXPECT_LT(maxDiff(sl.moment1, gl.image.moment1, at * N, px * N), 1e-6) << "layer " << l;
    EXPECT_LT(maxDiff(sl.moment2, gl.image.moment2, at * N, px * N), 1e-6) << "layer " << l;
    raf::compositeOver(composed, gl.image);
  }
  // the layers composed to one: the unlayered serial RAF
  EXPECT_LT(maxDiff(plain.piece.image.attenuation, composed.attenuation, at * N, px * N), 1e-6);
  EXPECT_LT(maxDiff(plain.piece.image.transmittance, composed.transmittance, at, px), 1e-6);
  EXPECT_LT(maxDiff(plain.piece.image.depthMoment, composed.depthMoment, at * N, px * N), 1e-6);
  EXPECT_LT(maxDiff(plain.piece.image.opticalDepth, composed.opticalDepth, at * N, px * N), 1e-6);
  EXPECT_LT(maxDiff(plain.piece.image.moment1, composed.moment1, at * N, px * N), 1e-6);
  EXPECT_LT(maxDiff(plain.piece.image.moment2, composed.moment2, at * N, px * N), 1e-6);
  EXPECT_LT(maxDiff(plain.piece.image.attenuation, got.piece.image.attenuation, at * N, px * N), 1e-6);
  EXPECT_EQ(got.totalSamples, plain.totalSamples);
  // at least two layers hold samples somewhere (the slabs do split the rays)
  int used = 0;
  for (const raf::RafPiece& l : serial.layers)
  {
    used += std::any_of(l.image.transmittance.begin(), l.image.transmittance.end(),
      [](float t) { return t < 0.999f; }) ? 1 : 0;
  }
  EXPECT_GE(used, 2);
}

TEST(DepthLayers, PerspectiveSharedPiecesFourLayers)
{
  runLayeredCase(perspective({ 4.0, 5.0, 9.0 }, Center, { 0, 1, 0 }), true, 4, 31);
}

TEST(DepthLayers, ParallelDisjointBlocksThreeLayers)
{
  runLayeredCase(parallel({ 0.4, -6.0, 3.2 }, Center, { 0.3, 0, 1 }, 1.6), false, 3, 32);
}

TEST(DepthLayers, EyeInsideTheVolumeEightLayers)
{
  runLayeredCase(perspective({ 0.15, 1.63, 2.9 }, { 1.0, 2.0, 3.5 }, { 0, 0, 1 }, 70), false, 8, 33);
}

// The compositor on its own, one object reused for several calls (buffers kept), against the
// serial composition of every rank's image: synthetic IAFs with scattered identity pixels and
// runs (the run-length encoding), identity outside a per-rank valid rectangle, a shuffled
// visibility order, all strategies, with and without the optional channels.
// With `dense`, the rectangle spans the whole width and few of its pixels are the identity, so
// the compositor sends its rows straight from the image.
raf::RafImage syntheticIaf(int W, int H, int N, bool channels, int rank, unsigned seed,
  raf::PixelRect& valid, bool dense = false)
{
  std::mt19937 rng(seed * 131 + static_cast<unsigned>(rank));
  std::uniform_int_distribution<int> xs(0, W - 1), ys(0, H - 1);
  int x0 = xs(rng), x1 = xs(rng), y0 = ys(rng), y1 = ys(rng);
  if (dense)
  {
    x0 = 0;
    x1 = W - 1;
  }
  valid = { std::min(x0, x1), std::max(x0, x1) + 1, std::min(y0, y1), std::max(y0, y1) + 1 };
  raf::RafImage img(W, H, N, channels, channels);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int y = valid.y0; y < valid.y1; ++y)
  {
    for (int x = valid.x0; x < valid.x1; ++x)
    {
      // identity in stripes and at random: gaps of every length around MinGap
      if (dense ? u(rng) < 0.05 : ((x / 5 + y) % 7 == 0 || u(rng) < 0.3))
      {
        continue;
      }
      const std::size_t p = static_cast<std::size_t>(y) * W + x;
      double T = 1.0;
      for (int k = 0; k < N; ++k)
      {
        const double a = u(rng) < 0.5 ? 0.0 : 0.2 * u(rng);
        img.attenuation[p * N + k] = static_cast<float>(a * T);
        if (channels)
        {
          img.depthMoment[p * N + k] = static_cast<float>(a * T * (1 + 3 * u(rng)));
          img.opticalDepth[p * N + k] = static_cast<float>(-std::log(1.0 - a));
        }
        T *= 1.0 - a;
      }
      img.transmittance[p] = static_cast<float>(T);
    }
  }
  return img;
}

TEST(Compositor, ReusedObjectEqualsSerialComposition)
{
  raf::MpiCompositor compositor(MPI_COMM_WORLD);
  int call = 0;
  // chunks of the default size (larger than these images: one piece per transfer), of one row,
  // of a few rows (pieces that start inside the valid rectangle and transfers whose rows begin
  // inside a chunk), and no chunking
  for (std::size_t chunk : { raf::MpiCompositor::DefaultChunkBytes, std::size_t(1),
         std::size_t(3000), std::size_t(0) })
  for (raf::CompositeStrategy strategy : { raf::CompositeStrategy::TwoThreeSwap,
         raf::CompositeStrategy::DirectSend, raf::CompositeStrategy::Gather })
  {
    compositor.SetChunkBytes(chunk);
    for (int variant = 0; variant < 5; ++variant, ++call)
    {
      const int W = 37 + 13 * variant, H = 29 + 5 * variant, N = variant == 1 ? 1 : 5 + variant;
      const bool channels = variant != 0 && variant != 3;
      const bool dense = variant >= 3;
      std::vector<int> order(static_cast<std::size_t>(Size));
      for (int q = 0; q < Size; ++q)
      {
        order[static_cast<std::size_t>(q)] = q;
      }
      std::shuffle(order.begin(), order.end(), std::mt19937(static_cast<unsigned>(call)));
      // the serial answer, from every rank's image
      raf::RafImage serial(W, H, N, channels, channels);
      for (int q = 0; q < Size; ++q)
      {
        raf::PixelRect v;
        raf::compositeOver(serial,
          syntheticIaf(W, H, N, channels, order[static_cast<std::size_t>(q)], static_cast<unsigned>(call), v, dense));
      }
      raf::PixelRect valid;
      raf::RafImage mine = syntheticIaf(W, H, N, channels, Rank, static_cast<unsigned>(call), valid, dense);
      const raf::CompositeSchedule schedule(strategy, Size, H);
      const raf::RafPiece piece = compositor.composite(schedule, order, std::move(mine), valid);
      ASSERT_EQ(piece.image.height, piece.rows.size());
      double worst = 0;
      for (int y = piece.rows.begin; y < piece.rows.end; ++y)
      {
        for (int x = 0; x < W; ++x)
        {
          const std::size_t p = static_cast<std::size_t>(y) * W + x;
          const std::size_t l = static_cast<std::size_t>(y - piece.rows.begin) * W + x;
          worst = std::max(worst, double(std::abs(serial.transmittance[p] - piece.image.transmittance[l])));
          for (int k = 0; k < N; ++k)
          {
            worst = std::max(worst, double(std::abs(serial.attenuation[p * N + k] - piece.image.attenuation[l * N + k])));
            if (channels)
            {
              worst = std::max(worst, double(std::abs(serial.depthMoment[p * N + k] - piece.image.depthMoment[l * N + k])));
              worst = std::max(worst, double(std::abs(serial.opticalDepth[p * N + k] - piece.image.opticalDepth[l * N + k])));
            }
          }
        }
      }
      EXPECT_LT(worst, 1e-5) << raf::strategyName(strategy) << " call " << call << " chunk " << chunk;
      int rows = piece.rows.size(), total = 0;
      MPI_Allreduce(&rows, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
      EXPECT_EQ(total, H);
    }
  }
}

// Every exchange with synchronous sends: a schedule that relied on buffering would hang here
// (CTest's timeout turns that into a failure).
TEST(DistributedDeadlock, SynchronousSends)
{
  Case c{ "synchronous sends", false, 0, perspective({ 4.0, 5.0, 9.0 }, Center, { 0, 1, 0 }),
    raf::CompositeStrategy::TwoThreeSwap };
  c.synchronous = true;
  runCase(c, 21);
  c.strategy = raf::CompositeStrategy::DirectSend;
  runCase(c, 22);
}

// One rank with bad input: every rank fails with the same message naming it; nobody hangs.
TEST(DistributedErrors, OneBadRankFailsEveryRank)
{
  const Volume vol;
  Case c{ "error", true, 0, perspective({ 4.0, 5.0, 9.0 }, Center, { 0, 1, 0 }),
    raf::CompositeStrategy::TwoThreeSwap };
  raf::RafRequest req = request(c);
  const std::vector<raf::Extent> parts = decompose(vol.whole(), Size, true, 5);
  std::vector<float> values;
  raf::LocalBlock mine = vol.block(parts[static_cast<std::size_t>(Rank)], values);
  const int bad = Size - 1;
  if (Rank == bad)
  {
    mine.values = nullptr; // "the block has no scalar values"
  }
  try
  {
    raf::computeDistributedRaf(MPI_COMM_WORLD, mine, req, raf::threadPool(1));
    FAIL() << "expected every rank to fail";
  }
  catch (const std::exception& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("no scalar values"), std::string::npos) << what;
    if (Size > 1)
    {
      EXPECT_NE(what.find("rank " + std::to_string(bad)), std::string::npos) << what;
    }
  }
}
}

// The layout diagnosis, on extents alone: the kind of problem, the ranks and their extents.
namespace
{
raf::LayoutProblem problemOf(const std::vector<raf::Piece>& pieces, const raf::Extent& whole, std::string& what)
{
  try
  {
    raf::ownPieces(pieces, whole);
  }
  catch (const raf::LayoutError& e)
  {
    what = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "expected a layout error";
  return raf::LayoutProblem::NotABox;
}
}

TEST(PieceLayout, OwnersTileTheWholeExtent)
{
  const raf::Extent whole{ 0, 70, 0, 9, 0, 9 };
  // ParaView's legacy image example: every piece but the last holds one extra point layer.
  const raf::PieceOwnership o = raf::ownPieces(
    { { 0, { 0, 36, 0, 9, 0, 9 } }, { 1, { 35, 70, 0, 9, 0, 9 } } }, whole);
  EXPECT_EQ(o.owner[0], (raf::Extent{ 0, 35, 0, 9, 0, 9 }));
  EXPECT_EQ(o.owner[1], (raf::Extent{ 35, 70, 0, 9, 0, 9 }));
  EXPECT_FALSE(o.needsExchange);
  // Disjoint points: the lower block owns the cells up to its neighbour's first points.
  const raf::PieceOwnership d = raf::ownPieces(
    { { 0, { 0, 34, 0, 9, 0, 9 } }, { 1, { 35, 70, 0, 9, 0, 9 } } }, whole);
  EXPECT_EQ(d.owner[0], (raf::Extent{ 0, 35, 0, 9, 0, 9 }));
  EXPECT_TRUE(d.needsExchange);
}

TEST(PieceLayout, TypedDiagnosisNamesRanksAndExtents)
{
  const raf::Extent whole{ 0, 20, 0, 9, 0, 9 };
  std::string what;
  EXPECT_EQ(problemOf({ { 0, { 0, 10, 0, 9, 0, 9 } }, { 3, { 0, 10, 0, 9, 0, 9 } }, { 1, { 10, 20, 0, 9, 0, 9 } } }, whole, what),
    raf::LayoutProblem::Overlap);
  EXPECT_EQ(what.rfind("overlap: ", 0), 0u) << what;
  EXPECT_NE(what.find("rank 0 [0..10, 0..9, 0..9]"), std::string::npos) << what;
  EXPECT_NE(what.find("rank 3 [0..10, 0..9, 0..9]"), std::string::npos) << what;
  EXPECT_EQ(problemOf({ { 0, { 0, 8, 0, 9, 0, 9 } }, { 2, { 10, 20, 0, 9, 0, 9 } } }, whole, what),
    raf::LayoutProblem::Gap);
  EXPECT_EQ(what.rfind("gap: ", 0), 0u) << what;
  EXPECT_NE(what.find("rank 2 [10..20, 0..9, 0..9]"), std::string::npos) << what;
  EXPECT_EQ(problemOf({ { 1, { 0, 21, 0, 9, 0, 9 } } }, whole, what), raf::LayoutProblem::WholeExtent);
  EXPECT_NE(what.find("rank 1 [0..21"), std::string::npos) << what;
  try
  {
    raf::rankOwnerExtent(4, { { 0, 5, 0, 5, 0, 5 }, { 6, 9, 6, 9, 0, 5 } });
    ADD_FAILURE() << "expected NotABox";
  }
  catch (const raf::LayoutError& e)
  {
    EXPECT_EQ(e.kind(), raf::LayoutProblem::NotABox);
    EXPECT_NE(std::string(e.what()).find("rank 4"), std::string::npos) << e.what();
  }
}

// Ranks that disagree on the whole extent, or on the grid: a typed error naming both, on every rank.
TEST(DistributedErrors, WholeExtentAndGeometryDisagreement)
{
  if (Size < 2)
  {
    GTEST_SKIP() << "needs 2 ranks";
  }
  const Volume vol;
  Case c{ "disagree", true, 0, perspective({ 4.0, 5.0, 9.0 }, Center, { 0, 1, 0 }),
    raf::CompositeStrategy::TwoThreeSwap };
  const raf::RafRequest req = request(c);
  const std::vector<raf::Extent> parts = decompose(vol.whole(), Size, true, 5);
  for (int variant = 0; variant < 2; ++variant)
  {
    std::vector<float> values;
    raf::LocalBlock mine = vol.block(parts[static_cast<std::size_t>(Rank)], values);
    if (Rank == 1 && variant == 0)
    {
      mine.whole[1] += 5;
    }
    if (Rank == 1 && variant == 1)
    {
      mine.grid.spacing[0] *= 2.0;
    }
    try
    {
      raf::computeDistributedRaf(MPI_COMM_WORLD, mine, req, raf::threadPool(1));
      ADD_FAILURE() << "expected every rank to fail";
    }
    catch (const raf::LayoutError& e)
    {
      const std::string what = e.what();
      EXPECT_EQ(e.kind(), variant == 0 ? raf::LayoutProblem::WholeExtent : raf::LayoutProblem::GeometryMismatch) << what;
      EXPECT_NE(what.find("rank 1"), std::string::npos) << what;
    }
  }
}

TEST(ErrorAgreement, CodeOfTheLowestFailingRankAndOneLinePerDistinctMessage)
{
  // Odd ranks fail alike, rank 2 (when there is one) differently: every rank gets the same
  // code (rank 1's, the lowest failing) and lines naming the ranks with their parts.
  raf::RankOutcome mine;
  mine.part = "extent [" + std::to_string(Rank) + "]";
  if (Rank % 2 == 1)
  {
    mine.code = 5;
    mine.message = "odd";
  }
  else if (Rank == 2)
  {
    mine.code = 7;
    mine.message = "two";
  }
  const raf::AgreedError got = raf::agreeOnErrorCodes(MPI_COMM_WORLD, mine);
  if (Size == 1)
  {
    EXPECT_FALSE(got);
    return;
  }
  std::string odd = Size > 3 ? "ranks 1 (extent [1])" : "rank 1 (extent [1])";
  for (int r = 3; r < Size; r += 2)
  {
    odd += ", " + std::to_string(r) + " (extent [" + std::to_string(r) + "])";
  }
  std::string want = odd + ": odd";
  if (Size > 2)
  {
    want += "\nrank 2 (extent [2]): two";
  }
  EXPECT_EQ(got.code, 5);
  EXPECT_EQ(got.message, want);
}

TEST(ErrorAgreement, AMessageEveryRankGaveStandsAlone)
{
  const raf::AgreedError got = raf::agreeOnErrorCodes(MPI_COMM_WORLD, { 3, "same", "part" });
  EXPECT_EQ(got.code, 3);
  EXPECT_EQ(got.message, "same");
  EXPECT_FALSE(raf::agreeOnErrorCodes(MPI_COMM_WORLD, { 0, "", "part" }));
}

TEST(ScalarField, ComponentMagnitudeAndGhostsOfAnInterleavedArray)
{
  // A 3 x 2 x 2 block inside a memory box grown by one ghost layer below x and above z, two
  // components per point: (i + 10 j + 100 k, 3 - i) at block point (i, j, k).
  raf::ArrayView a;
  a.type = raf::ScalarType::Int16;
  a.components = 2;
  const std::int64_t mem[3] = { 4, 2, 3 }, off[3] = { 1, 0, 0 }, dims[3] = { 3, 2, 2 };
  std::vector<std::int16_t> values(static_cast<std::size_t>(4 * 2 * 3 * 2), -999);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i)
      {
        const std::size_t t = static_cast<std::size_t>((i + 1) + 4 * (j + 2 * k));
        values[2 * t] = static_cast<std::int16_t>(i + 10 * j + 100 * k);
        values[2 * t + 1] = static_cast<std::int16_t>(3 - i);
      }
  for (int q = 0; q < 3; ++q)
  {
    a.memory[q] = mem[q];
    a.offset[q] = off[q];
    a.dims[q] = dims[q];
  }
  a.data = values.data();
  std::vector<unsigned char> storage;
  const raf::ScalarField first = raf::extractScalar(a, 0, storage);
  ASSERT_EQ(first.type, raf::ScalarType::Float64);
  const auto* v = static_cast<const double*>(first.values);
  std::vector<unsigned char> storage2;
  const raf::ScalarField mag = raf::extractScalar(a, -1, storage2);
  const auto* m = static_cast<const double*>(mag.values);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i)
      {
        const int p = i + 3 * (j + 2 * k);
        const double c0 = i + 10 * j + 100 * k, c1 = 3 - i;
        EXPECT_EQ(v[p], c0);
        EXPECT_NEAR(m[p], std::sqrt(c0 * c0 + c1 * c1), 1e-12);
      }
  // One component without ghosts: the array itself, no copy.
  raf::ArrayView plain;
  plain.type = raf::ScalarType::Float32;
  std::vector<float> f(12, 1.5f);
  plain.data = f.data();
  plain.memory[0] = plain.dims[0] = 12;
  plain.memory[1] = plain.dims[1] = plain.memory[2] = plain.dims[2] = 1;
  std::vector<unsigned char> none;
  const raf::ScalarField same = raf::extractScalar(plain, 0, none);
  EXPECT_EQ(same.values, static_cast<const void*>(f.data()));
  EXPECT_TRUE(none.empty());
  EXPECT_STREQ(raf::scalarTypeName(raf::ScalarType::UInt16), "uint16");
}

int main(int argc, char** argv)
{
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &Rank);
  MPI_Comm_size(MPI_COMM_WORLD, &Size);
  ::testing::InitGoogleTest(&argc, argv);
  if (Rank != 0)
  {
    // Failures print on every rank; only rank 0 lists the passing tests.
    ::testing::TestEventListeners& l = ::testing::UnitTest::GetInstance()->listeners();
    delete l.Release(l.default_result_printer());
  }
  int failed = RUN_ALL_TESTS();
  int any = 0;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any;
}
