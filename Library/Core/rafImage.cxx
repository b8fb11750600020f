#include "rafImage.h"

#include <stdexcept>

namespace raf
{
RafImage::RafImage(int w, int h, int n, bool withDepth, bool withTau)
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
  if (withTau)
  {
    this->opticalDepth.assign(px * n, 0.0f);
  }
}

RafTarget RafImage::target(bool bottomUp)
{
  RafTarget t;
  t.attenuation = this->attenuation.data();
  t.transmittance = this->transmittance.data();
  t.depthMoment = this->depthMoment.empty() ? nullptr : this->depthMoment.data();
  t.opticalDepth = this->opticalDepth.empty() ? nullptr : this->opticalDepth.data();
  t.bottomUp = bottomUp;
  return t;
}

void compositeOver(int bins, std::int64_t count, float* fF, float* fT, float* fD, float* fTau,
  const float* bF, const float* bT, const float* bD, const float* bTau)
{
  for (std::int64_t p = 0; p < count; ++p)
  {
    const float tf = fT[p];
    const std::int64_t base = p * bins;
    for (int k = 0; k < bins; ++k)
    {
      fF[base + k] += tf * bF[base + k];
    }
    if (fD)
    {
      for (int k = 0; k < bins; ++k)
      {
        fD[base + k] += tf * bD[base + k];
      }
    }
    if (fTau)
    {
      for (int k = 0; k < bins; ++k)
      {
        fTau[base + k] += bTau[base + k];
      }
    }
    fT[p] = tf * bT[p];
  }
}

void compositeOver(RafImage& front, const RafImage& back)
{
  if (front.width != back.width || front.height != back.height || front.bins != back.bins ||
    front.depthMoment.empty() != back.depthMoment.empty() ||
    front.opticalDepth.empty() != back.opticalDepth.empty())
  {
    throw std::invalid_argument("composited RAF images differ in size, bins or channels");
  }
  compositeOver(front.bins, front.pixels(), front.attenuation.data(), front.transmittance.data(),
    front.depthMoment.empty() ? nullptr : front.depthMoment.data(),
    front.opticalDepth.empty() ? nullptr : front.opticalDepth.data(), back.attenuation.data(),
    back.transmittance.data(), back.depthMoment.empty() ? nullptr : back.depthMoment.data(),
    back.opticalDepth.empty() ? nullptr : back.opticalDepth.data());
}
}
