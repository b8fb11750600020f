#include "rafDepthIntervals.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace raf
{
int fineSlabCount(int layers)
{
  if (layers <= 1)
  {
    return 1;
  }
  const int perLayer = std::max(1, std::min(FineSlabsPerLayer, MaxFineSlabs / layers));
  return layers * perLayer;
}

void assignIntervals(const std::uint64_t* depth, int K, int L, int* interval)
{
  std::uint64_t total = 0;
  for (int j = 0; j < K; ++j)
  {
    total += depth[j];
  }
  if (total == 0 || L <= 1)
  {
    std::fill(interval, interval + K, 0);
    return;
  }
  // log(1 + optical depth): log1p keeps it exact for thin pixels
  const auto logDepth = [](std::uint64_t c) { return std::log1p(static_cast<double>(c) / FixedDepthScale); };
  const double all = logDepth(total);
  std::uint64_t before = 0;
  double gBefore = 0.0;
  for (int j = 0; j < K; ++j)
  {
    const std::uint64_t after = before + depth[j];
    const double gAfter = logDepth(after);
    const double l = std::floor(L * (0.5 * (gBefore + gAfter)) / all);
    interval[j] = l >= L - 1 ? L - 1 : (l > 0.0 ? static_cast<int>(l) : 0);
    before = after;
    gBefore = gAfter;
  }
}

std::vector<RafImage> mergeFineSlabs(const std::vector<const RafImage*>& fine,
  const std::uint64_t* depth, int L)
{
  const int K = static_cast<int>(fine.size());
  if (K < 1 || L < 1 || L > K)
  {
    std::ostringstream msg;
    msg << "depth layers: cannot merge " << K << " fine slabs into " << L << " intervals";
    throw std::invalid_argument(msg.str());
  }
  const RafImage& f0 = *fine[0];
  const bool wantD = !f0.depthMoment.empty(), wantTau = !f0.opticalDepth.empty();
  const bool wantM = f0.hasMoments();
  const int N = f0.bins;
  for (const RafImage* f : fine)
  {
    if (f->width != f0.width || f->height != f0.height || f->bins != N ||
      f->depthMoment.empty() == wantD || f->opticalDepth.empty() == wantTau ||
      f->hasMoments() != wantM || f->moment2.size() != f->moment1.size())
    {
      throw std::invalid_argument("depth layers: the fine slabs differ in size or channels");
    }
  }
  std::vector<RafImage> out;
  out.reserve(static_cast<std::size_t>(L));
  for (int l = 0; l < L; ++l)
  {
    out.emplace_back(f0.width, f0.height, N, wantD, wantTau, wantM);
  }
  std::vector<int> interval(static_cast<std::size_t>(K));
  std::vector<double> F(static_cast<std::size_t>(N)), D(static_cast<std::size_t>(N)),
    Tau(static_cast<std::size_t>(N)), M1(static_cast<std::size_t>(N)), M2(static_cast<std::size_t>(N));
  const std::int64_t pixels = f0.pixels();
  for (std::int64_t p = 0; p < pixels; ++p)
  {
    assignIntervals(depth + p * K, K, L, interval.data());
    const std::size_t base = static_cast<std::size_t>(p) * static_cast<std::size_t>(N);
    int j = 0;
    while (j < K)
    {
      const int l = interval[static_cast<std::size_t>(j)];
      std::fill(F.begin(), F.end(), 0.0);
      std::fill(D.begin(), D.end(), 0.0);
      std::fill(Tau.begin(), Tau.end(), 0.0);
      std::fill(M1.begin(), M1.end(), 0.0);
      std::fill(M2.begin(), M2.end(), 0.0);
      double T = 1.0;
      for (; j < K && interval[static_cast<std::size_t>(j)] == l; ++j)
      {
        const RafImage& s = *fine[static_cast<std::size_t>(j)];
        for (int k = 0; k < N; ++k)
        {
          F[static_cast<std::size_t>(k)] += T * s.attenuation[base + static_cast<std::size_t>(k)];
        }
        if (wantD)
        {
          for (int k = 0; k < N; ++k)
          {
            D[static_cast<std::size_t>(k)] += T * s.depthMoment[base + static_cast<std::size_t>(k)];
          }
        }
        if (wantTau)
        {
          for (int k = 0; k < N; ++k)
          {
            Tau[static_cast<std::size_t>(k)] += s.opticalDepth[base + static_cast<std::size_t>(k)];
          }
        }
        if (wantM)
        {
          for (int k = 0; k < N; ++k)
          {
            M1[static_cast<std::size_t>(k)] += s.moment1[base + static_cast<std::size_t>(k)];
            M2[static_cast<std::size_t>(k)] += s.moment2[base + static_cast<std::size_t>(k)];
          }
        }
        T *= s.transmittance[static_cast<std::size_t>(p)];
      }
      RafImage& o = out[static_cast<std::size_t>(l)];
      for (int k = 0; k < N; ++k)
      {
        o.attenuation[base + static_cast<std::size_t>(k)] = static_cast<float>(F[static_cast<std::size_t>(k)]);
      }
      if (wantD)
      {
        for (int k = 0; k < N; ++k)
        {
          o.depthMoment[base + static_cast<std::size_t>(k)] = static_cast<float>(D[static_cast<std::size_t>(k)]);
        }
      }
      if (wantTau)
      {
        for (int k = 0; k < N; ++k)
        {
          o.opticalDepth[base + static_cast<std::size_t>(k)] = static_cast<float>(Tau[static_cast<std::size_t>(k)]);
        }
      }
      if (wantM)
      {
        for (int k = 0; k < N; ++k)
        {
          o.moment1[base + static_cast<std::size_t>(k)] = static_cast<float>(M1[static_cast<std::size_t>(k)]);
          o.moment2[base + static_cast<std::size_t>(k)] = static_cast<float>(M2[static_cast<std::size_t>(k)]);
        }
      }
      o.transmittance[static_cast<std::size_t>(p)] = static_cast<float>(T);
    }
  }
  return out;
}

std::vector<double> intervalFractions(int L)
{
  std::vector<double> b(static_cast<std::size_t>(L) + 1);
  for (int l = 0; l <= L; ++l)
  {
    b[static_cast<std::size_t>(l)] = static_cast<double>(l) / L;
  }
  return b;
}
}
