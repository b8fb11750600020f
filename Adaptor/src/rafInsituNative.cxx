// The Python-free path: raf::computeDistributedRaf on the simulation's blocks (boundary exchange
// for blocks with disjoint points, the IAF of each block, compositing), the image rows gathered
// to rank 0, and the C++ store writer (raf_io), which rank 0 calls once per view.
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
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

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
  r.strategy = c.strategy;
  r.exchange = c.exchange;
  r.separatePhases = c.separatePhases;
  return r;
}

/// Rows of every rank gathered into one top-down image on rank 0 (empty vectors elsewhere).
void gatherChannel(MPI_Comm comm, int size, int rank, const RafPiece& piece,
  const std::vector<float>& local, int width, int comps, const std::vector<int>& spans,
  std::vector<float>& out)
{
  const int count = piece.rows.size() * width * comps;
  if (size == 1)
  {
    out.assign(local.begin(), local.begin() + count);
    return;
  }
  std::vector<int> counts, displs;
  if (rank == 0)
  {
    counts.resize(static_cast<std::size_t>(size));
    displs.resize(static_cast<std::size_t>(size));
    int rows = 0;
    for (int r = 0; r < size; ++r)
    {
      const int b = spans[static_cast<std::size_t>(2 * r)], e = spans[static_cast<std::size_t>(2 * r + 1)];
      counts[static_cast<std::size_t>(r)] = e > b ? (e - b) * width * comps : 0;
      displs[static_cast<std::size_t>(r)] = b * width * comps;
      rows = std::max(rows, e);
    }
    out.assign(static_cast<std::size_t>(rows) * width * comps, 0.0f);
  }
  if (MPI_Gatherv(local.data(), count, MPI_FLOAT, out.data(), counts.data(), displs.data(),
        MPI_FLOAT, 0, comm) != MPI_SUCCESS)
  {
    fail(RAF_INSITU_ERROR_MPI, "gathering the image rows to rank 0 failed");
  }
}

class NativeBackend : public Backend
{
public:
  void initialize(const Context& context) override
  {
    this->Ctx = context;
    this->Pool = threadPool(context.config->threads);
  }

  void finalize() override {}

  Figures execute(std::int64_t step, double time, const PreparedBlock& p, std::string& localError,
    int& localCode) override
  {
    const Config& c = *this->Ctx.config;
    const MPI_Comm comm = this->Ctx.size > 1 ? this->Ctx.comm : MPI_COMM_NULL;
    LocalBlock block;
    block.type = p.scalarType;
    block.values = p.values;
    block.empty = p.empty;
    for (int a = 0; a < 3; ++a)
    {
      block.grid.origin[a] = p.origin[a];
      block.grid.spacing[a] = p.spacing[a];
    }
    for (int i = 0; i < 6; ++i)
    {
      block.grid.extent[i] = p.extent[static_cast<std::size_t>(i)];
    }
    block.whole = p.whole;
    if (!p.empty)
    {
      // Once for every view: the finite range of this block.
      block.finiteMin = std::numeric_limits<double>::infinity();
      block.finiteMax = -block.finiteMin;
      widenFiniteRange(block.type, block.values, block.grid.pointCount(), block.finiteMin,
        block.finiteMax);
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
        res = computeDistributedRaf(comm, block, req, this->Pool);
      }
      catch (const std::exception& e)
      {
        fail(RAF_INSITU_ERROR_COMPUTE, e.what()); // the same on every rank
      }
      const double computed = since(t0);
      f.exchange += res.timings.exchange;
      f.sampling += res.timings.sampling;
      f.compositing += res.timings.compositing;

      const Clock::time_point t1 = Clock::now();
      EntryData e;
      int spans[2] = { res.piece.rows.begin, res.piece.rows.end };
      std::vector<int> all(static_cast<std::size_t>(2 * this->Ctx.size));
      if (this->Ctx.size > 1)
      {
        MPI_Gather(spans, 2, MPI_INT, all.data(), 2, MPI_INT, 0, this->Ctx.comm);
      }
      else
      {
        all = { spans[0], spans[1] };
      }
      const RafImage& img = res.piece.image;
      gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, res.piece, img.attenuation,
        c.width, c.bins, all, e.arrays.attenuation);
      gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, res.piece, img.transmittance,
        c.width, 1, all, e.arrays.transmittance);
      if (c.depthMoment)
      {
        gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, res.piece, img.depthMoment,
          c.width, c.bins, all, e.arrays.depthMoment);
      }
      if (c.opticalDepth)
      {
        gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, res.piece,
          img.opticalDepth, c.width, c.bins, all, e.arrays.opticalDepth);
      }
      f.gather += since(t1);
      if (!writing)
      {
        continue;
      }
      // Rank 0 writes; a failure is reported after the other views were computed (they are
      // collective), and no further entry of this step is written.
      const Clock::time_point t2 = Clock::now();
      try
      {
        e.timeStep = static_cast<int>(step);
        e.time = time;
        e.view = static_cast<int>(v);
        e.arrays.width = c.width;
        e.arrays.height = c.height;
        e.arrays.bins = c.bins;
        // The one "result -> store entry" step (rafOutputFields.h), as the filter's store
        // writer takes it, then what only the adaptor knows.
        EntryMeta& m = e.meta;
        m = entryMetaOf(describeResult(res, req, res.timings.total));
        m.timings["generate_s"] = computed + since(t1);
        m.extra["compositing"]["processes"] = this->Ctx.size;
        m.array = p.arrayName;
        m.component = c.component;
        m.rangeMode = c.customRange ? "custom" : "auto";
        m.source = sourceMeta(c, p);
        m.generator = std::string("raf_insitu native ") + version();
        Json ins = Json::object();
        ins["path"] = "native";
        ins["time_step"] = step;
        ins["frequency"] = c.frequency;
        m.extra["insitu"] = ins;
        Encoding enc;
        enc.name = c.encoding;
        enc.params = c.encodingParams;
        const std::string dir = appendEntry(c.output, e, enc);
        f.bytes += directoryBytes(dir); // appendEntry returns the entry path, store included
        f.entries += 1;
      }
      catch (const std::exception& ex)
      {
        localError = "rank 0 could not write view " + std::to_string(v) + " to " + c.output +
          ": " + ex.what();
        localCode = RAF_INSITU_ERROR_WRITE;
        writing = false;
      }
      f.write += since(t2);
    }
    return f;
  }

private:
  Context Ctx;
  ParallelFor Pool;
};
}

std::unique_ptr<Backend> newNativeBackend()
{
  return std::unique_ptr<Backend>(new NativeBackend());
}
}
}
