// The whole computation of a RAF (or ground-truth DVR) image of a volume split across MPI ranks,
// without VTK: agree on errors, the scalar range and the geometry; exchange boundary layers when
// the blocks do not share points; render each block's interval attenuation function over its
// screen footprint; order the blocks front to back; composite. The VTK filter and the in-situ
// adaptor are thin adapters over this.
//
// Collective over `comm` (MPI_COMM_NULL or a communicator of one rank: serial). Every rank
// calls with the same RafRequest; any rank's bad input makes every rank throw the same
// std::runtime_error naming the ranks, never a hang.
#ifndef rafDistributedRaf_h
#define rafDistributedRaf_h

#include "rafCompositeSchedule.h"
#include "rafOptions.h"
#include "rafMpiBoundaryExchange.h"
#include "rafMpiCompositor.h"
#include "rafRenderer.h"

#include <mpi.h>

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace raf
{
enum class BoundaryExchangeMode
{
  Automatic = 0, ///< exchange when the pieces' extents tile the whole extent without sharing
  Off = 1,       ///< never (cells between disjoint blocks are then not sampled)
  On = 2         ///< always; the pieces must tile the whole extent
};

/// Everything about the image that is not the data. The same on every rank.
struct RafRequest
{
  bool dvr = false;           ///< ground-truth DVR (rgb + T) instead of the RAF
  int bins = 16;
  bool customRange = false;
  double range[2] = { 0.0, 1.0 };
  int width = 512, height = 512;
  bool explicitCamera = false;
  CameraSpec camera;          ///< used when explicitCamera
  double azimuth = 0.0, elevation = 0.0, zoom = 1.0; ///< default view otherwise
  bool parallelProjection = false;
  double viewAngle = 30.0;
  double sampleDistance = 0.0; ///< 0 = half the smallest spacing
  double unitDistance = 1.0;
  /// Opacity control points (v, a); empty = a ramp 0..1 over the bin range.
  std::vector<std::array<double, 2>> opacity;
  std::vector<double> binOpacityScale;
  bool depthMoment = false, opticalDepth = false;
  /// The optical-depth moments M1, M2 (RafTarget::moment1; implies opticalDepth), measured from
  /// RafResult::momentOrigin.
  bool opticalDepthMoments = false;
  /// Depth layers L (docs/conventions.md item 16): L > 1 also gives, per pixel, the interval RAF
  /// of each of L intervals of the ray closed at equal steps of log(1 + accumulated optical
  /// depth), made of whole fine view-depth slabs of the volume's box (fineSlabCount(L) of them;
  /// RAF only; 1 = none).
  int depthLayers = 1;
  /// DVR colour: piecewise (x, r, g, b) points; empty = white.
  std::vector<double> colorX;
  std::vector<ColorFunction::RGB> colorRGB;
  bool perBinColors = false;
  CompositeStrategy strategy = CompositeStrategy::TwoThreeSwap;
  BoundaryExchangeMode exchange = BoundaryExchangeMode::Automatic;
  bool synchronousSends = false;
  /// Benchmarks: a barrier before the exchange and before compositing, so that each phase's
  /// time is its own and not the wait for slower ranks of the previous phase.
  bool separatePhases = false;
  double maximumOutputBytes = options::MaxOutputBytes;
  /// Requests whose rays could take more samples than this (the volume's diagonal over the
  /// sample distance) are refused before any sampling (docs/conventions.md, "Limits on work").
  double maximumSamplesPerRay = 1.0e6;
};

/// This rank's part of the volume.
struct LocalBlock
{
  ScalarType type = ScalarType::Float32;
  const void* values = nullptr; ///< one value per point of `grid.extent`, x fastest
  GridGeometry grid;
  Extent whole{ { 0, -1, 0, -1, 0, -1 } }; ///< the whole point extent of the volume
  bool empty = false;                     ///< this rank holds no data
  /// The points this block stands for, inside grid.extent: its extent without the ghost layers
  /// it stores (which other blocks own). Empty (the default): all of grid.extent.
  Extent piece{ { 0, -1, 0, -1, 0, -1 } };
  Extent claimed() const
  {
    if (this->piece[0] <= this->piece[1])
    {
      return this->piece;
    }
    return { { this->grid.extent[0], this->grid.extent[1], this->grid.extent[2], this->grid.extent[3],
      this->grid.extent[4], this->grid.extent[5] } };
  }
  /// Finite range of `values` (conventions item 1); computed when lo > hi.
  double finiteMin = 1.0, finiteMax = 0.0;
  /// A problem the caller found with this rank's input (non-empty: the call fails on every
  /// rank, agreed in its first round with its own checks, instead of a round of the caller's).
  std::string error;
};

struct RafTimings
{
  double total = 0, exchange = 0, sampling = 0, compositing = 0;
};

struct RafResult
{
  RafPiece piece;            ///< this rank's rows of the final image; DVR: rgb in `attenuation` (3)
  /// With depthLayers L > 1: the same rows of each layer's interval RAF (front first), the fine
  /// slabs composited over the ranks each on its own and then merged per pixel into the L
  /// intervals (rafDepthIntervals.h), and the L + 1 fractions of log(1 + accumulated optical
  /// depth) that close the intervals (0, 1/L, ..., 1).
  std::vector<RafPiece> layers;
  std::vector<double> layerBoundaries;
  /// With opticalDepthMoments: the view depth the moments are measured from,
  /// momentOriginOf(camera, whole box) (the store's `moment_origin`).
  double momentOrigin = 0.0;
  double range[2] = { 0, 1 };
  CameraSpec camera;
  SamplingSettings sampling;
  std::vector<std::array<double, 2>> opacity;
  std::uint64_t localSamples = 0, totalSamples = 0;
  int threads = 1;
  bool exchanged = false;
  RafTimings timings;
  CompositeStats composite;
  ExchangeStats exchange;
};

/// Runs body(begin, end) over [0, n) on several threads and returns the thread count used.
using ParallelFor = std::function<int(int n, const std::function<void(int, int)>& body)>;
/// A plain std::thread implementation (`threads` <= 0: hardware concurrency).
ParallelFor threadPool(int threads);

/// `compositor`: one the caller keeps between calls on the same communicator (its buffers are
/// then reused: an in-situ adaptor renders every triggered step with the same one); null makes
/// one for this call.
RafResult computeDistributedRaf(MPI_Comm comm, const LocalBlock& block, const RafRequest& request,
  const ParallelFor& parallelFor, MpiCompositor* compositor = nullptr);
/// Several pieces on this rank (a multiblock or partitioned dataset of images): any
/// decomposition of the whole extent into pieces that share boundary points, hold disjoint
/// points, or overlap by cells (rafPieceLayout.h decides who owns what); ranks may hold none
/// (pass one empty block: `whole` is read from the first block). The pieces of one rank must
/// together own a box. Layout problems throw a LayoutError naming the ranks and extents.
RafResult computeDistributedRaf(MPI_Comm comm, const std::vector<LocalBlock>& blocks,
  const RafRequest& request, const ParallelFor& parallelFor, MpiCompositor* compositor = nullptr);
}

#endif
