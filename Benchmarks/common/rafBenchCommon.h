// What the benchmark programs share (rafCompositeBench, rafIcetBench, rafLimits,
// rafScheduleModel): the clock, the Marschner-Lobb test signal, comma-list arguments, reductions
// over all ranks and the ping-pong loop between ranks 0 and 1. Header only; the programs link
// the CMake target raf_bench_common (include path and MPI).
#ifndef rafBenchCommon_h
#define rafBenchCommon_h

#include <mpi.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace rafbench
{
/// Seconds on a monotonic clock.
inline double now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// The Marschner-Lobb signal (f_M = 6, alpha = 0.25) on [-1, 1]^3, scaled to [0, 1], as
/// Python/raf_make_volume.py makes it.
inline double marschnerLobb(double x, double y, double z)
{
  const double r = std::sqrt(x * x + y * y);
  const double rho = std::cos(2 * M_PI * 6.0 * std::cos(M_PI * r / 2));
  return (1 - std::sin(M_PI * z / 2) + 0.25 * (1 + rho)) / (2 * 1.25);
}

/// "1,2,4" -> {1, 2, 4}.
inline std::vector<int> parseList(const std::string& s)
{
  std::vector<int> v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
  {
    v.push_back(std::atoi(item.c_str()));
  }
  return v;
}

/// "a,b,,c" -> {"a", "b", "c"}.
inline std::vector<std::string> parseNames(const std::string& s)
{
  std::vector<std::string> v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
  {
    if (!item.empty())
    {
      v.push_back(item);
    }
  }
  return v;
}

/// The largest value over all ranks of MPI_COMM_WORLD (every rank gets it).
inline double maxOver(double v)
{
  double m = 0;
  MPI_Allreduce(&v, &m, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return m;
}

/// The sum over all ranks of MPI_COMM_WORLD (every rank gets it).
inline double sumOver(double v)
{
  double m = 0;
  MPI_Allreduce(&v, &m, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return m;
}

/// One-way time (half the round trip, seconds) of `bytes` between ranks 0 and 1, averaged over
/// `reps` round trips after a barrier. Collective over MPI_COMM_WORLD (ranks >= 2 only take part
/// in the barrier and return 0); needs at least 2 ranks and buf of at least `bytes`.
inline double pingPongOneWay(std::vector<char>& buf, int bytes, int reps)
{
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Barrier(MPI_COMM_WORLD);
  const double t0 = now();
  for (int i = 0; i < reps; ++i)
  {
    if (rank == 0)
    {
      MPI_Send(buf.data(), bytes, MPI_BYTE, 1, 1, MPI_COMM_WORLD);
      MPI_Recv(buf.data(), bytes, MPI_BYTE, 1, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
    else if (rank == 1)
    {
      MPI_Recv(buf.data(), bytes, MPI_BYTE, 0, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      MPI_Send(buf.data(), bytes, MPI_BYTE, 0, 1, MPI_COMM_WORLD);
    }
  }
  return rank <= 1 ? (now() - t0) / (2.0 * reps) : 0.0;
}
}

#endif
