// This machine's physical limits, for the peer benchmark's "limits" section.
//
//   mpiexec -np 2 rafLimits pingpong        MPI ping-pong between ranks 0 and 1: half round trip
//                                          for 8 B .. 256 MiB, latency and bandwidth
//   mpiexec -np P rafLimits exchange        every rank sends to the next and receives from the
//                                          one before at the same time (a ring), 1 .. 256 MiB:
//                                          the bandwidth one rank gets when all P exchange at once
//   rafLimits stream [--threads 1,2]       stream-like copy (c = a) and triad (a = b + s c) over
//                                          256 MiB float arrays, GB/s counting bytes read + written
//   rafLimits sampling [--threads 1,2]     samples/s of the project's RAF ray marching (16 bins)
//                                          and of bare trilinear sampling (raf::GridView) along
//                                          the same rays, 256^3 Marschner-Lobb, 512^2, default
//                                          view (azimuth 30, elevation 25), dt = half a spacing
//   rafLimits over                         raf::compositeOver throughput (pixels x (N + 1) floats)
//
// Each mode prints one JSON object.
#include "rafBenchCommon.h"
#include "rafBins.h"
#include "rafCamera.h"
#include "rafDistributedRaf.h"
#include "rafGrid.h"
#include "rafImage.h"
#include "rafRenderer.h"
#include "rafMpiCompositor.h"
#include "rafTransferFunction.h"

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace
{
using rafbench::marschnerLobb;
using rafbench::maxOver;
using rafbench::now;
using rafbench::parseList;
using rafbench::parseNames;
using rafbench::sumOver;

/// Rows [0, n) in chunks of `chunk` rows taken by `threads` threads as they finish (as the
/// filter's vtkSMPTools loop does), so that uneven rows do not leave a thread idle.
template <typename F>
void parallelRows(int threads, int n, int chunk, F&& body)
{
  std::atomic<int> next{ 0 };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
  {
    pool.emplace_back(
      [&]()
      {
        for (int b = next.fetch_add(chunk); b < n; b = next.fetch_add(chunk))
        {
          body(b, std::min(n, b + chunk));
        }
      });
  }
  for (auto& th : pool)
  {
    th.join();
  }
}

template <typename F>
void parallel(int threads, std::size_t n, F&& body)
{
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
  {
    const std::size_t b = n * t / threads, e = n * (t + 1) / threads;
    pool.emplace_back([&body, b, e]() { body(b, e); });
  }
  for (auto& th : pool)
  {
    th.join();
  }
}

int pingpong()
{
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size < 2)
  {
    std::fprintf(stderr, "pingpong needs 2 ranks\n");
    return 1;
  }
  // up to the largest transfer of the compositing benchmark (64 bins, 1024^2: 136-239 MB sent by
  // the busiest rank), so that its bound is measured at its size rather than extrapolated
  std::vector<char> buf(256 << 20, 1);
  std::string json = "{\"mode\": \"pingpong\", \"points\": [";
  const int sizes[] = { 8, 1024, 16384, 65536, 262144, 1 << 20, 4 << 20, 16 << 20, 64 << 20,
    128 << 20, 256 << 20 };
  bool first = true;
  double latency = 0, bandwidth = 0;
  for (int bytes : sizes)
  {
    const int reps = bytes <= 65536 ? 2000 : (bytes <= (1 << 20) ? 200 : (bytes <= (64 << 20) ? 10 : 4));
    double best = 1e30;
    for (int pass = 0; pass < 3; ++pass)
    {
      best = std::min(best, rafbench::pingPongOneWay(buf, bytes, reps));
    }
    if (bytes == 8)
    {
      latency = best;
    }
    bandwidth = std::max(bandwidth, bytes / best);
    char line[200];
    std::snprintf(line, sizeof line, "%s{\"bytes\": %d, \"one_way_s\": %.6g, \"bytes_per_s\": %.6g}",
      first ? "" : ", ", bytes, best, bytes / best);
    json += line;
    first = false;
  }
  char line[200];
  std::snprintf(line, sizeof line, "], \"latency_s\": %.6g, \"bandwidth_bytes_per_s\": %.6g}",
    latency, bandwidth);
  json += line;
  if (rank == 0)
  {
    std::printf("%s\n", json.c_str());
  }
  return 0;
}

// The bandwidth of one rank while all P ranks move data at once: each sends `bytes` to the next
// rank and receives as many from the one before (non-blocking, posted together), the time of the
// slowest rank, best of 3 passes. On a shared-memory machine the ranks share the memory bandwidth
// and, with more ranks than cores, the cores: this is the rate a compositing stage in which every
// rank sends and receives can reach, where the ping-pong (one message in flight, two ranks on
// two idle cores) is the rate of a lone transfer.
int exchange()
{
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size < 2)
  {
    std::fprintf(stderr, "exchange needs at least 2 ranks\n");
    return 1;
  }
  const int sizes[] = { 1 << 20, 4 << 20, 16 << 20, 64 << 20, 256 << 20 };
  std::vector<char> out(256 << 20, 1), in(256 << 20, 0);
  const int right = (rank + 1) % size, left = (rank + size - 1) % size;
  std::string json = "{\"mode\": \"exchange\", \"processes\": " + std::to_string(size) + ", \"points\": [";
  bool first = true;
  for (int bytes : sizes)
  {
    const int reps = bytes <= (4 << 20) ? 40 : (bytes <= (64 << 20) ? 6 : 3);
    double best = 1e30;
    for (int pass = 0; pass < 3; ++pass)
    {
      MPI_Barrier(MPI_COMM_WORLD);
      const double t0 = now();
      for (int i = 0; i < reps; ++i)
      {
        MPI_Request req[2];
        MPI_Irecv(in.data(), bytes, MPI_BYTE, left, 2, MPI_COMM_WORLD, &req[0]);
        MPI_Isend(out.data(), bytes, MPI_BYTE, right, 2, MPI_COMM_WORLD, &req[1]);
        MPI_Waitall(2, req, MPI_STATUSES_IGNORE);
      }
      best = std::min(best, maxOver((now() - t0) / reps));
    }
    char line[200];
    std::snprintf(line, sizeof line, "%s{\"bytes\": %d, \"seconds\": %.6g, \"bytes_per_s\": %.6g}",
      first ? "" : ", ", bytes, best, bytes / best);
    json += line;
    first = false;
  }
  json += "]}";
  if (rank == 0)
  {
    std::printf("%s\n", json.c_str());
  }
  return 0;
}

int stream(const std::vector<int>& threadsList)
{
  const std::size_t n = 64u << 20; // floats: 256 MiB per array
  std::vector<float> a(n, 1.0f), b(n, 2.0f), c(n, 0.0f);
  std::string json = "{\"mode\": \"stream\", \"array_bytes\": " + std::to_string(n * 4) + ", \"runs\": [";
  bool first = true;
  for (int threads : threadsList)
  {
    // First touch by the same threads.
    parallel(threads, n, [&](std::size_t s, std::size_t e) { std::fill(c.begin() + s, c.begin() + e, 0.0f); });
    double copy = 1e30, triad = 1e30;
    for (int r = 0; r < 5; ++r)
    {
      double t0 = now();
      parallel(threads, n, [&](std::size_t s, std::size_t e) { std::memcpy(c.data() + s, a.data() + s, (e - s) * 4); });
      copy = std::min(copy, now() - t0);
      t0 = now();
      parallel(threads, n,
        [&](std::size_t s, std::size_t e)
        {
          float* A = a.data();
          const float* B = b.data();
          const float* C = c.data();
          for (std::size_t i = s; i < e; ++i)
          {
            A[i] = B[i] + 3.0f * C[i];
          }
        });
      triad = std::min(triad, now() - t0);
    }
    char line[300];
    std::snprintf(line, sizeof line,
      "%s{\"threads\": %d, \"copy_bytes_per_s\": %.6g, \"triad_bytes_per_s\": %.6g}", first ? "" : ", ",
      threads, 2.0 * n * 4 / copy, 3.0 * n * 4 / triad);
    json += line;
    first = false;
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}

int sampling(const std::vector<int>& threadsList)
{
  const int n = 256, S = 512;
  const double h = 2.0 / (n - 1);
  std::vector<float> values(static_cast<std::size_t>(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        values[(static_cast<std::size_t>(k) * n + j) * n + i] =
          static_cast<float>(marschnerLobb(-1 + h * i, -1 + h * j, -1 + h * k));
      }
  raf::BlockData data;
  data.type = raf::ScalarType::Float32;
  data.values = values.data();
  raf::Box global;
  for (int a = 0; a < 3; ++a)
  {
    data.grid.origin[a] = -1;
    data.grid.spacing[a] = h;
    data.grid.extent[2 * a] = 0;
    data.grid.extent[2 * a + 1] = n - 1;
    global.lo[a] = -1;
    global.hi[a] = 1;
  }
  data.owner = raf::OwnerBox::whole(global);
  const raf::CameraSpec spec = raf::defaultCamera(global, 30.0, 25.0);
  const raf::RayCamera camera(spec, S, S);
  raf::SamplingSettings sampling;
  sampling.sampleDistance = h / 2;
  sampling.unitDistance = 0.05;
  const raf::OpacityFunction opacity(
    { { 0.0, 0.0 }, { 0.35, 0.0 }, { 0.55, 0.25 }, { 0.75, 0.6 }, { 1.0, 0.9 } });
  const raf::Renderer renderer(camera, data, sampling, opacity);
  const raf::Renderer noSkip(camera, data, sampling,
    raf::OpacityFunction({ { 0.0, 0.02 }, { 0.35, 0.02 }, { 0.55, 0.25 }, { 0.75, 0.6 }, { 1.0, 0.9 } }));
  constexpr int Chunk = 8;
  const raf::BinSpec bins(16, 0.0, 1.0);
  raf::RafImage image(S, S, 16, false, false);
  const raf::GridView<float> grid(values.data(), data.grid);
  const double dt = sampling.sampleDistance;

  std::string json = "{\"mode\": \"sampling\", \"volume\": 256, \"image\": 512, \"bins\": 16, "
                     "\"bytes_per_sample_no_reuse\": 32, \"runs\": [";
  bool first = true;
  for (int threads : threadsList)
  {
    double rafBest = 1e30, bareBest = 1e30;
    std::uint64_t rafSamples = 0, bareSamples = 0;
    double sink = 0;
    double noSkipBest = 1e30;
    std::uint64_t noSkipSamples = 0;
    for (int r = 0; r < 3; ++r)
    {
      std::atomic<std::uint64_t> taken{ 0 };
      double t0 = now();
      parallelRows(threads, S, Chunk,
        [&](int b, int e) { taken += renderer.renderRaf(bins, image.target(false), b, e); });
      rafBest = std::min(rafBest, now() - t0);
      rafSamples = taken;
      // The same with an opacity that is nowhere 0: no empty space to skip, every sample classified.
      std::atomic<std::uint64_t> taken2{ 0 };
      t0 = now();
      parallelRows(threads, S, Chunk,
        [&](int b, int e) { taken2 += noSkip.renderRaf(bins, image.target(false), b, e); });
      noSkipBest = std::min(noSkipBest, now() - t0);
      noSkipSamples = taken2;
      // Bare trilinear: the same rays and sample positions, summing the values.
      std::atomic<std::uint64_t> bare{ 0 };
      std::mutex sumLock;
      double sum = 0;
      t0 = now();
      parallelRows(threads, S, Chunk,
        [&](int y0, int y1)
        {
          std::uint64_t count = 0;
          double local = 0;
          for (int y = y0; y < y1; ++y)
          {
            for (int x = 0; x < S; ++x)
            {
              const raf::Ray ray = camera.ray(x, y);
              double t0r = -1e300, t1r = 1e300;
              bool hit = true;
              for (int a = 0; a < 3; ++a)
              {
                const double o = ray.origin[a], d = ray.direction[a];
                if (d == 0)
                {
                  if (o < -1 || o > 1)
                    hit = false;
                  continue;
                }
                double ta = (-1 - o) / d, tb = (1 - o) / d;
                if (ta > tb)
                  std::swap(ta, tb);
                t0r = std::max(t0r, ta);
                t1r = std::min(t1r, tb);
              }
              if (!hit || t0r > t1r)
                continue;
              for (double m = std::ceil(std::max(0.0, t0r) / dt); m * dt <= t1r; m += 1.0)
              {
                const double tt = m * dt;
                const raf::Vec3 p(ray.origin.x + tt * ray.direction.x, ray.origin.y + tt * ray.direction.y,
                  ray.origin.z + tt * ray.direction.z);
                local += grid.sample(p);
                ++count;
              }
            }
          }
          bare += count;
          std::lock_guard<std::mutex> g(sumLock);
          sum += local;
        });
      bareBest = std::min(bareBest, now() - t0);
      bareSamples = bare;
      sink += sum;
    }
    char line[600];
    std::snprintf(line, sizeof line,
      "%s{\"threads\": %d, \"raf_samples\": %llu, \"raf_s\": %.6g, \"raf_samples_per_s\": %.6g, "
      "\"raf_no_skip_samples\": %llu, \"raf_no_skip_s\": %.6g, \"raf_no_skip_samples_per_s\": %.6g, "
      "\"trilinear_samples\": %llu, \"trilinear_s\": %.6g, \"trilinear_samples_per_s\": %.6g, "
      "\"checksum\": %.3g}",
      first ? "" : ", ", threads, static_cast<unsigned long long>(rafSamples), rafBest,
      rafSamples / rafBest, static_cast<unsigned long long>(noSkipSamples), noSkipBest,
      noSkipSamples / noSkipBest, static_cast<unsigned long long>(bareSamples), bareBest,
      bareSamples / bareBest, sink);
    json += line;
    first = false;
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}

int over()
{
  const int S = 1024;
  std::string json = "{\"mode\": \"over\", \"image\": 1024, \"runs\": [";
  bool first = true;
  for (int N : { 16, 64 })
  {
    raf::RafImage front(S, S, N, false, false), back(S, S, N, false, false);
    for (std::size_t i = 0; i < back.attenuation.size(); ++i)
      back.attenuation[i] = 0.01f;
    for (std::size_t i = 0; i < back.transmittance.size(); ++i)
    {
      back.transmittance[i] = 0.5f;
      front.transmittance[i] = 0.9f;
    }
    double best = 1e30;
    for (int r = 0; r < 5; ++r)
    {
      const double t0 = now();
      raf::compositeOver(front, back);
      best = std::min(best, now() - t0);
    }
    const double px = static_cast<double>(S) * S;
    // The same on one chunk of the compositor (MpiCompositor::DefaultChunkBytes of F and T), in
    // cache: what the operator costs when it is not waiting for memory (back T = 1 so that the
    // repeated front T stays a normal float).
    const std::int64_t chunkPx = static_cast<std::int64_t>(
      raf::MpiCompositor::DefaultChunkBytes / (sizeof(float) * (N + 1)));
    std::fill_n(back.transmittance.data(), chunkPx, 1.0f);
    const int reps = 50;
    double cached = 1e30;
    for (int r = 0; r < 20; ++r)
    {
      const double t0 = now();
      for (int q = 0; q < reps; ++q)
      {
        raf::compositeOver(N, chunkPx, front.attenuation.data(), front.transmittance.data(),
          nullptr, nullptr, back.attenuation.data(), back.transmittance.data(), nullptr, nullptr);
      }
      cached = std::min(cached, (now() - t0) / reps);
    }
    char line[400];
    std::snprintf(line, sizeof line,
      "%s{\"bins\": %d, \"seconds\": %.6g, \"pixels_per_s\": %.6g, \"floats_per_s\": %.6g, "
      "\"chunk_pixels\": %lld, \"in_cache_pixels_per_s\": %.6g}",
      first ? "" : ", ", N, best, px / best, px * (N + 1) / best,
      static_cast<long long>(chunkPx), chunkPx / cached);
    json += line;
    first = false;
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
}

int main(int argc, char** argv)
{
  MPI_Init(&argc, &argv);
  const std::string mode = argc > 1 ? argv[1] : "";
  std::vector<int> threads = { 1, 2 };
  for (int i = 2; i + 1 < argc; i += 2)
  {
    if (std::string(argv[i]) == "--threads")
      threads = parseList(argv[i + 1]);
  }
  int rc = 2;
  if (mode == "pingpong")
    rc = pingpong();
  else if (mode == "exchange")
    rc = exchange();
  else if (mode == "stream")
    rc = stream(threads);
  else if (mode == "sampling")
    rc = sampling(threads);
  else if (mode == "over")
    rc = over();
  else
    std::fprintf(stderr, "usage: rafLimits pingpong|exchange|stream|sampling|over [--threads 1,2]\n");
  MPI_Finalize();
  return rc;
}
