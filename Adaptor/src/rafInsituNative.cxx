// The Python-free path: raf::computeDistributedRaf on the simulation's blocks (boundary exchange
// for blocks with disjoint points, the IAF of each block, compositing), then each view's image
// to the Delivery (rows to rank 0, the entry written by rank 0's writer thread, off the
// critical path). Kept between triggered steps: the compositor (its buffers), the thread pool.
#include "rafInsituInternal.h"

#include "rafResultFields.h"
#include "rafScalarRange.h"
#include "rafStoreWriter.h"

#include <chrono>
#include <limits>

namespace raf
{
namespace insitu
{
namespace
{
RafRequest requestFor(const Config& c, const View& v)
{
  RafRequest r;
  r.bins = c.bins;
  r.customRange = c.customRange;
  r.range[0] = c.range[0];
  r.range[1] = c.range[1];
  r.width = c.width;
  r.height = c.height;
  r.explicitCamera = v.explicitCamera;
  r.camera = v.camera;
  r.azimuth = v.azimuth;
  r.elevation = c.elevation;
  r.zoom = c.zoom;
  r.parallelProjection = v.explicitCamera ? v.camera.parallelProjection : c.parallel;
  r.viewAngle = v.explicitCamera ? v.camera.viewAngle : 30.0;
  r.sampleDistance = c.sampleDistance;
  r.unitDistance = c.unitDistance;
  for (const auto& n : c.opacity)
  {
    r.opacity.push_back({ n[0], n[1] });
  }
  r.depthMoment = c.depthMoment;
  r.opticalDepth = c.opticalDepth;
  r.opticalDepthMoments = c.opticalDepthMoments;
  r.depthLayers = c.depthLayers;
  r.strategy = c.strategy;
  r.exchange = c.exchange;
  r.separatePhases = c.separatePhases;
  return r;
}

class NativeBackend : public Backend
{
public:
  void initialize(const Context& context) override
  {
    this->Ctx = context;
    this->Pool = threadPool(context.config->threads);
    if (context.size > 1)
    {
      this->Compositor.reset(new MpiCompositor(context.comm));
    }
  }

  Figures finalize(std::string&, int&) override
  {
    this->Compositor.reset();
    return Figures();
  }

  Figures execute(std::int64_t step, double time, const PreparedBlock& p, std::string& localError,
    int& localCode) override
  {
    const Config& c = *this->Ctx.config;
    const MPI_Comm comm = this->Ctx.size > 1 ? this->Ctx.comm : MPI_COMM_NULL;
    LocalBlock block;
    block.type = p.scalarType;
    block.values = p.readGhosts ? p.arrayData : p.values;
    block.empty = p.empty;
    for (int a = 0; a < 3; ++a)
    {
      block.grid.origin[a] = p.origin[a];
      block.grid.spacing[a] = p.spacing[a];
    }
    // Current ghosts: the simulation's memory box as it is (zero copy), standing for the
    // block's extent and one shared layer beyond each upper face with a neighbour, so the core
    // finds blocks that share boundary points and exchanges nothing.
    const Extent grid = p.readGhosts ? memoryBox(p) : p.extent;
    for (int i = 0; i < 6; ++i)
    {
      block.grid.extent[i] = grid[static_cast<std::size_t>(i)];
    }
    if (p.readGhosts)
    {
      block.piece = extentWithUpperGhosts(p);
    }
    block.whole = p.whole;
    if (!p.empty)
    {
      // Once for every view: the finite range of this block's own points (never its ghosts).
      block.finiteMin = std::numeric_limits<double>::infinity();
      block.finiteMax = -block.finiteMin;
      if (p.readGhosts)
      {
        const int* g = p.ghosts;
        const std::int64_t mx = grid[1] - grid[0] + 1, my = grid[3] - grid[2] + 1;
        const std::int64_t nx = p.extent[1] - p.extent[0] + 1;
        const std::size_t B = static_cast<std::size_t>(scalarSize(block.type));
        const auto* base = static_cast<const unsigned char*>(block.values);
        for (int k = p.extent[4]; k <= p.extent[5]; ++k)
        {
          for (int j = p.extent[2]; j <= p.extent[3]; ++j)
          {
            const std::int64_t row = g[0] + mx * ((j - p.extent[2] + g[2]) +
              my * static_cast<std::int64_t>(k - p.extent[4] + g[4]));
            widenFiniteRange(block.type, base + static_cast<std::size_t>(row) * B, nx,
              block.finiteMin, block.finiteMax);
          }
        }
      }
      else
      {
        widenFiniteRange(block.type, block.values, block.grid.pointCount(), block.finiteMin,
          block.finiteMax);
      }
    }
    Figures f;
    bool writing = this->Ctx.rank == 0;
    for (std::size_t v = 0; v < c.views.size(); ++v)
    {
      const Clock::time_point t0 = Clock::now();
      const RafRequest req = requestFor(c, c.views[v]);
      RafResult res;
      try
      {
        res = computeDistributedRaf(comm, block, req, this->Pool, this->Compositor.get());
      }
      catch (const std::exception& e)
      {
        fail(RAF_INSITU_ERROR_COMPUTE, e.what()); // the same on every rank
      }
      f.exchange += res.timings.exchange;
      f.sampling += res.timings.sampling;
      f.compositing += res.timings.compositing;
      ViewImage image;
      image.width = c.width;
      image.height = c.height;
      image.bins = c.bins;
      image.rows[0] = res.piece.rows.begin;
      image.rows[1] = res.piece.rows.end;
      const RafImage& img = res.piece.image;
      image.attenuation = img.attenuation.data();
      image.transmittance = img.transmittance.data();
      image.depthMoment = c.depthMoment ? img.depthMoment.data() : nullptr;
      image.opticalDepth = c.opticalDepth ? img.opticalDepth.data() : nullptr;
      image.moment1 = c.opticalDepthMoments ? img.moment1.data() : nullptr;
      image.moment2 = c.opticalDepthMoments ? img.moment2.data() : nullptr;
      for (const RafPiece& layer : res.layers) // the rows of res.piece, one interval RAF each
      {
        ViewImage::Channels ch;
        ch.attenuation = layer.image.attenuation.data();
        ch.transmittance = layer.image.transmittance.data();
        ch.depthMoment = c.depthMoment ? layer.image.depthMoment.data() : nullptr;
        ch.opticalDepth = c.opticalDepth ? layer.image.opticalDepth.data() : nullptr;
        ch.moment1 = c.opticalDepthMoments ? layer.image.moment1.data() : nullptr;
        ch.moment2 = c.opticalDepthMoments ? layer.image.moment2.data() : nullptr;
        image.layers.push_back(ch);
      }
      image.fields = packOutputFields(describeResult(res, req, res.timings.total));
      this->Ctx.delivery->deliver(step, time, static_cast<int>(v), p, image, "native", since(t0),
        f, writing, localError, localCode);
    }
    return f;
  }

private:
  Context Ctx;
  ParallelFor Pool;
  std::unique_ptr<MpiCompositor> Compositor; ///< kept between steps (size > 1)
};
}

std::unique_ptr<Backend> newNativeBackend()
{
  return std::unique_ptr<Backend>(new NativeBackend());
}
}
}
