#include "rafImage.h"

#include <cstring>
#include <stdexcept>

namespace raf
{
RafImage::RafImage(int w, int h, int n, bool withDepth, bool withTau, bool withMoments)
  : width(w)
  , height(h)
  , bins(n)
{
  const std::size_t px = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  this->attenuation.assign(px * n, 0.0f);
  this->transmittance.assign(px, 1.0f);
  if (withDepth)
  {
    this->depthMoment.assign(px * n, 0.0f);
  }
  if (withTau || withMoments)
  {
    this->opticalDepth.assign(px * n, 0.0f);
  }
  if (withMoments)
  {
    this->moment1.assign(px * n, 0.0f);
    this->moment2.assign(px * n, 0.0f);
  }
}

RafTarget RafImage::target(bool bottomUp)
{
  RafTarget t;
  t.attenuation = this->attenuation.data();
  t.transmittance = this->transmittance.data();
  t.depthMoment = this->depthMoment.empty() ? nullptr : this->depthMoment.data();
  t.opticalDepth = this->opticalDepth.empty() ? nullptr : this->opticalDepth.data();
  t.moment1 = this->moment1.empty() ? nullptr : this->moment1.data();
  t.moment2 = this->moment2.empty() ? nullptr : this->moment2.data();
  t.bottomUp = bottomUp;
  return t;
}

void addChannel(std::int64_t n, float* acc, const float* add)
{
  for (std::int64_t i = 0; i < n; ++i)
  {
    acc[i] += add[i];
  }
}

void sumChannel(std::int64_t n, float* out, const float* a, const float* b)
{
  for (std::int64_t i = 0; i < n; ++i)
  {
    out[i] = a[i] + b[i];
  }
}

namespace
{
// The operator one channel at a time over all the pixels (F, then D, then Tau, then T, which F
// and D read first), each pixel's bins as vectors of 4 floats with the pixel's T broadcast. A
// plain loop over the bins lets the compiler do one of two bad things: with the bin count a
// runtime value it checks aliasing and sets up a vector loop per pixel (16 bins: 4 vectors per
// set-up), and with a constant count it unrolls the bins and vectorises across pixels instead,
// with shuffles. Results are bit for bit those of the scalar loop (the same multiply and add per
// float, in the same order).
#define RAF_RESTRICT __restrict
#if defined(__GNUC__)
typedef float Float4 __attribute__((vector_size(16)));

inline Float4 load4(const float* p)
{
  Float4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store4(float* p, Float4 v)
{
  std::memcpy(p, &v, sizeof v);
}

/// acc[p, k] := add[p, k] + t[p] * acc[p, k] (inFront) or acc[p, k] + t[p] * add[p, k].
template <int Bins, bool InFront>
void scaledAddVec(int bins, std::int64_t count, float* RAF_RESTRICT acc, const float* RAF_RESTRICT t,
  const float* RAF_RESTRICT add)
{
  const std::int64_t n = Bins > 0 ? Bins : bins;
  for (std::int64_t p = 0; p < count; ++p)
  {
    const Float4 tp = { t[p], t[p], t[p], t[p] };
    float* a = acc + p * n;
    const float* b = add + p * n;
    for (std::int64_t k = 0; k < n; k += 4)
    {
      store4(a + k, InFront ? load4(b + k) + tp * load4(a + k) : load4(a + k) + tp * load4(b + k));
    }
  }
}

/// out[p, k] := f[p, k] + t[p] * b[p, k], out overlapping neither.
template <int Bins>
void scaledSumVec(int bins, std::int64_t count, float* RAF_RESTRICT out, const float* RAF_RESTRICT f,
  const float* RAF_RESTRICT t, const float* RAF_RESTRICT b)
{
  const std::int64_t n = Bins > 0 ? Bins : bins;
  for (std::int64_t p = 0; p < count; ++p)
  {
    const Float4 tp = { t[p], t[p], t[p], t[p] };
    const std::int64_t at = p * n;
    for (std::int64_t k = 0; k < n; k += 4)
    {
      store4(out + at + k, load4(f + at + k) + tp * load4(b + at + k));
    }
  }
}
#endif

void scaledSum(int bins, std::int64_t count, float* RAF_RESTRICT out, const float* RAF_RESTRICT f,
  const float* RAF_RESTRICT t, const float* RAF_RESTRICT b)
{
#if defined(__GNUC__)
  switch (bins)
  {
    case 16:
      return scaledSumVec<16>(bins, count, out, f, t, b);
    case 64:
      return scaledSumVec<64>(bins, count, out, f, t, b);
    default:
      if (bins % 4 == 0)
      {
        return scaledSumVec<0>(bins, count, out, f, t, b);
      }
  }
#endif
  for (std::int64_t p = 0; p < count; ++p)
  {
    const float tp = t[p];
    for (int k = 0; k < bins; ++k)
    {
      const std::int64_t i = p * bins + k;
      out[i] = f[i] + tp * b[i];
    }
  }
}

template <bool InFront>
void scaledAddScalar(int bins, std::int64_t count, float* RAF_RESTRICT acc,
  const float* RAF_RESTRICT t, const float* RAF_RESTRICT add)
{
  for (std::int64_t p = 0; p < count; ++p)
  {
    const float tp = t[p];
    float* a = acc + p * bins;
    const float* b = add + p * bins;
    for (int k = 0; k < bins; ++k)
    {
      a[k] = InFront ? b[k] + tp * a[k] : a[k] + tp * b[k];
    }
  }
}

template <bool InFront>
void scaledAdd(int bins, std::int64_t count, float* acc, const float* t, const float* add)
{
#if defined(__GNUC__)
  switch (bins)
  {
    case 16:
      return scaledAddVec<16, InFront>(bins, count, acc, t, add);
    case 64:
      return scaledAddVec<64, InFront>(bins, count, acc, t, add);
    default:
      if (bins % 4 == 0)
      {
        return scaledAddVec<0, InFront>(bins, count, acc, t, add);
      }
      return scaledAddScalar<InFront>(bins, count, acc, t, add);
  }
#else
  scaledAddScalar<InFront>(bins, count, acc, t, add);
#endif
}

void addAll(std::int64_t n, float* RAF_RESTRICT acc, const float* RAF_RESTRICT add)
{
  for (std::int64_t i = 0; i < n; ++i)
  {
    acc[i] += add[i];
  }
}

template <bool InFront>
void compositeChannels(int bins, std::int64_t count, float* F, float* T, float* D, float* Tau,
  const float* oF, const float* oT, const float* oD, const float* oTau)
{
  // front (+) back scales the back by the front's T; with the incoming pixels in front, the held
  // ones are scaled by the incoming T
  const float* t = InFront ? oT : T;
  scaledAdd<InFront>(bins, count, F, t, oF);
  if (D)
  {
    scaledAdd<InFront>(bins, count, D, t, oD);
  }
  if (Tau)
  {
    addAll(static_cast<std::int64_t>(bins) * count, Tau, oTau);
  }
  for (std::int64_t p = 0; p < count; ++p)
  {
    T[p] = InFront ? oT[p] * T[p] : T[p] * oT[p];
  }
}
}

void compositeOver(int bins, std::int64_t count, float* fF, float* fT, float* fD, float* fTau,
  const float* bF, const float* bT, const float* bD, const float* bTau)
{
  compositeChannels<false>(bins, count, fF, fT, fD, fTau, bF, bT, bD, bTau);
}

void compositeUnder(int bins, std::int64_t count, float* F, float* T, float* D, float* Tau,
  const float* fF, const float* fT, const float* fD, const float* fTau)
{
  compositeChannels<true>(bins, count, F, T, D, Tau, fF, fT, fD, fTau);
}

void compositeOverInto(int bins, std::int64_t count, float* F, float* T, float* D, float* Tau,
  const float* fF, const float* fT, const float* fD, const float* fTau, const float* bF,
  const float* bT, const float* bD, const float* bTau)
{
  scaledSum(bins, count, F, fF, fT, bF);
  if (D)
  {
    scaledSum(bins, count, D, fD, fT, bD);
  }
  if (Tau)
  {
    const std::int64_t n = static_cast<std::int64_t>(bins) * count;
    for (std::int64_t i = 0; i < n; ++i)
    {
      Tau[i] = fTau[i] + bTau[i];
    }
  }
  for (std::int64_t p = 0; p < count; ++p)
  {
    T[p] = fT[p] * bT[p];
  }
}

void compositeOver(RafImage& front, const RafImage& back)
{
  if (front.width != back.width || front.height != back.height || front.bins != back.bins ||
    front.depthMoment.empty() != back.depthMoment.empty() ||
    front.opticalDepth.empty() != back.opticalDepth.empty() ||
    front.moment1.size() != back.moment1.size() || front.moment2.size() != back.moment2.size())
  {
    throw std::invalid_argument("composited RAF images differ in size, bins or channels");
  }
  compositeOver(front.bins, front.pixels(), front.attenuation.data(), front.transmittance.data(),
    front.depthMoment.empty() ? nullptr : front.depthMoment.data(),
    front.opticalDepth.empty() ? nullptr : front.opticalDepth.data(), back.attenuation.data(),
    back.transmittance.data(), back.depthMoment.empty() ? nullptr : back.depthMoment.data(),
    back.opticalDepth.empty() ? nullptr : back.opticalDepth.data());
  if (front.hasMoments())
  {
    addChannel(static_cast<std::int64_t>(front.moment1.size()), front.moment1.data(), back.moment1.data());
    addChannel(static_cast<std::int64_t>(front.moment2.size()), front.moment2.data(), back.moment2.data());
  }
}
}
