#include "rafDistributedRaf.h"

#include "rafFootprint.h"
#include "rafMpiErrors.h"
#include "rafScalarRange.h"
#include "rafVisibilityOrder.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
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

RafResult computeDistributedRaf(MPI_Comm comm, const LocalBlock& block, const RafRequest& req,
  const ParallelFor& parallelFor)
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

  // --- 1. what can be checked locally, then agreed
  const int N = req.dvr ? 3 : req.bins;
  double lo = block.finiteMin, hi = block.finiteMax;
  agree(attempt(
    [&]()
    {
      if (req.bins < 1 || req.bins > MaxBins)
      {
        std::ostringstream msg;
        msg << "number of bins " << req.bins << " is outside 1.." << MaxBins;
        throw std::invalid_argument(msg.str());
      }
      const double channels = 1.0 + (req.depthMoment ? 1 : 0) + (req.opticalDepth ? 1 : 0);
      validateImageSize(req.width, req.height,
        4.0 * (req.dvr ? 4.0 : req.bins * channels + 1.0), req.maximumOutputBytes);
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
        if (block.whole[static_cast<std::size_t>(2 * a + 1)] - block.whole[static_cast<std::size_t>(2 * a)] < 1)
        {
          throw std::invalid_argument("the volume needs at least 2 points per axis (a 3D volume)");
        }
      }
      if (!block.empty)
      {
        if (!block.values)
        {
          throw std::invalid_argument("the block has no scalar values");
        }
        if (!(lo <= hi))
        {
          lo = std::numeric_limits<double>::infinity();
          hi = -lo;
          widenFiniteRange(block.type, block.values, block.grid.pointCount(), lo, hi);
        }
      }
    }));

  // --- 2. geometry of all blocks, the range
  std::vector<Extent> extents(static_cast<std::size_t>(size));
  std::vector<bool> empty(static_cast<std::size_t>(size));
  double origin[3], spacing[3];
  {
    std::vector<double> mine(13);
    for (int i = 0; i < 6; ++i)
    {
      mine[static_cast<std::size_t>(i)] = block.grid.extent[i];
    }
    for (int a = 0; a < 3; ++a)
    {
      mine[static_cast<std::size_t>(6 + a)] = block.grid.origin[a];
      mine[static_cast<std::size_t>(9 + a)] = block.grid.spacing[a];
    }
    mine[12] = block.empty ? 1.0 : 0.0;
    std::vector<double> all(13 * static_cast<std::size_t>(size));
    if (parallel)
    {
      MPI_Allgather(mine.data(), 13, MPI_DOUBLE, all.data(), 13, MPI_DOUBLE, comm);
    }
    else
    {
      all = mine;
    }
    int source = -1;
    for (int r = 0; r < size; ++r)
    {
      const double* m = all.data() + 13 * static_cast<std::size_t>(r);
      for (int i = 0; i < 6; ++i)
      {
        extents[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)] = static_cast<int>(m[i]);
      }
      empty[static_cast<std::size_t>(r)] = m[12] != 0.0;
      if (source < 0 && !empty[static_cast<std::size_t>(r)])
      {
        source = r;
      }
    }
    if (source < 0)
    {
      throw std::runtime_error("no rank holds any part of the volume");
    }
    const double* m = all.data() + 13 * static_cast<std::size_t>(source);
    for (int a = 0; a < 3; ++a)
    {
      origin[a] = m[6 + a];
      spacing[a] = m[9 + a];
    }
  }
  if (req.customRange)
  {
    result.range[0] = req.range[0];
    result.range[1] = req.range[1];
  }
  else
  {
    double g[2] = { lo, -hi };
    double out[2] = { g[0], g[1] };
    if (parallel)
    {
      MPI_Allreduce(g, out, 2, MPI_DOUBLE, MPI_MIN, comm);
    }
    lo = out[0];
    hi = -out[1];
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

  // --- 3. boundary exchange (simulation blocks that do not share their boundary points)
  std::string reason;
  const PieceLayout layout = classifyPieces(extents, empty, block.whole, &reason);
  bool exchange = false;
  if (req.exchange != BoundaryExchangeMode::Off)
  {
    if (layout == PieceLayout::Invalid)
    {
      throw std::runtime_error(reason);
    }
    exchange = layout == PieceLayout::Disjoint;
    if (req.exchange == BoundaryExchangeMode::On && layout == PieceLayout::Shared)
    {
      throw std::runtime_error("boundary exchange requested, but the pieces already share "
                               "their boundary points");
    }
  }
  std::vector<unsigned char> exchanged;
  Extent ownExtent = extents[static_cast<std::size_t>(rank)];
  const void* values = block.values;
  if (parallel && req.separatePhases)
  {
    MPI_Barrier(comm);
  }
  const Clock::time_point exchangeStart = Clock::now();
  if (exchange)
  {
    const int B = scalarSize(block.type);
    if (!block.empty)
    {
      const std::size_t bytes = static_cast<std::size_t>(block.grid.pointCount()) * static_cast<std::size_t>(B);
      exchanged.resize(bytes);
      std::memcpy(exchanged.data(), block.values, bytes);
    }
    result.exchange = exchangeBoundaries(comm, extents, empty, block.whole, B, exchanged,
      ownExtent, req.synchronousSends);
    values = exchanged.data();
    for (std::size_t r = 0; r < extents.size(); ++r)
    {
      if (!empty[r])
      {
        extents[r] = extendedExtent(extents[r], block.whole);
      }
    }
    result.exchanged = true;
  }
  result.timings.exchange = since(exchangeStart);

  // --- 4. camera, sampling, this block's interval attenuation function
  const Box global = boxOf(block.whole, origin, spacing);
  result.camera = req.explicitCamera
    ? req.camera
    : defaultCamera(global, req.azimuth, req.elevation, req.zoom, req.parallelProjection, req.viewAngle);
  result.sampling.sampleDistance = req.sampleDistance > 0.0
    ? req.sampleDistance
    : 0.5 * std::min({ spacing[0], spacing[1], spacing[2] });
  result.sampling.unitDistance = req.unitDistance;
  const OpacityFunction opacity = req.opacity.empty()
    ? OpacityFunction({ { result.range[0], 0.0 }, { result.range[1], 1.0 } })
    : OpacityFunction(req.opacity);
  result.opacity = opacity.points();
  const RayCamera camera(result.camera, req.width, req.height);
  std::vector<Box> boxes(static_cast<std::size_t>(size));
  for (std::size_t r = 0; r < boxes.size(); ++r)
  {
    boxes[r] = boxOf(extents[r], origin, spacing);
  }

  if (parallel)
  {
    // Separable blocks (checked by the visibility order) cover the volume exactly when their
    // volumes add up to it; anything else (a missing piece, pieces split twice) is an error,
    // not a silently incomplete image.
    double covered = 0.0;
    const auto volume = [](const Box& b)
    { return (b.hi[0] - b.lo[0]) * (b.hi[1] - b.lo[1]) * (b.hi[2] - b.lo[2]); };
    for (std::size_t r = 0; r < boxes.size(); ++r)
    {
      covered += empty[r] ? 0.0 : volume(boxes[r]);
    }
    const double all = volume(global);
    if (std::abs(covered - all) > 1e-9 * all)
    {
      std::ostringstream msg;
      msg << "the pieces of the " << size << " processes cover " << covered / all * 100.0
          << "% of the volume's box: pieces overlap or are missing";
      throw std::runtime_error(msg.str());
    }
  }
  RafImage image(req.width, req.height, N, !req.dvr && req.depthMoment, !req.dvr && req.opticalDepth);
  PixelRect rect;
  const Clock::time_point samplingStart = Clock::now();
  agree(attempt(
    [&]()
    {
      if (block.empty)
      {
        return;
      }
      BlockData data;
      data.type = block.type;
      data.values = values;
      data.grid = block.grid;
      for (int i = 0; i < 6; ++i)
      {
        data.grid.extent[i] = ownExtent[static_cast<std::size_t>(i)];
      }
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
      const RafTarget rafTarget = image.target(false);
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
    result.totalSamples = result.localSamples;
  }
  else
  {
    const std::vector<int> order = visibilityOrder(boxes, empty, result.camera);
    const CompositeSchedule schedule(req.strategy, size, req.height);
    MpiCompositor compositor(comm);
    compositor.SetSynchronousSends(req.synchronousSends);
    result.piece = compositor.composite(schedule, order, std::move(image), rect);
    result.composite = compositor.stats();
    unsigned long long local = result.localSamples, total = 0;
    MPI_Allreduce(&local, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm);
    result.totalSamples = total;
  }
  result.timings.compositing = since(compositeStart);
  result.timings.total = since(start);
  return result;
}
}
