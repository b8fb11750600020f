// Per-phase times of the distributed RAF on this machine (the paper's Table 1): boundary
// exchange, IAF construction, IAF compositing (2-3 swap, direct send, gather) and writing, with
// the bytes each rank sent, against the MPI bandwidth measured in the same run.
//
//   mpiexec -np P rafCompositeBench [--volume N] [--size S] [--bins B] [--repeat R]
//
// Each rank makes its own block of an analytic volume (Marschner-Lobb on [-1,1]^3, N^3 points)
// in a 3D block decomposition (MPI_Dims_create) with disjoint points, as a simulation has them,
// so the boundary exchange runs. Rank 0 prints one JSON object.
#include "rafBenchCommon.h"
#include "rafDistributedRaf.h"
#include "rafMpiCompositor.h"
#include "rafVisibilityOrder.h"

#include <mpi.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

/// Point-to-point bandwidth (bytes/s) and latency (s) between ranks 0 and 1, by ping-pong.
void pingPong(double& bandwidth, double& latency)
{
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  bandwidth = latency = 0;
  if (size < 2)
  {
    return;
  }
  std::vector<char> buf(64 << 20);
  for (int pass = 0; pass < 2; ++pass)
  {
    const int bytes = pass == 0 ? 8 : static_cast<int>(buf.size());
    const int reps = pass == 0 ? 200 : 5;
    const double t = rafbench::pingPongOneWay(buf, bytes, reps);
    if (pass == 0)
    {
      latency = t;
    }
    else
    {
      bandwidth = bytes / t;
    }
  }
  MPI_Bcast(&bandwidth, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  MPI_Bcast(&latency, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
}

}

int main(int argc, char** argv)
{
  MPI_Init(&argc, &argv);
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int n = 160, S = 512, bins = 16, repeat = 3;
  std::string out = "";
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string k = argv[i];
    if (k == "--volume") n = std::atoi(argv[i + 1]);
    else if (k == "--size") S = std::atoi(argv[i + 1]);
    else if (k == "--bins") bins = std::atoi(argv[i + 1]);
    else if (k == "--repeat") repeat = std::atoi(argv[i + 1]);
    else if (k == "--write") out = argv[i + 1];
  }
  // 3D block decomposition with disjoint points.
  int dims[3] = { 0, 0, 0 };
  MPI_Dims_create(size, 3, dims);
  int coords[3] = { rank % dims[0], (rank / dims[0]) % dims[1], rank / (dims[0] * dims[1]) };
  raf::LocalBlock block;
  block.type = raf::ScalarType::Float32;
  block.whole = { 0, n - 1, 0, n - 1, 0, n - 1 };
  const double h = 2.0 / (n - 1);
  for (int a = 0; a < 3; ++a)
  {
    block.grid.origin[a] = -1.0;
    block.grid.spacing[a] = h;
    block.grid.extent[2 * a] = static_cast<int>(static_cast<long>(n) * coords[a] / dims[a]);
    block.grid.extent[2 * a + 1] = static_cast<int>(static_cast<long>(n) * (coords[a] + 1) / dims[a]) - 1;
  }
  std::vector<float> values;
  for (int k = block.grid.extent[4]; k <= block.grid.extent[5]; ++k)
    for (int j = block.grid.extent[2]; j <= block.grid.extent[3]; ++j)
      for (int i = block.grid.extent[0]; i <= block.grid.extent[1]; ++i)
      {
        values.push_back(static_cast<float>(marschnerLobb(-1 + h * i, -1 + h * j, -1 + h * k)));
      }
  block.values = values.data();

  double bandwidth, latency;
  pingPong(bandwidth, latency);

  raf::RafRequest req;
  req.bins = bins;
  req.width = req.height = S;
  req.azimuth = 30;
  req.elevation = 25;
  req.opacity = { { 0.0, 0.0 }, { 0.35, 0.0 }, { 0.55, 0.25 }, { 0.75, 0.6 }, { 1.0, 0.9 } };
  req.unitDistance = 0.05;
  req.separatePhases = true;
  const char* names[3] = { "2-3 swap", "direct send", "gather" };
  std::string json = "{";
  char line[1024];
  std::snprintf(line, sizeof line,
    "\"processes\": %d, \"decomposition\": [%d, %d, %d], \"volume\": %d, \"image\": %d, "
    "\"bins\": %d, \"mpi_bandwidth_bytes_per_s\": %.6g, \"mpi_latency_s\": %.6g, \"runs\": [",
    size, dims[0], dims[1], dims[2], n, S, bins, bandwidth, latency);
  json += line;
  for (int s = 0; s < 3; ++s)
  {
    req.strategy = static_cast<raf::CompositeStrategy>(s);
    double best[5] = { 1e30, 1e30, 1e30, 1e30, 1e30 };
    double sentBytes = 0, sentMax = 0, messages = 0, exchangeBytes = 0;
    for (int r = 0; r < repeat; ++r)
    {
      MPI_Barrier(MPI_COMM_WORLD);
      const double t0 = now();
      raf::RafResult res = raf::computeDistributedRaf(MPI_COMM_WORLD, block, req, raf::threadPool(1));
      const double total = maxOver(now() - t0);
      // Writing: every rank writes its rows of F into one shared file with MPI-IO.
      double write = 0;
      if (!out.empty())
      {
        MPI_Barrier(MPI_COMM_WORLD);
        const double w0 = now();
        MPI_File fh;
        MPI_File_open(MPI_COMM_WORLD, out.c_str(), MPI_MODE_CREATE | MPI_MODE_WRONLY, MPI_INFO_NULL, &fh);
        const MPI_Offset at = static_cast<MPI_Offset>(res.piece.rows.begin) * S * bins * 4;
        MPI_File_write_at_all(fh, at, res.piece.image.attenuation.data(),
          static_cast<int>(res.piece.image.attenuation.size()), MPI_FLOAT, MPI_STATUS_IGNORE);
        MPI_File_close(&fh);
        write = maxOver(now() - w0);
      }
      const double t[5] = { maxOver(res.timings.exchange), maxOver(res.timings.sampling),
        maxOver(res.timings.compositing), write, total };
      for (int i = 0; i < 5; ++i)
      {
        best[i] = std::min(best[i], t[i]);
      }
      sentBytes = sumOver(static_cast<double>(res.composite.bytesSent));
      sentMax = maxOver(static_cast<double>(res.composite.bytesSent));
      messages = sumOver(static_cast<double>(res.composite.messagesSent));
      exchangeBytes = sumOver(static_cast<double>(res.exchange.bytesSent));
    }
    // Lower bound: each rank must send at least (1 - 1/P) of its full image of N + 1 floats.
    const double image = static_cast<double>(S) * S * (bins + 1) * 4.0;
    const double bound = size > 1 ? image * (1.0 - 1.0 / size) : 0.0;
    std::snprintf(line, sizeof line,
      "%s{\"strategy\": \"%s\", \"exchange_s\": %.6g, \"construction_s\": %.6g, "
      "\"compositing_s\": %.6g, \"writing_s\": %.6g, \"total_s\": %.6g, \"messages\": %.0f, "
      "\"bytes_sent_total\": %.0f, \"bytes_sent_max_rank\": %.0f, \"boundary_bytes_total\": %.0f, "
      "\"lower_bound_bytes_per_rank\": %.0f, \"compositing_over_bound_time\": %.4g}",
      s ? ", " : "", names[s], best[0], best[1], best[2], best[3], best[4], messages, sentBytes,
      sentMax, exchangeBytes, bound,
      bound > 0 && bandwidth > 0 ? best[2] / (bound / bandwidth) : 0.0);
    json += line;
  }
  json += "]}";
  if (rank == 0)
  {
    std::printf("%s\n", json.c_str());
  }
  MPI_Finalize();
  return 0;
}
