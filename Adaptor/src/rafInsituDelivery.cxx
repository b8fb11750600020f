#include "rafInsituDelivery.h"

#include "rafInsituEntryWriter.h"

#include <chrono>
#include <deque>

namespace raf
{
namespace insitu
{
namespace
{
/// Entries waiting for the writer thread at most (each W x H x bins floats and more).
constexpr std::size_t WriteQueue = 2;

/// Completes every posted gather.
void waitAll(std::vector<MPI_Request>& pending)
{
  if (!pending.empty() &&
    MPI_Waitall(static_cast<int>(pending.size()), pending.data(), MPI_STATUSES_IGNORE) != MPI_SUCCESS)
  {
    pending.clear();
    fail(RAF_INSITU_ERROR_MPI, "gathering the image rows to rank 0 failed");
  }
  pending.clear();
}

/// Rows of every rank (each `local` holds its rows, store order, or bottom to top with
/// `bottomUp`) gathered into one top-down image on rank 0 (an empty vector elsewhere).
/// Non-blocking: the gather is posted into `pending` (its counts kept in `keep`, a bottom-up
/// rank's rows put in order in `reversed`, until it completes), so that all channels of a view
/// travel at once and a rank waits once (waitAll), not once per channel.
void gatherChannel(MPI_Comm comm, int size, int rank, const int rows[2], const float* local,
  int width, int comps, bool bottomUp, const std::vector<int>& spans, std::vector<float>& out,
  std::vector<MPI_Request>& pending, std::deque<std::vector<int>>& keep,
  std::deque<std::vector<float>>& reversed)
{
  const int n = std::max(0, rows[1] - rows[0]);
  const std::size_t row = static_cast<std::size_t>(width) * static_cast<std::size_t>(comps);
  const int count = n * width * comps;
  if (bottomUp && n > 1)
  {
    // Reversed here, one copy per rank in parallel, so that the rows travel as one contiguous
    // block: MPI's single-copy transfer. A datatype walking the rows backwards copied nothing
    // but went in fragments, each a hand-shake between the ranks: as fast on an idle machine,
    // 3 to 20 times slower on average with the cores shared (measured with both).
    std::vector<float>* to = &out;
    if (size > 1)
    {
      reversed.emplace_back();
      to = &reversed.back();
    }
    to->resize(static_cast<std::size_t>(count));
    for (int j = 0; j < n; ++j)
    {
      std::copy(local + static_cast<std::size_t>(n - 1 - j) * row,
        local + static_cast<std::size_t>(n - j) * row, to->data() + static_cast<std::size_t>(j) * row);
    }
    if (size == 1)
    {
      return;
    }
    local = to->data();
  }
  if (size == 1)
  {
    out.assign(local, local + count);
    return;
  }
  keep.emplace_back();
  std::vector<int>& countsAndDispls = keep.back();
  if (rank == 0)
  {
    countsAndDispls.resize(2 * static_cast<std::size_t>(size));
    int end = 0;
    for (int r = 0; r < size; ++r)
    {
      const int b = spans[static_cast<std::size_t>(2 * r)], e = spans[static_cast<std::size_t>(2 * r + 1)];
      countsAndDispls[static_cast<std::size_t>(r)] = e > b ? (e - b) * width * comps : 0;
      countsAndDispls[static_cast<std::size_t>(size + r)] = e > b ? b * width * comps : 0;
      end = std::max(end, e);
    }
    out.assign(static_cast<std::size_t>(end) * width * comps, 0.0f);
  }
  MPI_Request request = MPI_REQUEST_NULL;
  if (MPI_Igatherv(local, count, MPI_FLOAT, out.data(), countsAndDispls.data(),
        countsAndDispls.data() + (rank == 0 ? size : 0), MPI_FLOAT, 0, comm, &request) != MPI_SUCCESS)
  {
    waitAll(pending);
    fail(RAF_INSITU_ERROR_MPI, "gathering the image rows to rank 0 failed");
  }
  pending.push_back(request);
}

Figures figuresOf(const EntryWriter::Done& done, std::string& localError, int& localCode)
{
  Figures f;
  f.bytes = done.bytes; // entries are counted when handed over (deliver)
  f.writeBehind = done.seconds;
  f.writeBehindCpu = done.cpuSeconds;
  if (!done.error.empty())
  {
    localError = done.error;
    localCode = RAF_INSITU_ERROR_WRITE;
  }
  return f;
}
}

EntryDelivery::EntryDelivery(const Context& context)
  : Ctx(context)
{
  if (context.rank == 0)
  {
    this->Writer.reset(new EntryWriter(WriteQueue));
  }
}

EntryDelivery::~EntryDelivery() = default;

Figures EntryDelivery::collect(std::string& localError, int& localCode)
{
  return this->Writer ? figuresOf(this->Writer->collect(), localError, localCode) : Figures();
}

Figures EntryDelivery::finish(std::string& localError, int& localCode)
{
  if (!this->Writer)
  {
    return Figures();
  }
  this->Writer->finish();
  const Figures f = figuresOf(this->Writer->collect(), localError, localCode);
  this->Writer.reset();
  return f;
}

void EntryDelivery::deliver(std::int64_t step, double time, int view, const PreparedBlock& p,
  const ViewImage& image, const char* path, double generateSeconds, Figures& f, bool& writing,
  std::string& localError, int& localCode)
{
  const Config& c = *this->Ctx.config;
  const Clock::time_point t1 = Clock::now();
  EntryData e;
  // A rank without a good image sends no rows and the span (-1, -1): rank 0 learns it here,
  // in the gather it makes anyway, and writes nothing (the error is agreed after the step).
  const bool failed = !localError.empty();
  const int rows[2] = { failed ? 0 : image.rows[0], failed ? 0 : image.rows[1] };
  int spans[2] = { failed ? -1 : rows[0], failed ? -1 : rows[1] };
  std::vector<int> all(static_cast<std::size_t>(2 * this->Ctx.size));
  if (this->Ctx.size > 1)
  {
    MPI_Gather(spans, 2, MPI_INT, all.data(), 2, MPI_INT, 0, this->Ctx.comm);
  }
  else
  {
    all = { spans[0], spans[1] };
  }
  for (int r = 0; r < this->Ctx.size && this->Ctx.rank == 0; ++r)
  {
    if (all[static_cast<std::size_t>(2 * r)] < 0)
    {
      writing = false; // some rank failed: no entry of this step
    }
  }
  const int W = image.width, N = image.bins;
  std::vector<MPI_Request> pending;
  std::deque<std::vector<int>> keep; // counts and displacements of the posted gathers
  std::deque<std::vector<float>> reversed; // bottom-up rows in order, until sent
  // F, T and the channels asked for of one set of channels (the RAF's or a layer's).
  auto gatherAll = [&](const ViewImage::Channels& from, EntryArrays& to)
  {
    gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, rows, from.attenuation,
      W, N, image.bottomUp, all, to.attenuation, pending, keep, reversed);
    gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, rows, from.transmittance,
      W, 1, image.bottomUp, all, to.transmittance, pending, keep, reversed);
    if (c.depthMoment)
    {
      gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, rows, from.depthMoment,
        W, N, image.bottomUp, all, to.depthMoment, pending, keep, reversed);
    }
    if (c.opticalDepth)
    {
      gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, rows,
        from.opticalDepth, W, N, image.bottomUp, all, to.opticalDepth, pending, keep, reversed);
    }
    if (c.opticalDepthMoments)
    {
      gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, rows, from.moment1, W, N,
        image.bottomUp, all, to.opticalDepthMoment1, pending, keep, reversed);
      gatherChannel(this->Ctx.comm, this->Ctx.size, this->Ctx.rank, rows, from.moment2, W, N,
        image.bottomUp, all, to.opticalDepthMoment2, pending, keep, reversed);
    }
    to.width = W;
    to.height = image.height;
    to.bins = N;
  };
  gatherAll({ image.attenuation, image.transmittance, image.depthMoment, image.opticalDepth,
              image.moment1, image.moment2 },
    e.arrays);
  // Every rank has the same layer count (the configuration's depth_layers).
  e.layers.resize(image.layers.size());
  for (std::size_t l = 0; l < image.layers.size(); ++l)
  {
    gatherAll(image.layers[l], e.layers[l]);
  }
  waitAll(pending);
  f.gather += since(t1);
  if (!writing)
  {
    return;
  }
  // Rank 0 writes; a failure is reported after the other views were computed (they are
  // collective), and no further entry of this step is written.
  const Clock::time_point t2 = Clock::now();
  try
  {
    e.timeStep = static_cast<int>(step);
    e.time = time;
    e.view = view;
    e.arrays.width = W;
    e.arrays.height = image.height;
    e.arrays.bins = N;
    // The one "result -> store entry" step, as the filter's store writer takes it, then what
    // only the adaptor knows.
    const auto& fields = image.fields;
    EntryMeta& m = e.meta;
    const OutputFields described = unpackOutputFields(
      [&fields](const char* name)
      {
        for (const FieldArray& a : fields)
        {
          if (a.name == name)
          {
            return a.values;
          }
        }
        return std::vector<double>();
      },
      "bottom_to_top");
    m = entryMetaOf(described);
    if (!e.layers.empty())
    {
      e.layerBoundaries = described.layerBoundaries;
    }
    if (m.timings.is_object())
    {
      m.timings["generate_s"] = generateSeconds + since(t1);
    }
    if (m.extra.is_object() && m.extra.contains("compositing"))
    {
      m.extra["compositing"]["processes"] = this->Ctx.size;
    }
    m.array = p.arrayName;
    m.component = c.component;
    m.rangeMode = c.customRange ? "custom" : "auto";
    m.source = sourceMeta(c, p);
    m.generator = std::string("raf_insitu ") + path + " " + version();
    Json ins = Json::object();
    ins["path"] = path;
    ins["time_step"] = step;
    ins["frequency"] = c.frequency;
    if (!m.extra.is_object())
    {
      m.extra = Json::object();
    }
    m.extra["insitu"] = ins;
    Encoding enc;
    enc.name = c.encoding;
    enc.params = c.encodingParams;
    // Appended by the writer thread (each entry atomically, in order); this waits only when
    // the queue is full.
    this->Writer->push(EntryWriter::Job{ c.output, std::move(e), std::move(enc) });
    f.entries += 1;
  }
  catch (const std::exception& ex)
  {
    localError = "rank 0 could not write view " + std::to_string(view) + " to " + c.output +
      ": " + ex.what();
    localCode = RAF_INSITU_ERROR_WRITE;
    writing = false;
  }
  f.write += since(t2);
}
}
}
