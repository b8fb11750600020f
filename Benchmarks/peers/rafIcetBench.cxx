// Compositing of interval attenuation functions: the project's schedules (2-3 swap, direct send,
// gather; raf::MpiCompositor) against IceT (the compositor ParaView ships) on the same data,
// plus the peak resident memory of each rank while it builds and composites its image.
//
//   mpiexec -np P rafIcetBench [--sizes 512,1024] [--bins 16,64] [--modes dense,sparse]
//                              [--volume 64] [--repeat 3] [--icet radixk,bswap] [--project 0,1,2]
//
// RAF composition is premultiplied "over" per channel with alpha = 1 - T (contract section 7:
// F = F_f + T_f F_b, T = T_f T_b), so the N bins and T of an IAF are ceil(N / 3) RGBA float
// images (R, G, B = three bins, A = 1 - T, the alpha shared) that IceT composites in BLEND mode
// with ordered compositing (icetCompositeOrder = the project's visibility order). IceT is given
// each rank's screen footprint as the valid-pixel viewport, so it sees the same sparsity.
//
// Modes: "dense" = P slabs across the view direction seen from close by, every block covering
// the whole image (every pixel of every rank is sent); "sparse" = a 3D block grid
// (MPI_Dims_create) seen from far away (zoom 0.4), so each block covers a small part of the
// image. The IAFs are computed with raf::Renderer (one thread per rank) from a Marschner-Lobb
// volume whose blocks share their boundary points.
//
// Checked, per case: IceT's composited F and T (collected on rank 0) equal the project's 2-3
// swap result gathered on rank 0, max |difference| reported; direct send and gather against
// 2-3 swap likewise. Timed: the slowest rank, best of --repeat, each run starting from a copy of
// the local IAF after a barrier, after one untimed first call (both sides keep their buffers
// between calls: one raf::MpiCompositor per strategy, one IceT context). The project's time is MpiCompositor::composite (pack, send,
// composite, leaving every rank its rows). IceT's time "icet_s" is the ceil(N/3)
// icetCompositeImage calls with ICET_COLLECT_IMAGES off (the result left distributed, as the
// project leaves it); "icet_total_s" adds packing each RGBA image from the IAF and copying the
// composited pixels out of IceT's buffer (IceT reuses it on the next call).
//
// For 2-3 swap, "exchange_s" is the transfer bound of the stage measured in the same job: all P
// ranks at once send the busiest rank's bytes (in messages of its mean transfer size) to a
// neighbour and receive as much, bare MPI, no compositing.
//
// Memory: VmHWM is reset (/proc/self/clear_refs, "5") before each phase and read after; rank 0
// prints the largest increase over the resident size at the reset, with the image bytes.
// Rank 0 prints one JSON object per line.
#include "rafBenchCommon.h"
#include "rafCompositeSchedule.h"
#include "rafDistributedRaf.h"
#include "rafFootprint.h"
#include "rafImage.h"
#include "rafMpiCompositor.h"
#include "rafRenderer.h"
#include "rafVisibilityOrder.h"

#include <IceT.h>
#include <IceTMPI.h>
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using rafbench::marschnerLobb;
using rafbench::maxOver;
using rafbench::now;
using rafbench::parseList;
using rafbench::parseNames;
using rafbench::sumOver;

/// kB value of a "Name:   123 kB" line of /proc/self/status.
double statusKb(const char* name)
{
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(name);
  while (std::getline(in, line))
  {
    if (line.compare(0, n, name) == 0 && line.size() > n && line[n] == ':')
    {
      return std::atof(line.c_str() + n + 1);
    }
  }
  return -1;
}

/// Resets the peak resident size (Linux >= 4.0) and returns the resident size now, in bytes.
double resetPeak()
{
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.close();
  return statusKb("VmRSS") * 1024.0;
}

double peakBytes()
{
  return statusKb("VmHWM") * 1024.0;
}


/// One rank's block: values with shared boundary points, its box, owner box.
struct Block
{
  std::vector<float> values;
  raf::GridGeometry grid;
  raf::Box box;
  raf::OwnerBox owner;
};

Block makeBlock(int n, const int dims[3], const int coords[3])
{
  Block b;
  const double h = 2.0 / (n - 1);
  raf::Box global;
  for (int a = 0; a < 3; ++a)
  {
    b.grid.origin[a] = -1.0;
    b.grid.spacing[a] = h;
    const int cells = n - 1;
    b.grid.extent[2 * a] = static_cast<int>(static_cast<long>(cells) * coords[a] / dims[a]);
    b.grid.extent[2 * a + 1] = static_cast<int>(static_cast<long>(cells) * (coords[a] + 1) / dims[a]);
    global.lo[a] = -1.0;
    global.hi[a] = 1.0;
  }
  for (int k = b.grid.extent[4]; k <= b.grid.extent[5]; ++k)
    for (int j = b.grid.extent[2]; j <= b.grid.extent[3]; ++j)
      for (int i = b.grid.extent[0]; i <= b.grid.extent[1]; ++i)
      {
        b.values.push_back(static_cast<float>(marschnerLobb(-1 + h * i, -1 + h * j, -1 + h * k)));
      }
  b.box = b.grid.bounds();
  b.owner = raf::OwnerBox::block(b.box, global);
  return b;
}

/// Gathers a distributed final image (each rank: rows [r0, r1) of F and T) on rank 0.
void gatherPieces(const raf::RafPiece& piece, int S, int N, std::vector<float>& F, std::vector<float>& T)
{
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int span[2] = { piece.rows.begin, piece.rows.end };
  std::vector<int> spans(2 * static_cast<std::size_t>(size));
  MPI_Gather(span, 2, MPI_INT, spans.data(), 2, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> countsF(size), countsT(size), displF(size), displT(size);
  for (int r = 0; r < size; ++r)
  {
    const int rows = std::max(0, spans[2 * r + 1] - spans[2 * r]);
    countsF[r] = rows * S * N;
    countsT[r] = rows * S;
    displF[r] = spans[2 * r] * S * N;
    displT[r] = spans[2 * r] * S;
  }
  if (rank == 0)
  {
    F.assign(static_cast<std::size_t>(S) * S * N, 0.0f);
    T.assign(static_cast<std::size_t>(S) * S, 1.0f);
  }
  const int myRows = piece.rows.size();
  MPI_Gatherv(piece.image.attenuation.data(), myRows * S * N, MPI_FLOAT, F.data(), countsF.data(),
    displF.data(), MPI_FLOAT, 0, MPI_COMM_WORLD);
  MPI_Gatherv(piece.image.transmittance.data(), myRows * S, MPI_FLOAT, T.data(), countsT.data(),
    displT.data(), MPI_FLOAT, 0, MPI_COMM_WORLD);
}

double maxDiff(const std::vector<float>& a, const std::vector<float>& b)
{
  double m = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
  {
    m = std::max(m, static_cast<double>(std::fabs(a[i] - b[i])));
  }
  return m;
}

struct IcetRun
{
  double composite = 0; ///< the icetCompositeImage calls
  double total = 0;     ///< plus packing and copying out
  double bytesSent = 0; ///< ICET_BYTES_SENT summed over the calls
};

/// Composites `local` with IceT as ceil(N/3) RGBA float images. With collect on, the full image
/// lands on rank 0 in F/T; otherwise each rank copies its part of the result into F/T.
IcetRun icetComposite(const raf::RafImage& local, const raf::PixelRect& rect, bool collect,
  std::vector<float>& rgba, std::vector<float>& F, std::vector<float>& T)
{
  const int S = local.width, N = local.bins, images = (N + 2) / 3;
  const std::size_t px = static_cast<std::size_t>(S) * S;
  if (collect)
  {
    icetEnable(ICET_COLLECT_IMAGES);
  }
  else
  {
    icetDisable(ICET_COLLECT_IMAGES);
  }
  int myRank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &myRank);
  if (collect && myRank == 0 && F.size() != px * N)
  {
    // (only rank 0 receives the collected image; the caller allocates it beforehand)
    F.assign(px * N, 0.0f);
    T.assign(px, 1.0f);
  }
  if (rgba.size() != px * 4)
  {
    rgba.assign(px * 4, 0.0f);
  }
  const IceTInt viewport[4] = { rect.x0, rect.y0, std::max(0, rect.x1 - rect.x0),
    std::max(0, rect.y1 - rect.y0) };
  const IceTFloat background[4] = { 0, 0, 0, 0 };
  IcetRun run;
  const double t0 = now();
  for (int j = 0; j < images; ++j)
  {
    // Pack bins 3j..3j+2 and 1 - T of the valid rectangle.
    for (int y = rect.y0; y < rect.y1; ++y)
    {
      for (int x = rect.x0; x < rect.x1; ++x)
      {
        const std::size_t p = static_cast<std::size_t>(y) * S + x;
        const float* f = local.attenuation.data() + p * N;
        float* o = rgba.data() + 4 * p;
        for (int c = 0; c < 3; ++c)
        {
          const int k = 3 * j + c;
          o[c] = k < N ? f[k] : 0.0f;
        }
        o[3] = 1.0f - local.transmittance[p];
      }
    }
    const double c0 = now();
    IceTImage result = icetCompositeImage(rgba.data(), nullptr, viewport, nullptr, nullptr, background);
    run.composite += now() - c0;
    IceTDouble sent = 0;
    icetGetDoublev(ICET_BYTES_SENT, &sent);
    run.bytesSent += sent;
    // Copy out what this rank holds of the result.
    IceTInt offset = 0, count = 0;
    if (collect)
    {
      int rank;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      if (rank == 0 && !icetImageIsNull(result))
      {
        count = icetImageGetNumPixels(result);
      }
    }
    else
    {
      icetGetIntegerv(ICET_VALID_PIXELS_OFFSET, &offset);
      icetGetIntegerv(ICET_VALID_PIXELS_NUM, &count);
    }
    if (count > 0 && !icetImageIsNull(result))
    {
      // Collected: the whole image into F/T (full size, rank 0). Distributed: this rank's
      // pixels [offset, offset + count) into F/T holding just those.
      if (!collect && F.size() < static_cast<std::size_t>(count) * N)
      {
        F.resize(static_cast<std::size_t>(count) * N);
        T.resize(static_cast<std::size_t>(count));
      }
      const IceTFloat* c = icetImageGetColorcf(result);
      for (IceTInt q = offset; q < offset + count; ++q)
      {
        const std::size_t p = static_cast<std::size_t>(q);
        const std::size_t o = collect ? p : static_cast<std::size_t>(q - offset);
        for (int ch = 0; ch < 3; ++ch)
        {
          const int k = 3 * j + ch;
          if (k < N)
          {
            F[o * N + k] = c[4 * p + ch];
          }
        }
        if (j == 0)
        {
          T[o] = 1.0f - c[4 * p + 3];
        }
      }
    }
  }
  run.total = now() - t0;
  return run;
}

IceTEnum icetStrategyOf(const std::string& name)
{
  if (name == "bswap")
    return ICET_SINGLE_IMAGE_STRATEGY_BSWAP;
  if (name == "tree")
    return ICET_SINGLE_IMAGE_STRATEGY_TREE;
  if (name == "radixkr")
    return ICET_SINGLE_IMAGE_STRATEGY_RADIXKR;
  return ICET_SINGLE_IMAGE_STRATEGY_RADIXK;
}
}

int main(int argc, char** argv)
{
  MPI_Init(&argc, &argv);
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  std::vector<int> sizes = { 512, 1024 }, binsList = { 16, 64 };
  std::vector<std::string> modes = { "dense", "sparse" }, icetNames = { "radixk", "bswap" };
  int n = 64, repeat = 3;
  std::vector<int> projectStrategies = { 0, 1, 2 };
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--sizes") sizes = parseList(v);
    else if (k == "--bins") binsList = parseList(v);
    else if (k == "--modes") modes = parseNames(v);
    else if (k == "--volume") n = std::atoi(v.c_str());
    else if (k == "--repeat") repeat = std::atoi(v.c_str());
    else if (k == "--icet") icetNames = parseNames(v);
    else if (k == "--project") projectStrategies = parseList(v);
  }

  IceTCommunicator icomm = icetCreateMPICommunicator(MPI_COMM_WORLD);
  IceTContext context = icetCreateContext(icomm);
  icetDiagnostics(ICET_DIAG_ERRORS | ICET_DIAG_ALL_NODES);
  icetStrategy(ICET_STRATEGY_SEQUENTIAL);
  icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
  icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);
  icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
  icetEnable(ICET_ORDERED_COMPOSITE);
  icetDisable(ICET_CORRECT_COLORED_BACKGROUND);

  const std::vector<std::array<double, 2>> opacityPoints = { { 0.0, 0.0 }, { 0.35, 0.0 },
    { 0.55, 0.25 }, { 0.75, 0.6 }, { 1.0, 0.9 } };
  const raf::OpacityFunction opacity(opacityPoints);
  raf::SamplingSettings sampling;
  sampling.sampleDistance = 2.0 / (n - 1); // one sample per cell: the content matters, not its cost
  sampling.unitDistance = 0.05;
  raf::Box global;
  for (int a = 0; a < 3; ++a)
  {
    global.lo[a] = -1;
    global.hi[a] = 1;
  }

  for (const std::string& mode : modes)
  {
    int dims[3] = { 1, 1, size };
    raf::CameraSpec cam;
    if (mode == "dense")
    {
      cam.position = raf::Vec3(0.0, 0.0, 2.5);
      cam.focalPoint = raf::Vec3(0.0, 0.0, 0.0);
      cam.viewUp = raf::Vec3(0.0, 1.0, 0.0);
      cam.viewAngle = 30.0;
    }
    else
    {
      dims[0] = dims[1] = dims[2] = 0;
      MPI_Dims_create(size, 3, dims);
      cam = raf::defaultCamera(global, 30.0, 25.0, 0.4);
    }
    const int coords[3] = { rank % dims[0], (rank / dims[0]) % dims[1], rank / (dims[0] * dims[1]) };
    Block block = makeBlock(n, dims, coords);
    std::vector<double> boxFlat(6 * static_cast<std::size_t>(size));
    double mine[6] = { block.box.lo[0], block.box.lo[1], block.box.lo[2], block.box.hi[0],
      block.box.hi[1], block.box.hi[2] };
    MPI_Allgather(mine, 6, MPI_DOUBLE, boxFlat.data(), 6, MPI_DOUBLE, MPI_COMM_WORLD);
    std::vector<raf::Box> boxes(static_cast<std::size_t>(size));
    for (int r = 0; r < size; ++r)
    {
      for (int a = 0; a < 3; ++a)
      {
        boxes[r].lo[a] = boxFlat[6 * r + a];
        boxes[r].hi[a] = boxFlat[6 * r + 3 + a];
      }
    }
    const std::vector<int> order = raf::visibilityOrder(boxes, std::vector<bool>(size, false), cam);
    std::vector<IceTInt> icetOrder(order.begin(), order.end());
    icetCompositeOrder(icetOrder.data());

    for (int S : sizes)
    {
      const raf::RayCamera camera(cam, S, S);
      icetResetTiles();
      icetAddTile(0, 0, S, S, 0);
      icetPhysicalRenderSize(S, S);
      raf::BlockData data;
      data.type = raf::ScalarType::Float32;
      data.values = block.values.data();
      data.grid = block.grid;
      data.owner = block.owner;
      const raf::Renderer renderer(camera, data, sampling, opacity);
      const raf::PixelRect rect = raf::footprint(camera, block.owner.box);
      for (int N : binsList)
      {
        const raf::BinSpec bins(N, 0.0, 1.0);
        const double imageBytes = static_cast<double>(S) * S * (N + 1) * 4.0;
        // --- construction (memory: the image the rank must hold)
        MPI_Barrier(MPI_COMM_WORLD);
        const double rss0 = resetPeak();
        const double b0 = now();
        raf::RafImage local(S, S, N, false, false);
        if (!rect.empty())
        {
          renderer.renderRaf(bins, local.target(false), rect.y0, rect.y1, rect.x0, rect.x1);
        }
        const double buildS = maxOver(now() - b0);
        const double buildPeak = maxOver(peakBytes() - rss0);
        const double validPx = sumOver(static_cast<double>(rect.pixels())) / size;

        std::ostringstream js;
        js << "{\"processes\": " << size << ", \"mode\": \"" << mode << "\", \"decomposition\": ["
           << dims[0] << ", " << dims[1] << ", " << dims[2] << "], \"volume\": " << n
           << ", \"image\": " << S << ", \"bins\": " << N << ", \"repeat\": " << repeat << ", \"image_bytes\": " << imageBytes
           << ", \"mean_footprint_fraction\": " << validPx / (static_cast<double>(S) * S)
           << ", \"construction_s\": " << buildS
           << ", \"construction_peak_increase_bytes_max_rank\": " << buildPeak << ", \"project\": [";

        // --- the project's three schedules
        std::vector<float> refF, refT;
        const char* names[3] = { "2-3 swap", "direct send", "gather" };
        for (std::size_t si = 0; si < projectStrategies.size(); ++si)
        {
          const int s = projectStrategies[si];
          const raf::CompositeSchedule schedule(static_cast<raf::CompositeStrategy>(s), size, S);
          double best = 1e30, peak = 0, bytesMax = 0, bytesSum = 0, messages = 0;
          raf::RafPiece keep;
          // One compositor per strategy, kept across calls as the filter and the adaptor keep
          // theirs (IceT keeps its buffers in its context the same way); r = -1 is the first
          // call, which allocates the buffers: its memory counts, its time does not (IceT's
          // first call is its check call below).
          raf::MpiCompositor compositor(MPI_COMM_WORLD);
          for (int r = -1; r < repeat; ++r)
          {
            raf::RafImage copy = local;
            MPI_Barrier(MPI_COMM_WORLD);
            const double rss = resetPeak();
            const double t0 = now();
            raf::RafPiece piece = compositor.composite(schedule, order, std::move(copy), rect);
            const double t = maxOver(now() - t0);
            peak = std::max(peak, maxOver(peakBytes() - rss));
            if (r >= 0)
            {
              best = std::min(best, t);
            }
            bytesMax = maxOver(static_cast<double>(compositor.stats().bytesSent));
            bytesSum = sumOver(static_cast<double>(compositor.stats().bytesSent));
            messages = sumOver(static_cast<double>(compositor.stats().messagesSent));
            if (r == repeat - 1)
            {
              keep = std::move(piece);
            }
          }
          std::vector<float> F, T;
          gatherPieces(keep, S, N, F, T);
          double diff = 0;
          if (rank == 0)
          {
            if (s == 0)
            {
              refF = std::move(F);
              refT = std::move(T);
            }
            else
            {
              diff = std::max(maxDiff(F, refF), maxDiff(T, refT));
            }
          }
          // The physical bound of the P-rank stage, measured in this job: every rank at once
          // sends what the busiest rank sent, in as many messages of its mean size, to the next
          // rank (from its own image: data out of cache, as the compositor's) and receives as
          // much from the one before; time of the slowest rank, best of --repeat.
          double exchange = 0;
          if (s == 0 && bytesMax > 0)
          {
            const int msgs = std::max(1, static_cast<int>(messages / size + 0.5));
            const std::size_t m = static_cast<std::size_t>(bytesMax / msgs);
            const std::size_t have = local.attenuation.size() * sizeof(float);
            std::vector<char> in(m);
            const char* from = reinterpret_cast<const char*>(local.attenuation.data());
            exchange = 1e30;
            for (int r = 0; r < std::max(1, repeat); ++r)
            {
              MPI_Barrier(MPI_COMM_WORLD);
              const double t0 = now();
              for (int i = 0; i < msgs; ++i)
              {
                MPI_Request req[2];
                const std::size_t at = m <= have ? (static_cast<std::size_t>(i) * m) % (have - m + 1) : 0;
                MPI_Irecv(in.data(), static_cast<int>(m), MPI_BYTE, (rank + size - 1) % size, 7,
                  MPI_COMM_WORLD, &req[0]);
                MPI_Isend(const_cast<char*>(from + at), static_cast<int>(std::min(m, have)), MPI_BYTE,
                  (rank + 1) % size, 7, MPI_COMM_WORLD, &req[1]);
                MPI_Waitall(2, req, MPI_STATUSES_IGNORE);
              }
              exchange = std::min(exchange, maxOver(now() - t0));
            }
          }
          js << (si ? ", " : "") << "{\"strategy\": \"" << names[s] << "\", \"seconds\": " << best
             << ", \"stages\": " << schedule.stages() << ", \"messages\": " << messages
             << ", \"bytes_sent_max_rank\": " << bytesMax << ", \"bytes_sent_total\": " << bytesSum
             << ", \"peak_increase_bytes_max_rank\": " << peak
             << ", \"max_abs_diff_vs_2-3_swap\": " << diff;
          if (s == 0)
          {
            js << ", \"exchange_s\": " << exchange;
          }
          js << "}";
        }
        js << "], \"icet\": [";

        // --- IceT, same data and order
        std::vector<float> rgba, F, T;
        for (std::size_t q = 0; q < icetNames.size(); ++q)
        {
          icetSingleImageStrategy(icetStrategyOf(icetNames[q]));
          // Check: collected on rank 0, against the project's 2-3 swap result.
          // The full-size check image (rank 0) is this benchmark's, not IceT's: allocate and
          // touch it before the memory measurement starts.
          F.assign(rank == 0 ? static_cast<std::size_t>(S) * S * N : 0, 0.0f);
          T.assign(rank == 0 ? static_cast<std::size_t>(S) * S : 0, 1.0f);
          MPI_Barrier(MPI_COMM_WORLD);
          const double rssIcet = resetPeak();
          icetComposite(local, rect, true, rgba, F, T);
          // IceT keeps its buffers in its context: the first call at a new size allocates them.
          double peak = maxOver(peakBytes() - rssIcet);
          double diffF = 0, diffT = 0;
          if (rank == 0)
          {
            diffF = maxDiff(F, refF);
            diffT = maxDiff(T, refT);
          }
          double best = 1e30, bestTotal = 1e30, bytesMax = 0, bytesSum = 0;
          std::vector<float>().swap(F);
          std::vector<float>().swap(T);
          for (int r = 0; r < repeat; ++r) // the check call above was the warm-up
          {
            MPI_Barrier(MPI_COMM_WORLD);
            const double rss = resetPeak();
            const IcetRun run = icetComposite(local, rect, false, rgba, F, T);
            const double t = maxOver(run.composite), total = maxOver(run.total);
            const double pk = maxOver(peakBytes() - rss);
            bytesMax = maxOver(run.bytesSent);
            bytesSum = sumOver(run.bytesSent);
            peak = std::max(peak, pk);
            best = std::min(best, t);
            bestTotal = std::min(bestTotal, total);
          }
          js << (q ? ", " : "") << "{\"strategy\": \"IceT " << icetNames[q]
             << "\", \"seconds\": " << best << ", \"seconds_with_packing\": " << bestTotal
             << ", \"calls\": " << (N + 2) / 3 << ", \"bytes_sent_max_rank\": " << bytesMax
             << ", \"bytes_sent_total\": " << bytesSum
             << ", \"peak_increase_bytes_max_rank\": " << peak
             << ", \"max_abs_diff_F_vs_2-3_swap\": " << diffF
             << ", \"max_abs_diff_T_vs_2-3_swap\": " << diffT << "}";
        }
        js << "]}";
        if (rank == 0)
        {
          std::printf("%s\n", js.str().c_str());
          std::fflush(stdout);
        }
      }
    }
  }
  icetDestroyContext(context);
  icetDestroyMPICommunicator(icomm);
  MPI_Finalize();
  return 0;
}
