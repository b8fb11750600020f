#include "rafDistributedRaf.h"

#include "rafDepthIntervals.h"
#include "rafDepthSlabs.h"

#include "rafFootprint.h"
#include "rafMpiErrors.h"
#include "rafPieceLayout.h"
#include "rafScalarField.h"
#include "rafScalarRange.h"
#include "rafVisibilityOrder.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace raf
{
namespace
{
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// Completes a non-blocking request when its scope ends (also on an exception).
struct WaitOnExit
{
  MPI_Request& request;
  ~WaitOnExit()
  {
    if (this->request != MPI_REQUEST_NULL)
    {
      MPI_Wait(&this->request, MPI_STATUS_IGNORE);
    }
  }
};

/// Every rank learns whether any rank failed; all then throw the same message.
struct Agreement
{
  MPI_Comm comm;
  bool parallel;
  void operator()(const std::string& local) const
  {
    const std::string all = this->parallel ? agreeOnErrors(this->comm, local) : local;
    if (!all.empty())
    {
      throw std::runtime_error(all);
    }
  }
};

template <typename F>
std::string attempt(F&& f)
{
  try
  {
    f();
  }
  catch (const std::exception& e)
  {
    return e.what();
  }
  return "";
}

Box boxOf(const Extent& e, const double origin[3], const double spacing[3])
{
  Box b;
  for (int a = 0; a < 3; ++a)
  {
    b.lo[a] = origin[a] + spacing[a] * e[static_cast<std::size_t>(2 * a)];
    b.hi[a] = origin[a] + spacing[a] * e[static_cast<std::size_t>(2 * a + 1)];
  }
  return b;
}
}

ParallelFor threadPool(int threads)
{
  return [threads](int n, const std::function<void(int, int)>& body) -> int
  {
    int t = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    t = std::max(1, std::min(t, n));
    if (t == 1)
    {
      if (n > 0)
      {
        body(0, n);
      }
      return 1;
    }
    const int grain = std::max(1, n / (16 * t));
    std::atomic<int> next{ 0 };
    std::mutex lock;
    std::string error;
    std::vector<std::thread> pool;
    for (int i = 0; i < t; ++i)
    {
      pool.emplace_back(
        [&]()
        {
          for (int b = next.fetch_add(grain); b < n; b = next.fetch_add(grain))
          {
            try
            {
              body(b, std::min(n, b + grain));
            }
            catch (const std::exception& e)
            {
              std::lock_guard<std::mutex> g(lock);
              error = e.what();
            }
          }
        });
    }
    for (auto& th : pool)
    {
      th.join();
    }
    if (!error.empty())
    {
      throw std::runtime_error(error);
    }
    return t;
  };
}

namespace
{
/// Every piece's geometry as all ranks see it.
struct GatheredPieces
{
  std::vector<Piece> pieces;                 ///< non-empty pieces of all ranks, by rank
  std::vector<std::array<double, 6>> geometry; ///< origin, spacing of each piece
  std::vector<int> types;                    ///< scalar type of each piece
  std::vector<Extent> wholes;                ///< the whole extent each rank gives
};

/// The record of one piece: extent 6, origin 3, spacing 3, type.
constexpr int PerPiece = 13;

void appendPiece(const LocalBlock& b, std::vector<double>& out)
{
  const Extent claimed = b.claimed();
  for (int i = 0; i < 6; ++i)
  {
    out.push_back(claimed[static_cast<std::size_t>(i)]);
  }
  for (int a = 0; a < 3; ++a)
  {
    out.push_back(b.grid.origin[a]);
  }
  for (int a = 0; a < 3; ++a)
  {
    out.push_back(b.grid.spacing[a]);
  }
  out.push_back(static_cast<double>(static_cast<int>(b.type)));
}

/// One round for what every rank must learn before anything else: whether any rank's local
/// checks failed (then all throw the agreed message, as Agreement does), every piece's geometry,
/// and the global finite range (`lo`, `hi`: this rank's on entry, the global one on return).
/// Each rank's record is fixed: its error length, piece count, whole extent, range and first
/// piece; only ranks holding several pieces (multiblock inputs) make a second round for the rest.
GatheredPieces gatherPieces(MPI_Comm comm, bool parallel, int size,
  const std::vector<const LocalBlock*>& mine, const Extent& whole, const std::string& localError,
  double& lo, double& hi)
{
  if (!parallel && !localError.empty())
  {
    throw std::runtime_error(localError);
  }
  constexpr int Head = 10; // error length, piece count, whole 6, lo, -hi
  constexpr int Fixed = Head + PerPiece;
  std::vector<double> record;
  record.push_back(static_cast<double>(localError.size()));
  record.push_back(static_cast<double>(mine.size()));
  for (int i = 0; i < 6; ++i)
  {
    record.push_back(whole[static_cast<std::size_t>(i)]);
  }
  record.push_back(lo);
  record.push_back(-hi);
  if (!mine.empty())
  {
    appendPiece(*mine.front(), record);
  }
  record.resize(Fixed, 0.0);
  std::vector<double> all(static_cast<std::size_t>(Fixed) * static_cast<std::size_t>(size));
  if (parallel)
  {
    MPI_Allgather(record.data(), Fixed, MPI_DOUBLE, all.data(), Fixed, MPI_DOUBLE, comm);
  }
  else
  {
    all = record;
  }
  auto at = [&](int r) { return all.data() + static_cast<std::size_t>(r) * Fixed; };
  bool anyError = false;
  int extra = 0;
  for (int r = 0; r < size; ++r)
  {
    anyError = anyError || at(r)[0] > 0.0;
    extra += std::max(0, static_cast<int>(at(r)[1]) - 1);
  }
  if (anyError)
  {
    throw std::runtime_error(agreeOnErrors(comm, localError));
  }
  // The pieces after each rank's first (ranks holding several pieces only).
  std::vector<double> rest;
  if (extra > 0)
  {
    std::vector<double> send;
    for (std::size_t n = 1; n < mine.size(); ++n)
    {
      appendPiece(*mine[n], send);
    }
    std::vector<int> counts(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size));
    int total = 0;
    for (int r = 0; r < size; ++r)
    {
      counts[static_cast<std::size_t>(r)] = PerPiece * std::max(0, static_cast<int>(at(r)[1]) - 1);
      offsets[static_cast<std::size_t>(r)] = total;
      total += counts[static_cast<std::size_t>(r)];
    }
    rest.resize(static_cast<std::size_t>(total));
    if (parallel)
    {
      MPI_Allgatherv(send.data(), static_cast<int>(send.size()), MPI_DOUBLE, rest.data(),
        counts.data(), offsets.data(), MPI_DOUBLE, comm);
    }
    else
    {
      rest = send;
    }
  }
  GatheredPieces g;
  std::size_t next = 0;
  for (int r = 0; r < size; ++r)
  {
    const double* h = at(r);
    g.wholes.push_back({ { static_cast<int>(h[2]), static_cast<int>(h[3]), static_cast<int>(h[4]),
      static_cast<int>(h[5]), static_cast<int>(h[6]), static_cast<int>(h[7]) } });
    lo = std::min(lo, h[8]);
    hi = std::max(hi, -h[9]);
    const int count = static_cast<int>(h[1]);
    for (int n = 0; n < count; ++n)
    {
      const double* d = n == 0 ? h + Head : rest.data() + (next++) * PerPiece;
      Piece p;
      p.rank = r;
      for (int i = 0; i < 6; ++i)
      {
        p.extent[static_cast<std::size_t>(i)] = static_cast<int>(d[i]);
      }
      std::array<double, 6> geo;
      std::copy(d + 6, d + 12, geo.begin());
      g.pieces.push_back(p);
      g.geometry.push_back(geo);
      g.types.push_back(static_cast<int>(d[12]));
    }
  }
  return g;
}

/// Copies the points of `region` (inside the block's extent) into `dst`, an array over `into`,
/// in type `type` (the block's own, or Float64 when the ranks' types differ).
void copyRegion(const LocalBlock& b, const Extent& region, ScalarType type, const Extent& into,
  std::vector<unsigned char>& dst)
{
  const std::size_t B = static_cast<std::size_t>(scalarSize(type));
  const std::int64_t snx = b.grid.dim(0), sny = b.grid.dim(1);
  const std::int64_t dnx = into[1] - into[0] + 1, dny = into[3] - into[2] + 1;
  const bool same = type == b.type;
  for (int k = region[4]; k <= region[5]; ++k)
    for (int j = region[2]; j <= region[3]; ++j)
    {
      const std::int64_t s = (region[0] - b.grid.extent[0]) +
        snx * ((j - b.grid.extent[2]) + sny * static_cast<std::int64_t>(k - b.grid.extent[4]));
      const std::int64_t d = (region[0] - into[0]) + dnx * ((j - into[2]) + dny * static_cast<std::int64_t>(k - into[4]));
      const int n = region[1] - region[0] + 1;
      if (same)
      {
        std::memcpy(dst.data() + static_cast<std::size_t>(d) * B,
          static_cast<const unsigned char*>(b.values) + static_cast<std::size_t>(s) * B, static_cast<std::size_t>(n) * B);
      }
      else
      {
        double* out = reinterpret_cast<double*>(dst.data()) + d;
        for (int i = 0; i < n; ++i)
        {
          out[i] = scalarValue(b.type, b.values, s + i);
        }
      }
    }
}

/// The fine slabs' fixed-point optical depths (W x H pixels, `perRow` = W K values a row) summed
/// over the ranks, each rank receiving the rows `mine` it holds after compositing. Integer sums:
/// equal to the serial render's sums whatever the decomposition.
std::vector<std::uint64_t> reduceSlabDepth(MPI_Comm comm, const std::vector<std::uint64_t>& depth,
  std::size_t perRow, const RowSpan& mine, CompositeStats& stats)
{
  int size = 1;
  MPI_Comm_size(comm, &size);
  int span[2] = { mine.begin, mine.end };
  std::vector<int> spans(2 * static_cast<std::size_t>(size));
  MPI_Allgather(span, 2, MPI_INT, spans.data(), 2, MPI_INT, comm);
  std::vector<int> counts(static_cast<std::size_t>(size));
  std::vector<std::uint64_t> send;
  for (int r = 0; r < size; ++r)
  {
    const RowSpan rows{ spans[2 * static_cast<std::size_t>(r)], spans[2 * static_cast<std::size_t>(r) + 1] };
    const std::size_t n = static_cast<std::size_t>(rows.size()) * perRow;
    if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    {
      throw std::runtime_error("depth layers: too many fine-slab values in one rank's rows");
    }
    counts[static_cast<std::size_t>(r)] = static_cast<int>(n);
    const auto from = depth.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(rows.begin) * perRow);
    send.insert(send.end(), from, from + static_cast<std::ptrdiff_t>(n));
  }
  std::vector<std::uint64_t> out(static_cast<std::size_t>(mine.size()) * perRow);
  MPI_Reduce_scatter(send.data(), out.data(), counts.data(), MPI_UINT64_T, MPI_SUM, comm);
  // what this rank contributes to the other ranks' rows
  stats.bytesSent += (send.size() - out.size()) * sizeof(std::uint64_t);
  return out;
}

/// result.layers: the K composited fine slabs replaced by the L per-pixel intervals of
/// conventions item 16 (`depth`: the fine slabs' optical depths of the result's rows).
void mergeLayers(RafResult& result, const std::vector<std::uint64_t>& depth, int layers)
{
  if (layers <= 1)
  {
    return;
  }
  std::vector<const RafImage*> fine;
  for (const RafPiece& p : result.layers)
  {
    fine.push_back(&p.image);
  }
  std::vector<RafImage> merged = mergeFineSlabs(fine, depth.data(), layers);
  std::vector<RafPiece> out;
  for (RafImage& m : merged)
  {
    RafPiece p;
    p.rows = result.piece.rows;
    p.valid = result.piece.valid;
    p.image = std::move(m);
    out.push_back(std::move(p));
  }
  result.layers = std::move(out);
}

Extent intersection(const Extent& x, const Extent& y)
{
  Extent e;
  for (int a = 0; a < 3; ++a)
  {
    e[static_cast<std::size_t>(2 * a)] = std::max(x[static_cast<std::size_t>(2 * a)], y[static_cast<std::size_t>(2 * a)]);
    e[static_cast<std::size_t>(2 * a + 1)] = std::min(x[static_cast<std::size_t>(2 * a + 1)], y[static_cast<std::size_t>(2 * a + 1)]);
  }
  return e;
}
}

RafResult computeDistributedRaf(MPI_Comm comm, const LocalBlock& block, const RafRequest& req,
  const ParallelFor& parallelFor, MpiCompositor* compositor)
{
  return computeDistributedRaf(comm, std::vector<LocalBlock>{ block }, req, parallelFor, compositor);
}

RafResult computeDistributedRaf(MPI_Comm comm, const std::vector<LocalBlock>& blocks,
  const RafRequest& req, const ParallelFor& parallelFor, MpiCompositor* kept)
{
  const Clock::time_point start = Clock::now();
  int rank = 0, size = 1;
  if (comm != MPI_COMM_NULL)
  {
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
  }
  const bool parallel = size > 1;
  const Agreement agree{ comm, parallel };
  RafResult result;
  if (blocks.empty())
  {
    throw std::invalid_argument("computeDistributedRaf: no block (pass an empty one with the whole extent)");
  }
  const Extent wholeExtent = blocks.front().whole;
  std::vector<const LocalBlock*> mine;
  for (const LocalBlock& b : blocks)
  {
    if (!b.empty)
    {
      mine.push_back(&b);
    }
  }

  // --- 1. what can be checked locally, then agreed
  const int N = req.dvr ? 3 : req.bins;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  // agreed with the pieces' geometry and the range, in one round (gatherPieces)
  const std::string localError = attempt(
    [&]()
    {
      for (const LocalBlock& b : blocks)
      {
        if (!b.error.empty())
        {
          throw std::invalid_argument(b.error);
        }
      }
      if (req.bins < 1 || req.bins > MaxBins)
      {
        std::ostringstream msg;
        msg << "number of bins " << req.bins << " is outside 1.." << MaxBins;
        throw std::invalid_argument(msg.str());
      }
      if (req.depthLayers < 1 || req.depthLayers > MaxDepthLayers)
      {
        std::ostringstream msg;
        msg << "depth layers " << req.depthLayers << " is outside 1.." << MaxDepthLayers;
        throw std::invalid_argument(msg.str());
      }
      const bool moments = req.opticalDepthMoments;
      const double channels = 1.0 + (req.depthMoment ? 1 : 0) + (req.opticalDepth || moments ? 1 : 0) +
        (moments ? 2 : 0);
      // the whole ray's RAF, and with layers one interval RAF per fine slab and per layer
      // besides (the fine slabs are merged into the layers at the end)
      const double copies = req.dvr || req.depthLayers == 1
        ? 1.0
        : 1.0 + fineSlabCount(req.depthLayers) + req.depthLayers;
      // and the fine slabs' 8-byte optical depths
      const double slabDepthBytes = req.dvr || req.depthLayers == 1 ? 0.0 : 8.0 * fineSlabCount(req.depthLayers);
      validateImageSize(req.width, req.height,
        4.0 * (req.dvr ? 4.0 : copies * (req.bins * channels + 1.0)) + slabDepthBytes,
        req.maximumOutputBytes);
      if (req.customRange)
      {
        BinSpec(req.bins, req.range[0], req.range[1]);
      }
      if (req.explicitCamera)
      {
        RayCamera(req.camera, req.width, req.height);
      }
      if (!(req.sampleDistance >= 0.0) || !std::isfinite(req.sampleDistance))
      {
        throw std::invalid_argument("sample distance must be positive (or 0 for automatic)");
      }
      if (!(req.unitDistance > 0.0) || !std::isfinite(req.unitDistance))
      {
        throw std::invalid_argument("opacity unit distance must be a positive finite number");
      }
      if (!req.opacity.empty())
      {
        OpacityFunction check(req.opacity);
      }
      for (int a = 0; a < 3; ++a)
      {
        if (wholeExtent[static_cast<std::size_t>(2 * a + 1)] - wholeExtent[static_cast<std::size_t>(2 * a)] < 1)
        {
          throw std::invalid_argument("the volume needs at least 2 points per axis (a 3D volume)");
        }
      }
      for (const LocalBlock* b : mine)
      {
        if (!b->values)
        {
          throw std::invalid_argument("the block has no scalar values");
        }
        double blo = b->finiteMin, bhi = b->finiteMax;
        if (!(blo <= bhi))
        {
          blo = std::numeric_limits<double>::infinity();
          bhi = -blo;
          widenFiniteRange(b->type, b->values, b->grid.pointCount(), blo, bhi);
        }
        lo = std::min(lo, blo);
        hi = std::max(hi, bhi);
      }
    });

  // --- 2. geometry of all pieces, who owns what, the range
  const GatheredPieces gathered = gatherPieces(comm, parallel, size, mine, wholeExtent, localError, lo, hi);
  if (gathered.pieces.empty())
  {
    throw std::runtime_error("no rank holds any part of the volume");
  }
  checkPieceGeometry(gathered.wholes, gathered.pieces, gathered.geometry);
  double origin[3], spacing[3];
  for (int a = 0; a < 3; ++a)
  {
    origin[a] = gathered.geometry[0][static_cast<std::size_t>(a)];
    spacing[a] = gathered.geometry[0][static_cast<std::size_t>(3 + a)];
  }
  const bool fillGaps = req.exchange != BoundaryExchangeMode::Off;
  const PieceOwnership owned = ownPieces(gathered.pieces, wholeExtent, fillGaps);
  // Per rank: the box its pieces own, and (for this rank) each piece's owner extent.
  std::vector<Extent> rankOwner(static_cast<std::size_t>(size), Extent{ { 0, -1, 0, -1, 0, -1 } });
  std::vector<Extent> myOwners;
  {
    std::vector<std::vector<Extent>> byRank(static_cast<std::size_t>(size));
    for (std::size_t p = 0; p < gathered.pieces.size(); ++p)
    {
      byRank[static_cast<std::size_t>(gathered.pieces[p].rank)].push_back(owned.owner[p]);
    }
    for (int r = 0; r < size; ++r)
    {
      rankOwner[static_cast<std::size_t>(r)] = rankOwnerExtent(r, byRank[static_cast<std::size_t>(r)]);
    }
    myOwners = byRank[static_cast<std::size_t>(rank)];
  }
  std::vector<bool> empty(static_cast<std::size_t>(size));
  for (int r = 0; r < size; ++r)
  {
    empty[static_cast<std::size_t>(r)] = cellCount(rankOwner[static_cast<std::size_t>(r)]) <= 0.0;
  }
  bool oneType = true;
  for (int t : gathered.types)
  {
    oneType = oneType && t == gathered.types[0];
  }
  const ScalarType type = oneType ? static_cast<ScalarType>(gathered.types[0]) : ScalarType::Float64;

  if (req.customRange)
  {
    result.range[0] = req.range[0];
    result.range[1] = req.range[1];
  }
  else
  {
    // lo, hi: the global finite range (gatherPieces)
    if (!(lo <= hi))
    {
      throw std::runtime_error("the array has no finite value to take a range from");
    }
    if (lo == hi)
    {
      lo -= 0.5;
      hi += 0.5;
    }
    result.range[0] = lo;
    result.range[1] = hi;
  }
  const BinSpec bins(req.bins, result.range[0], result.range[1]);

  // --- 3. this rank's points: its one piece as given (zero copy) when it holds every point of
  // the cells it owns; otherwise its pieces assembled into one array, and (simulation blocks
  // that do not share points) the layer beyond the upper faces exchanged.
  const bool exchange = owned.needsExchange || req.exchange == BoundaryExchangeMode::On;
  const Extent myOwner = rankOwner[static_cast<std::size_t>(rank)];
  const bool iHold = !empty[static_cast<std::size_t>(rank)];
  std::vector<unsigned char> assembled;
  GridGeometry grid;
  for (int a = 0; a < 3; ++a)
  {
    grid.origin[a] = origin[a];
    grid.spacing[a] = spacing[a];
  }
  const void* values = nullptr;
  const LocalBlock* direct = nullptr;
  if (!exchange && iHold)
  {
    for (const LocalBlock* b : mine)
    {
      Extent e;
      std::copy(b->grid.extent, b->grid.extent + 6, e.begin());
      if (b->type == type && contains(e, myOwner))
      {
        direct = b;
        break;
      }
    }
  }
  if (direct)
  {
    values = direct->values;
    std::copy(direct->grid.extent, direct->grid.extent + 6, grid.extent);
  }
  else if (iHold)
  {
    const Extent target = exchange ? withoutUpperLayer(myOwner, wholeExtent) : myOwner;
    assembled.resize(static_cast<std::size_t>(pointCount(target)) * static_cast<std::size_t>(scalarSize(type)));
    std::size_t p = 0;
    for (const LocalBlock* b : mine)
    {
      const Extent& own = myOwners[p++];
      if (cellCount(own) <= 0.0)
      {
        continue;
      }
      Extent e;
      std::copy(b->grid.extent, b->grid.extent + 6, e.begin());
      const Extent region = intersection(intersection(e, exchange ? withoutUpperLayer(own, wholeExtent) : own), target);
      if (pointCount(region) > 0)
      {
        copyRegion(*b, region, type, target, assembled);
      }
    }
    std::copy(target.begin(), target.end(), grid.extent);
    values = assembled.data();
  }
  if (parallel && req.separatePhases)
  {
    MPI_Barrier(comm);
  }
  const Clock::time_point exchangeStart = Clock::now();
  if (exchange && parallel)
  {
    std::vector<Extent> before(static_cast<std::size_t>(size));
    for (int r = 0; r < size; ++r)
    {
      before[static_cast<std::size_t>(r)] = empty[static_cast<std::size_t>(r)]
        ? Extent{ { 0, -1, 0, -1, 0, -1 } }
        : withoutUpperLayer(rankOwner[static_cast<std::size_t>(r)], wholeExtent);
    }
    Extent grown;
    result.exchange = exchangeBoundaries(comm, before, empty, wholeExtent, scalarSize(type),
      assembled, grown, req.synchronousSends);
    if (iHold)
    {
      std::copy(grown.begin(), grown.end(), grid.extent);
      values = assembled.data();
    }
    result.exchanged = true;
  }
  result.timings.exchange = since(exchangeStart);

  // --- 4. camera, sampling, this block's interval attenuation function
  const Box global = boxOf(wholeExtent, origin, spacing);
  result.camera = req.explicitCamera
    ? req.camera
    : defaultCamera(global, req.azimuth, req.elevation, req.zoom, req.parallelProjection, req.viewAngle);
  result.sampling.sampleDistance = req.sampleDistance > 0.0
    ? req.sampleDistance
    : 0.5 * std::min({ spacing[0], spacing[1], spacing[2] });
  {
    // Bounded work (docs/conventions.md, "Limits on work"): no ray is longer than the volume's
    // diagonal, so this bounds the samples of every ray before any is taken. Every rank has
    // the same geometry here, so every rank refuses alike.
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      d2 += (global.hi[a] - global.lo[a]) * (global.hi[a] - global.lo[a]);
    }
    const double perRay = std::sqrt(d2) / result.sampling.sampleDistance;
    if (!(perRay <= req.maximumSamplesPerRay))
    {
      std::ostringstream msg;
      msg << "sample distance " << result.sampling.sampleDistance << " gives up to " << perRay
          << " samples per ray over the volume's diagonal " << std::sqrt(d2)
          << ", more than the limit of " << req.maximumSamplesPerRay
          << " (raise MaximumSamplesPerRay, or --max-samples-per-ray, to allow it)";
      throw std::invalid_argument(msg.str());
    }
  }
  result.sampling.unitDistance = req.unitDistance;
  const OpacityFunction opacity = req.opacity.empty()
    ? OpacityFunction({ { result.range[0], 0.0 }, { result.range[1], 1.0 } })
    : OpacityFunction(req.opacity);
  result.opacity = opacity.points();
  const RayCamera camera(result.camera, req.width, req.height);
  std::vector<Box> boxes(static_cast<std::size_t>(size));
  for (std::size_t r = 0; r < boxes.size(); ++r)
  {
    boxes[r] = boxOf(rankOwner[r], origin, spacing);
  }

  const bool wantMoments = !req.dvr && req.opticalDepthMoments;
  RafImage image(req.width, req.height, N, !req.dvr && req.depthMoment,
    !req.dvr && (req.opticalDepth || wantMoments), wantMoments);
  if (wantMoments)
  {
    // of the whole box: every rank measures from the same depth, so the moments add
    result.momentOrigin = momentOriginOf(result.camera, global);
  }
  // Depth layers (conventions item 16): K fine slabs of the whole box, the same on every rank
  // (camera and box are), each with its exact fixed-point optical depth per pixel; merged into
  // the L per-pixel intervals once composited
  const int layerCount = req.dvr ? 1 : req.depthLayers;
  const int fineCount = layerCount > 1 ? fineSlabCount(layerCount) : 1;
  const DepthSlabs slabs = layerCount > 1 ? DepthSlabs(result.camera, global, fineCount) : DepthSlabs();
  std::vector<RafImage> layerImages;
  std::vector<RafTarget> layerTargets;
  std::vector<std::uint64_t> slabDepth;
  for (int l = 0; l < (layerCount > 1 ? fineCount : 0); ++l)
  {
    layerImages.emplace_back(req.width, req.height, N, req.depthMoment,
      req.opticalDepth || wantMoments, wantMoments);
  }
  for (RafImage& li : layerImages)
  {
    layerTargets.push_back(li.target(false));
  }
  if (layerCount > 1)
  {
    result.layerBoundaries = intervalFractions(layerCount);
    slabDepth.assign(static_cast<std::size_t>(req.width) * static_cast<std::size_t>(req.height) *
        static_cast<std::size_t>(fineCount), 0);
  }
  PixelRect rect;
  const Clock::time_point samplingStart = Clock::now();
  agree(attempt(
    [&]()
    {
      if (!iHold)
      {
        return;
      }
      BlockData data;
      data.type = type;
      data.values = values;
      data.grid = grid;
      data.owner = OwnerBox::block(boxes[static_cast<std::size_t>(rank)], global);
      Renderer renderer(camera, data, result.sampling, opacity);
      renderer.setBinOpacityScale(req.binOpacityScale);
      rect = footprint(camera, data.owner.box);
      ColorFunction color;
      if (req.dvr)
      {
        color = req.colorX.empty()
          ? ColorFunction::piecewise({ 0.0 }, { ColorFunction::RGB{ 1.0, 1.0, 1.0 } })
          : ColorFunction::piecewise(req.colorX, req.colorRGB);
        if (req.perBinColors)
        {
          std::vector<ColorFunction::RGB> table;
          for (int k = 0; k < bins.bins(); ++k)
          {
            table.push_back(color.ofValue(bins.center(k)));
          }
          color = ColorFunction::perBin(std::move(table));
        }
      }
      RafTarget rafTarget = image.target(false);
      rafTarget.momentOrigin = result.momentOrigin;
      if (layerCount > 1)
      {
        rafTarget.slabs = &slabs;
        rafTarget.layers = layerTargets.data();
        rafTarget.slabDepth = slabDepth.data();
      }
      DvrTarget dvrTarget;
      dvrTarget.rgb = image.attenuation.data();
      dvrTarget.transmittance = image.transmittance.data();
      std::atomic<std::uint64_t> taken{ 0 };
      if (!rect.empty())
      {
        result.threads = parallelFor(rect.y1 - rect.y0,
          [&](int r0, int r1)
          {
            taken += req.dvr
              ? renderer.renderDvr(color, bins, dvrTarget, rect.y0 + r0, rect.y0 + r1, rect.x0, rect.x1)
              : renderer.renderRaf(bins, rafTarget, rect.y0 + r0, rect.y0 + r1, rect.x0, rect.x1);
          });
      }
      result.localSamples = taken;
    }));
  result.timings.sampling = since(samplingStart);

  // --- 5. composite front to back
  if (parallel && req.separatePhases)
  {
    MPI_Barrier(comm);
  }
  const Clock::time_point compositeStart = Clock::now();
  if (!parallel)
  {
    result.piece.rows = { 0, req.height };
    result.piece.valid = rect;
    result.piece.image = std::move(image);
    for (RafImage& li : layerImages)
    {
      RafPiece p;
      p.rows = result.piece.rows;
      p.valid = rect;
      p.image = std::move(li);
      result.layers.push_back(std::move(p));
    }
    mergeLayers(result, slabDepth, layerCount);
    result.totalSamples = result.localSamples;
  }
  else
  {
    // The sample total travels while compositing runs (no round of its own).
    unsigned long long localSamples = result.localSamples, totalSamples = 0;
    MPI_Request samplesRequest = MPI_REQUEST_NULL;
    MPI_Iallreduce(&localSamples, &totalSamples, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm,
      &samplesRequest);
    // every rank has started it, so it completes also when compositing throws
    const WaitOnExit samplesDone{ samplesRequest };
    const std::vector<int> order = visibilityOrder(boxes, empty, result.camera);
    const CompositeSchedule schedule(req.strategy, size, req.height);
    std::unique_ptr<MpiCompositor> own;
    MpiCompositor* compositor = kept;
    if (!compositor)
    {
      own.reset(new MpiCompositor(comm));
      compositor = own.get();
    }
    compositor->SetSynchronousSends(req.synchronousSends);
    result.piece = compositor->composite(schedule, order, std::move(image), rect);
    result.composite = compositor->stats();
    // Each fine slab over the ranks in the same visibility order: every rank's samples of a
    // slab are an interval of that slab's samples, so this is the serial slab
    for (RafImage& li : layerImages)
    {
      result.layers.push_back(compositor->composite(schedule, order, std::move(li), rect));
      result.composite.messagesSent += compositor->stats().messagesSent;
      result.composite.bytesSent += compositor->stats().bytesSent;
      result.composite.seconds += compositor->stats().seconds;
    }
    if (layerCount > 1)
    {
      // the slabs' optical depths summed over the ranks (integers: the serial sums exactly),
      // each rank getting its own rows
      std::vector<std::uint64_t> mine = reduceSlabDepth(comm, slabDepth,
        static_cast<std::size_t>(req.width) * fineCount, result.piece.rows, result.composite);
      mergeLayers(result, mine, layerCount);
    }
    MPI_Wait(&samplesRequest, MPI_STATUS_IGNORE);
    result.totalSamples = totalSamples;
  }
  result.timings.compositing = since(compositeStart);
  result.timings.total = since(start);
  return result;
}
}
