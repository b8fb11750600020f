// An owned RAF image (F, T and the optional D, Tau) and the composition operator of section 7 of
// the conventions: interval attenuation functions of consecutive blocks combine front to back.
#ifndef rafImage_h
#define rafImage_h

#include "rafRenderer.h"

#include <cstdint>
#include <vector>

namespace raf
{
struct RafImage
{
  int width = 0, height = 0, bins = 0;
  std::vector<float> attenuation;   ///< (H, W, N)
  std::vector<float> transmittance; ///< (H, W)
  std::vector<float> depthMoment;   ///< (H, W, N) or empty
  std::vector<float> opticalDepth;  ///< (H, W, N) or empty
  /// The optical-depth moments M1, M2 (RafTarget::moment1), (H, W, N) each, or both empty; only
  /// with opticalDepth. They compose like Tau: by addition.
  std::vector<float> moment1, moment2;

  /// An empty interval everywhere: F = D = Tau = M1 = M2 = 0, T = 1 (the identity of the
  /// operator). withMoments implies withTau.
  RafImage(int w, int h, int n, bool withDepth, bool withTau, bool withMoments = false);
  RafImage() = default;

  std::int64_t pixels() const { return static_cast<std::int64_t>(this->width) * this->height; }
  RafTarget target(bool bottomUp = false);
  bool hasMoments() const { return !this->moment1.empty(); }
};

/// acc[i] += add[i] for n values: the operator on the channels that compose by addition (the
/// moments; Tau is part of the functions below). Compositors apply it next to them.
void addChannel(std::int64_t n, float* acc, const float* add);
/// out[i] = a[i] + b[i] for n values, out overlapping neither.
void sumChannel(std::int64_t n, float* out, const float* a, const float* b);

/// front := front (+) back for pixels [first, first + count): F = F_f + T_f F_b, D = D_f + T_f D_b,
/// T = T_f T_b, Tau = Tau_f + Tau_b. Raw-pointer form so that compositors can apply it to message
/// buffers of any pixel region without copies. Null optional channels are skipped. Front and
/// back must not overlap.
void compositeOver(int bins, std::int64_t count, float* fF, float* fT, float* fD, float* fTau,
  const float* bF, const float* bT, const float* bD, const float* bTau);

/// The same operator with the held pixels behind: back := front (+) back for pixels
/// [first, first + count), i.e. F = F_f + T_f F, D = D_f + T_f D, T = T_f T, Tau = Tau_f + Tau,
/// written into the back's storage (a compositor that received the piece in front of what it
/// holds). Front and back must not overlap.
void compositeUnder(int bins, std::int64_t count, float* F, float* T, float* D, float* Tau,
  const float* fF, const float* fT, const float* fD, const float* fTau);

/// out := front (+) back for `count` pixels, written into a third image (a compositor that
/// composites a received piece with rows it keeps into new storage, without copying them there
/// first). Bit for bit the two-operand forms. `out` overlaps neither input.
void compositeOverInto(int bins, std::int64_t count, float* F, float* T, float* D, float* Tau,
  const float* fF, const float* fT, const float* fD, const float* fTau, const float* bF,
  const float* bT, const float* bD, const float* bTau);

/// Whole-image form; both images must have the same size, bins and channels (the moments
/// included).
void compositeOver(RafImage& front, const RafImage& back);
}

#endif
