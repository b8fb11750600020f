#include "rafMpiCompositor.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#ifdef RAF_COMPOSITOR_PROFILE
// Benchmark builds only (the libraries never define it): CPU seconds of this thread per phase,
// summed over calls, for the benchmark to print: 0 packing, 1 waiting in MPI_Waitany (and the
// receive copies MPI makes there), 2 the over operator, 3 own rows copied into new storage,
// 4 waiting for the sends, 5 the final move of the rows, 6 posting receives and sends.
#include <ctime>
namespace raf
{
double compositorProfile[7];
}
namespace
{
struct ProfileScope
{
  int phase;
  double t0;
  static double cpu()
  {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  }
  explicit ProfileScope(int k)
    : phase(k)
    , t0(cpu())
  {
  }
  ~ProfileScope() { raf::compositorProfile[phase] += cpu() - t0; }
};
}
#define RAF_PROFILE_CAT(a, b) a##b
#define RAF_PROFILE_NAME(line) RAF_PROFILE_CAT(rafProfileScope, line)
#define RAF_PROFILE(k) const ProfileScope RAF_PROFILE_NAME(__LINE__)(k)
#else
#define RAF_PROFILE(k)
#endif

namespace raf
{
RafImage identityImage(int width, int rows, int bins, bool depth, bool tau, bool moments)
{
  return RafImage(width, std::max(0, rows), bins, depth, tau, moments);
}

void resetToIdentity(RafImage& img, int width, int rows, int bins, bool depth, bool tau, bool moments)
{
  rows = std::max(0, rows);
  const std::size_t px = static_cast<std::size_t>(width) * static_cast<std::size_t>(rows);
  img.width = width;
  img.height = rows;
  img.bins = bins;
  img.attenuation.assign(px * bins, 0.0f);
  img.transmittance.assign(px, 1.0f);
  img.depthMoment.assign(depth ? px * bins : 0, 0.0f);
  img.opticalDepth.assign(tau || moments ? px * bins : 0, 0.0f);
  img.moment1.assign(moments ? px * bins : 0, 0.0f);
  img.moment2.assign(moments ? px * bins : 0, 0.0f);
}

PixelRect clipRows(const PixelRect& rect, const RowSpan& rows)
{
  PixelRect r = rect;
  r.y0 = std::max(r.y0, rows.begin);
  r.y1 = std::min(r.y1, rows.end);
  if (r.empty())
  {
    r = PixelRect{};
  }
  return r;
}

namespace
{
PixelRect unite(const PixelRect& a, const PixelRect& b)
{
  if (a.empty())
  {
    return b;
  }
  if (b.empty())
  {
    return a;
  }
  return { std::min(a.x0, b.x0), std::max(a.x1, b.x1), std::min(a.y0, b.y0), std::max(a.y1, b.y1) };
}

void check(int code, const char* what)
{
  if (code != MPI_SUCCESS)
  {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(code, text, &len);
    throw std::runtime_error(std::string(what) + ": " + std::string(text, static_cast<std::size_t>(len)));
  }
}
}

MpiCompositor::MpiCompositor(MPI_Comm comm)
  : Comm(comm)
{
  MPI_Comm_rank(comm, &this->Rank);
}

MpiCompositor::Layout MpiCompositor::layout(const PixelRect& r) const
{
  // the worst case: every pixel active, runs cut by gaps of MinGap pixels
  const std::size_t px = static_cast<std::size_t>(r.pixels());
  const std::size_t rows = r.empty() ? 0 : static_cast<std::size_t>(r.y1 - r.y0);
  const std::size_t width = r.empty() ? 0 : static_cast<std::size_t>(r.x1 - r.x0);
  const std::size_t runs = rows * (width / (MinGap + 1) + 1);
  const auto align = [](std::size_t n) { return (n + 63) / 64 * 64; };
  const std::size_t N = static_cast<std::size_t>(this->Bins);
  Layout l;
  std::size_t at = 0;
  const std::size_t sizes[MaxSegments] = { sizeof(Header) + runs * sizeof(Run), px * N * sizeof(float),
    px * sizeof(float), px * N * sizeof(float), px * N * sizeof(float), px * N * sizeof(float),
    px * N * sizeof(float) };
  int k = 0;
  for (int i = 0; i < MaxSegments; ++i)
  {
    if ((i == 3 && !this->Depth) || (i == 4 && !this->Tau) || (i >= 5 && !this->Moments))
    {
      continue;
    }
    l.at[k++] = at;
    at += align(sizes[i]);
  }
  l.total = at;
  return l;
}

namespace
{
/// Whether pixel p of an image holds the identity (F = D = Tau = M1 = M2 = 0, T = 1).
inline bool isIdentity(const RafImage& img, std::size_t p, int N)
{
  if (img.transmittance[p] != 1.0f)
  {
    return false;
  }
  const float* F = img.attenuation.data() + p * N;
  for (int k = 0; k < N; ++k)
  {
    if (F[k] != 0.0f)
    {
      return false;
    }
  }
  for (const std::vector<float>* c : { &img.depthMoment, &img.opticalDepth, &img.moment1, &img.moment2 })
  {
    if (!c->empty())
    {
      const float* v = c->data() + p * N;
      for (int k = 0; k < N; ++k)
      {
        if (v[k] != 0.0f)
        {
          return false;
        }
      }
    }
  }
  return true;
}
}

// Runs of non-identity pixels per row of r (gaps shorter than MinGap kept), then the channels of
// the runs' pixels. A full-width rectangle whose runs cover most of it is sent as whole rows,
// straight from the image: each channel is then one contiguous block, and copying it would cost
// as much as the transfer (the identity pixels that travel with it change nothing).
MpiCompositor::Segments MpiCompositor::pack(
  const RafPiece& from, int base, const PixelRect& r, Buffer& out) const
{
  Segments seg;
  const int C = this->segments();
  const Layout l = this->layout(r);
  out.resize(l.total);
  Header h{ r.x0, r.x1, r.y0, r.y1, 0, 0, 0, 0 };
  if (r.empty())
  {
    h = Header{ 0, 0, 0, 0, 0, 0, 0, 0 };
    std::memcpy(out.data(), &h, sizeof h);
    seg.data[0] = out.data();
    seg.bytes[0] = sizeof h;
    for (int i = 1; i < C; ++i)
    {
      seg.data[i] = out.data();
      seg.bytes[i] = 0;
    }
    return seg;
  }
  const int W = this->Width, N = this->Bins;
  const RafImage& img = from.image;
  std::vector<Run>& runs = this->RunScratch;
  runs.clear();
  std::size_t active = 0;
  for (int y = r.y0; y < r.y1; ++y)
  {
    const std::size_t row = static_cast<std::size_t>(y - base) * W;
    int x = r.x0;
    while (x < r.x1)
    {
      while (x < r.x1 && isIdentity(img, row + x, N))
      {
        ++x;
      }
      if (x >= r.x1)
      {
        break;
      }
      // a run: extend over active pixels and identity gaps shorter than MinGap
      const int begin = x;
      int end = x + 1;
      int gap = 0;
      for (x = end; x < r.x1 && gap < MinGap; ++x)
      {
        if (isIdentity(img, row + x, N))
        {
          ++gap;
        }
        else
        {
          gap = 0;
          end = x + 1;
        }
      }
      x = end;
      runs.push_back(Run{ y, begin, end - begin });
      active += static_cast<std::size_t>(end - begin);
    }
  }
  const std::size_t px = static_cast<std::size_t>(r.pixels());
  const bool wholeRows = r.x0 == 0 && r.x1 == W && !runs.empty() && 4 * active >= 3 * px;
  if (wholeRows)
  {
    runs.clear();
    for (int y = r.y0; y < r.y1; ++y)
    {
      runs.push_back(Run{ y, 0, W });
    }
    active = px;
  }
  h.runs = static_cast<std::int32_t>(runs.size());
  char* p = out.data();
  std::memcpy(p, &h, sizeof h);
  if (!runs.empty())
  {
    std::memcpy(p + sizeof h, runs.data(), runs.size() * sizeof(Run));
  }
  seg.data[0] = p;
  seg.bytes[0] = sizeof h + runs.size() * sizeof(Run);
  // the channels present, in message order
  const std::vector<float>* channels[MaxSegments - 1] = { &img.attenuation, &img.transmittance };
  int present = 2;
  for (const std::vector<float>* c : { &img.depthMoment, &img.opticalDepth, &img.moment1, &img.moment2 })
  {
    if (!c->empty())
    {
      channels[present++] = c;
    }
  }
  const int per[MaxSegments - 1] = { N, 1, N, N, N, N };
  for (int c = 0; c + 1 < C; ++c)
  {
    const std::vector<float>& v = *channels[c];
    const std::size_t n = active * static_cast<std::size_t>(per[c]) * sizeof(float);
    seg.bytes[c + 1] = n;
    if (wholeRows)
    {
      seg.data[c + 1] = v.data() + static_cast<std::size_t>(r.y0 - base) * W * per[c];
      continue;
    }
    char* q = out.data() + l.at[c + 1];
    seg.data[c + 1] = q;
    for (const Run& run : runs)
    {
      const std::size_t at = (static_cast<std::size_t>(run.y - base) * W + run.x) * per[c];
      const std::size_t bytes = static_cast<std::size_t>(run.n) * per[c] * sizeof(float);
      std::memcpy(q, v.data() + at, bytes);
      q += bytes;
    }
  }
  return seg;
}

bool MpiCompositor::parse(const RafPiece& into, const Piece& msg, Parsed& m) const
{
  Header& h = m.header;
  if (msg.bytes[0] < sizeof h)
  {
    throw std::runtime_error("compositing: a message is shorter than its header");
  }
  std::memcpy(&h, msg.header, sizeof h);
  m.rect = PixelRect{ h.x0, h.x1, h.y0, h.y1 };
  const PixelRect& r = m.rect;
  if (r.empty() || h.runs == 0)
  {
    return false;
  }
  if (r.x0 < 0 || r.x1 > this->Width || r.y0 < into.rows.begin || r.y1 > into.rows.end || h.runs < 0 ||
    msg.bytes[0] != sizeof h + static_cast<std::size_t>(h.runs) * sizeof(Run))
  {
    throw std::runtime_error("compositing: a message's rectangle lies outside the rows it is for");
  }
  const int N = this->Bins;
  m.runs = reinterpret_cast<const Run*>(msg.header + sizeof h);
  std::size_t active = 0;
  for (int i = 0; i < h.runs; ++i)
  {
    const Run& run = m.runs[i];
    if (run.y < r.y0 || run.y >= r.y1 || run.x < r.x0 || run.n < 0 || run.x + run.n > r.x1)
    {
      throw std::runtime_error("compositing: a message's run lies outside its rectangle");
    }
    active += static_cast<std::size_t>(run.n);
  }
  const int C = this->segments();
  const std::size_t n = static_cast<std::size_t>(N);
  const std::size_t per[MaxSegments - 1] = { n, 1, n, n, n, n };
  for (int c = 0; c + 1 < C; ++c)
  {
    if (msg.bytes[c + 1] != active * per[c] * sizeof(float))
    {
      throw std::runtime_error("compositing: a message's channels do not match its runs");
    }
  }
  m.F = msg.channel[0];
  m.T = msg.channel[1];
  int c = 2;
  m.D = this->Depth ? msg.channel[c++] : nullptr;
  m.Tau = this->Tau ? msg.channel[c++] : nullptr;
  m.M1 = this->Moments ? msg.channel[c++] : nullptr;
  m.M2 = this->Moments ? msg.channel[c++] : nullptr;
  return true;
}

void MpiCompositor::compositeMessage(RafPiece& into, int base, const Piece& msg, bool inFront) const
{
  Parsed m;
  if (!this->parse(into, msg, m))
  {
    return;
  }
  const int W = this->Width, N = this->Bins;
  std::size_t at = 0;
  for (int i = 0; i < m.header.runs; ++i)
  {
    const Run& run = m.runs[i];
    const std::size_t local = static_cast<std::size_t>(run.y - base) * W + run.x;
    float* aF = into.image.attenuation.data() + local * N;
    float* aT = into.image.transmittance.data() + local;
    float* aD = this->Depth ? into.image.depthMoment.data() + local * N : nullptr;
    float* aTau = this->Tau ? into.image.opticalDepth.data() + local * N : nullptr;
    const float* mF = m.F + at * N;
    const float* mT = m.T + at;
    const float* mD = m.D ? m.D + at * N : nullptr;
    const float* mTau = m.Tau ? m.Tau + at * N : nullptr;
    if (inFront)
    {
      compositeUnder(N, run.n, aF, aT, aD, aTau, mF, mT, mD, mTau);
    }
    else
    {
      compositeOver(N, run.n, aF, aT, aD, aTau, mF, mT, mD, mTau);
    }
    if (this->Moments)
    {
      // they add like Tau, in either order
      const std::int64_t n = static_cast<std::int64_t>(run.n) * N;
      addChannel(n, into.image.moment1.data() + local * N, m.M1 + at * N);
      addChannel(n, into.image.moment2.data() + local * N, m.M2 + at * N);
    }
    at += static_cast<std::size_t>(run.n);
  }
  into.valid = unite(into.valid, m.rect);
}

// What placeRows(span) followed by compositeMessage would write, in one pass: where the message
// meets the own rectangle, own (+) message (or message (+) own) goes straight into the new
// storage; elsewhere in its runs the message is copied (the identity composited with it changes
// nothing), and the rest of the span gets the own rows or the identity. The own rows are read
// once and the new rows written once, instead of copied in and then read and written again.
void MpiCompositor::placeComposited(RafPiece& next, const RafPiece& from, int fromBase,
  const PixelRect& own, const RowSpan& span, const Piece& msg, bool inFront) const
{
  Parsed m;
  if (!this->parse(next, msg, m))
  {
    this->placeRows(next, from, fromBase, own, span);
    return;
  }
  const int W = this->Width, N = this->Bins;
  RafImage& img = next.image;
  const RowSpan rows = next.rows;
  const bool D = this->Depth, Tau = this->Tau, M = this->Moments;
  // pixel pointers: of the new storage (q), of the own rows (o), of the message (a)
  struct Px
  {
    float *F, *T, *D, *Tau, *M1, *M2;
  };
  struct CPx
  {
    const float *F, *T, *D, *Tau, *M1, *M2;
  };
  const auto out = [&](std::size_t q) -> Px
  {
    return { img.attenuation.data() + q * N, img.transmittance.data() + q,
      D ? img.depthMoment.data() + q * N : nullptr, Tau ? img.opticalDepth.data() + q * N : nullptr,
      M ? img.moment1.data() + q * N : nullptr, M ? img.moment2.data() + q * N : nullptr };
  };
  const auto mine = [&](std::size_t o) -> CPx
  {
    return { from.image.attenuation.data() + o * N, from.image.transmittance.data() + o,
      D ? from.image.depthMoment.data() + o * N : nullptr,
      Tau ? from.image.opticalDepth.data() + o * N : nullptr,
      M ? from.image.moment1.data() + o * N : nullptr, M ? from.image.moment2.data() + o * N : nullptr };
  };
  const auto theirs = [&](std::size_t a) -> CPx
  {
    return { m.F + a * N, m.T + a, m.D ? m.D + a * N : nullptr, m.Tau ? m.Tau + a * N : nullptr,
      m.M1 ? m.M1 + a * N : nullptr, m.M2 ? m.M2 + a * N : nullptr };
  };
  const auto copy = [&](Px to, CPx src, std::size_t count)
  {
    std::copy_n(src.F, count * N, to.F);
    std::copy_n(src.T, count, to.T);
    if (D)
    {
      std::copy_n(src.D, count * N, to.D);
    }
    if (Tau)
    {
      std::copy_n(src.Tau, count * N, to.Tau);
    }
    if (M)
    {
      std::copy_n(src.M1, count * N, to.M1);
      std::copy_n(src.M2, count * N, to.M2);
    }
  };
  const auto identity = [&](Px to, std::size_t count)
  {
    std::fill_n(to.F, count * N, 0.0f);
    std::fill_n(to.T, count, 1.0f);
    if (D)
    {
      std::fill_n(to.D, count * N, 0.0f);
    }
    if (Tau)
    {
      std::fill_n(to.Tau, count * N, 0.0f);
    }
    if (M)
    {
      std::fill_n(to.M1, count * N, 0.0f);
      std::fill_n(to.M2, count * N, 0.0f);
    }
  };
  // pixels [x0, x1) of row y: the own rectangle's values, the identity around them
  const auto fill = [&](int y, int x0, int x1)
  {
    const std::size_t row = static_cast<std::size_t>(y - rows.begin) * W;
    const bool ownRow = !own.empty() && y >= own.y0 && y < own.y1;
    const int a = ownRow ? std::min(std::max(x0, own.x0), x1) : x1;
    const int b = ownRow ? std::max(std::min(x1, own.x1), a) : x1;
    identity(out(row + x0), static_cast<std::size_t>(a - x0));
    if (b > a)
    {
      copy(out(row + a), mine(static_cast<std::size_t>(y - fromBase) * W + a), static_cast<std::size_t>(b - a));
    }
    identity(out(row + b), static_cast<std::size_t>(x1 - b));
  };
  std::size_t at = 0;
  int i = 0;
  const int y0 = std::max(span.begin, rows.begin), y1 = std::min(span.end, rows.end);
  for (int y = y0; y < y1; ++y)
  {
    const std::size_t row = static_cast<std::size_t>(y - rows.begin) * W;
    const bool ownRow = !own.empty() && y >= own.y0 && y < own.y1;
    int x = 0;
    for (; i < m.header.runs && m.runs[i].y == y; ++i)
    {
      const Run& run = m.runs[i];
      if (run.x < x)
      {
        throw std::runtime_error("compositing: a message's runs are out of order");
      }
      fill(y, x, run.x);
      const int e = run.x + run.n;
      const int a = ownRow ? std::min(std::max(run.x, own.x0), e) : e;
      const int b = ownRow ? std::max(std::min(e, own.x1), a) : e;
      copy(out(row + run.x), theirs(at), static_cast<std::size_t>(a - run.x));
      if (b > a)
      {
        const Px o = out(row + a);
        const CPx self = mine(static_cast<std::size_t>(y - fromBase) * W + a);
        const CPx msgPx = theirs(at + static_cast<std::size_t>(a - run.x));
        const CPx& f = inFront ? msgPx : self;
        const CPx& k = inFront ? self : msgPx;
        compositeOverInto(N, b - a, o.F, o.T, o.D, o.Tau, f.F, f.T, f.D, f.Tau, k.F, k.T, k.D, k.Tau);
        if (M)
        {
          const std::int64_t n = static_cast<std::int64_t>(b - a) * N;
          sumChannel(n, o.M1, f.M1, k.M1);
          sumChannel(n, o.M2, f.M2, k.M2);
        }
      }
      copy(out(row + b), theirs(at + static_cast<std::size_t>(b - run.x)), static_cast<std::size_t>(e - b));
      at += static_cast<std::size_t>(run.n);
      x = e;
    }
    fill(y, x, W);
  }
  if (i != m.header.runs)
  {
    throw std::runtime_error("compositing: a message's runs lie outside its chunk or out of order");
  }
  next.valid = unite(next.valid, m.rect);
}

void MpiCompositor::startFrom(RafPiece& next, const RowSpan& rows, const PixelRect& r)
{
  const int W = this->Width, N = this->Bins;
  RafImage& img = next.image;
  const std::size_t px = static_cast<std::size_t>(W) * static_cast<std::size_t>(rows.size());
  img.width = W;
  img.height = rows.size();
  img.bins = N;
  // storage reused from an earlier stage or call only shrinks here: no value is written twice
  img.attenuation.resize(px * N);
  img.transmittance.resize(px);
  img.depthMoment.resize(this->Depth ? px * N : 0);
  img.opticalDepth.resize(this->Tau ? px * N : 0);
  img.moment1.resize(this->Moments ? px * N : 0);
  img.moment2.resize(this->Moments ? px * N : 0);
  next.rows = rows;
  next.valid = r;
}

void MpiCompositor::placeRows(RafPiece& next, const RafPiece& from, int fromBase,
  const PixelRect& r, const RowSpan& span) const
{
  const int W = this->Width, N = this->Bins;
  RafImage& img = next.image;
  const RowSpan rows = next.rows;
  auto identity = [&](std::size_t first, std::size_t count)
  {
    std::fill_n(img.attenuation.data() + first * N, count * N, 0.0f);
    std::fill_n(img.transmittance.data() + first, count, 1.0f);
    if (this->Depth)
    {
      std::fill_n(img.depthMoment.data() + first * N, count * N, 0.0f);
    }
    if (this->Tau)
    {
      std::fill_n(img.opticalDepth.data() + first * N, count * N, 0.0f);
    }
    if (this->Moments)
    {
      std::fill_n(img.moment1.data() + first * N, count * N, 0.0f);
      std::fill_n(img.moment2.data() + first * N, count * N, 0.0f);
    }
  };
  auto copy = [&](std::size_t to, std::size_t fromPixel, std::size_t count)
  {
    std::copy_n(from.image.attenuation.data() + fromPixel * N, count * N, img.attenuation.data() + to * N);
    std::copy_n(from.image.transmittance.data() + fromPixel, count, img.transmittance.data() + to);
    if (this->Depth)
    {
      std::copy_n(from.image.depthMoment.data() + fromPixel * N, count * N, img.depthMoment.data() + to * N);
    }
    if (this->Tau)
    {
      std::copy_n(from.image.opticalDepth.data() + fromPixel * N, count * N, img.opticalDepth.data() + to * N);
    }
    if (this->Moments)
    {
      std::copy_n(from.image.moment1.data() + fromPixel * N, count * N, img.moment1.data() + to * N);
      std::copy_n(from.image.moment2.data() + fromPixel * N, count * N, img.moment2.data() + to * N);
    }
  };
  for (int y = std::max(span.begin, rows.begin); y < std::min(span.end, rows.end); ++y)
  {
    const std::size_t row = static_cast<std::size_t>(y - rows.begin) * W;
    if (r.empty() || y < r.y0 || y >= r.y1)
    {
      identity(row, static_cast<std::size_t>(W));
      continue;
    }
    identity(row, static_cast<std::size_t>(r.x0));
    copy(row + r.x0, static_cast<std::size_t>(y - fromBase) * W + r.x0,
      static_cast<std::size_t>(r.x1 - r.x0));
    identity(row + r.x1, static_cast<std::size_t>(W - r.x1));
  }
}

void MpiCompositor::compact(RafPiece& piece, int base) const
{
  const int W = this->Width, N = this->Bins;
  const std::size_t px = static_cast<std::size_t>(W) * static_cast<std::size_t>(piece.rows.size());
  const std::size_t skip = static_cast<std::size_t>(piece.rows.begin - base) * static_cast<std::size_t>(W);
  RafImage& img = piece.image;
  const auto front = [&](std::vector<float>& v, std::size_t per)
  {
    if (v.empty())
    {
      return;
    }
    // the destination lies before the source: a forward copy is safe
    std::copy(v.begin() + static_cast<std::ptrdiff_t>(skip * per),
      v.begin() + static_cast<std::ptrdiff_t>((skip + px) * per), v.begin());
    v.resize(px * per);
  };
  front(img.attenuation, static_cast<std::size_t>(N));
  front(img.transmittance, 1);
  front(img.depthMoment, static_cast<std::size_t>(N));
  front(img.opticalDepth, static_cast<std::size_t>(N));
  front(img.moment1, static_cast<std::size_t>(N));
  front(img.moment2, static_cast<std::size_t>(N));
  img.width = W;
  img.height = piece.rows.size();
  img.bins = N;
}

int MpiCompositor::chunkRows() const
{
  if (this->ChunkBytes == 0)
  {
    return std::numeric_limits<int>::max();
  }
  const std::size_t perPixel = static_cast<std::size_t>(this->Bins) *
      (1 + (this->Depth ? 1 : 0) + (this->Tau ? 1 : 0) + (this->Moments ? 2 : 0)) + 1;
  const std::size_t row = std::max<std::size_t>(1, perPixel * sizeof(float) * this->Width);
  return static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(this->ChunkBytes / row, 1 << 30)));
}

void MpiCompositor::chunkSends(const Transfer& t, const PixelRect& valid, int K,
  std::vector<PixelRect>& data, std::vector<RowSpan>& cover) const
{
  data.clear();
  cover.clear();
  const PixelRect v = clipRows(valid, t.rows);
  if (v.empty())
  {
    data.push_back(PixelRect{});
    cover.push_back(t.rows);
    return;
  }
  for (int y = v.y0; y < v.y1;)
  {
    const int end = static_cast<int>(std::min<std::int64_t>(v.y1, (static_cast<std::int64_t>(y) / K + 1) * K));
    data.push_back(PixelRect{ v.x0, v.x1, y, end });
    cover.push_back(RowSpan{ y, end });
    y = end;
  }
  // the identity rows above and below the valid rectangle travel with the first and last piece
  cover.front().begin = t.rows.begin;
  cover.back().end = t.rows.end;
}

RafPiece MpiCompositor::composite(const CompositeSchedule& schedule, const std::vector<int>& order,
  RafImage&& local, const PixelRect& valid)
{
  const auto start = std::chrono::steady_clock::now();
  int size = 0;
  MPI_Comm_size(this->Comm, &size);
  if (schedule.processes() != size || static_cast<int>(order.size()) != size)
  {
    std::ostringstream msg;
    msg << "compositing: schedule for " << schedule.processes() << " processes and order of "
        << order.size() << " on a communicator of " << size;
    throw std::invalid_argument(msg.str());
  }
  if (local.height != schedule.height())
  {
    throw std::invalid_argument("compositing: the image height differs from the schedule's");
  }
  this->Width = local.width;
  this->Bins = local.bins;
  this->Depth = !local.depthMoment.empty();
  this->Tau = !local.opticalDepth.empty();
  this->Moments = local.hasMoments();
  if (this->Moments && (!this->Tau || local.moment2.size() != local.moment1.size()))
  {
    throw std::invalid_argument("compositing: the optical-depth moments need both arrays and Tau");
  }
  std::vector<int> positionOf(static_cast<std::size_t>(size), -1);
  for (int q = 0; q < size; ++q)
  {
    positionOf[static_cast<std::size_t>(order[static_cast<std::size_t>(q)])] = q;
  }
  const int me = positionOf[static_cast<std::size_t>(this->Rank)];
  if (me < 0)
  {
    throw std::invalid_argument("compositing: this rank is missing from the visibility order");
  }

  RafPiece current;
  current.rows = { 0, local.height };
  current.valid = clipRows(valid, current.rows);
  current.image = std::move(local);
  int base = 0; // the image row of current's first storage row
  this->Stats = CompositeStats{};
  const int C = this->segments();
  const int K = this->chunkRows();
  std::vector<PixelRect> dataRects;
  std::vector<RowSpan> covers;

  for (int s = 0; s < schedule.stages(); ++s)
  {
    const StagePlan plan = schedule.plan(s, me);
    const int tag = stageTag(s);

    // The stage's rows are cut into chunks of K rows on a grid fixed in the image (both sides
    // compute the same K), and every transfer travels as pieces of at most one chunk each, so
    // that a piece is composited while the next ones arrive and while it is still in cache.
    // Per chunk, the children composited so far are [lo, hi] (or `seed`, the one child partly
    // done): a piece of child hi + 1 goes behind, one of lo - 1 in front; others wait.
    const int firstChunk = plan.after.empty() ? 0 : plan.after.begin / K;
    const int chunks = plan.after.empty() ? 0 : (plan.after.end - 1) / K - firstChunk + 1;
    const int children = std::max(plan.children, 1);
    std::vector<int> remaining(static_cast<std::size_t>(chunks) * children, 0);
    std::vector<int> lo(static_cast<std::size_t>(chunks), -1), hi(lo), seed(lo);
    const auto chunkRange = [&](const RowSpan& rows, int& j0, int& j1)
    {
      const RowSpan in = intersect(rows, plan.after);
      j0 = in.empty() ? 0 : in.begin / K - firstChunk;
      j1 = in.empty() ? 0 : (in.end - 1) / K - firstChunk + 1;
    };
    const Transfer* own = nullptr;
    for (const Transfer& t : plan.receives)
    {
      own = t.peer == me ? &t : own;
      int j0, j1;
      chunkRange(t.rows, j0, j1);
      for (int j = j0; j < j1; ++j)
      {
        ++remaining[static_cast<std::size_t>(j) * children + t.child];
      }
    }
    const auto absorb = [&](int j)
    {
      int* left = remaining.data() + static_cast<std::size_t>(j) * children;
      while (hi[j] + 1 < plan.children && left[hi[j] + 1] == 0)
      {
        ++hi[j];
      }
      while (lo[j] - 1 >= 0 && left[lo[j] - 1] == 0)
      {
        --lo[j];
      }
    };
    const auto done = [&](int j, int c)
    {
      if (--remaining[static_cast<std::size_t>(j) * children + c] > 0)
      {
        return;
      }
      if (lo[j] < 0)
      {
        lo[j] = hi[j] = c;
        seed[j] = -1;
      }
      else if (c == hi[j] + 1)
      {
        hi[j] = c;
      }
      else
      {
        lo[j] = c;
      }
      absorb(j);
    };

    // 1. Receives: per peer a ring of `Depth` slots, each for one piece of at most K rows
    // (1 + C messages). A peer's first piece says how many follow; slots are posted again as
    // their pieces are composited, in order, so MPI matches them to the peer's pieces in order.
    struct Incoming
    {
      const Transfer* transfer;
      int total = -1; ///< pieces the peer sends (known from its first header)
      int posted = 0, consumed = 0;
      int cursor = 0; ///< rows accounted for so far
      std::size_t slotBytes = 0;
      Layout layout;
    };
    std::vector<Incoming> incoming;
    for (const Transfer& t : plan.receives)
    {
      if (t.peer != me)
      {
        Incoming in;
        in.transfer = &t;
        in.cursor = t.rows.begin;
        in.layout = this->layout(PixelRect{ 0, this->Width, 0, std::min(K, t.rows.size()) });
        incoming.push_back(in);
      }
    }
    const int D = RingDepth;
    const std::size_t slots = incoming.size() * D;
    if (this->RecvBuffers.size() < slots)
    {
      this->RecvBuffers.resize(slots);
    }
    std::vector<Piece> pieces(slots);
    std::vector<char> slotState(slots, 0); // 0 free, 1 posted, 2 held (arrived, waiting)
    this->Requests.assign(slots * C, MPI_REQUEST_NULL);
    const auto post = [&](std::size_t k)
    {
      Incoming& in = incoming[k];
      for (int d = 0; d < D; ++d)
      {
        const std::size_t slot = k * D + d;
        if (slotState[slot] != 0)
        {
          continue;
        }
        if (in.total < 0 ? in.posted > 0 : in.posted >= in.total)
        {
          return;
        }
        Buffer& buf = this->RecvBuffers[slot];
        buf.resize(in.layout.total);
        Piece& piece = pieces[slot];
        piece = Piece{};
        piece.header = buf.data();
        piece.child = in.transfer->child;
        piece.seq = in.posted;
        for (int i = 0; i < C; ++i)
        {
          const std::size_t end = i + 1 < C ? in.layout.at[i + 1] : in.layout.total;
          check(MPI_Irecv(buf.data() + in.layout.at[i], static_cast<int>(end - in.layout.at[i]),
                  MPI_BYTE, order[static_cast<std::size_t>(in.transfer->peer)], tag, this->Comm,
                  &this->Requests[slot * C + i]),
            "MPI_Irecv");
          if (i > 0)
          {
            piece.channel[i - 1] = reinterpret_cast<const float*>(buf.data() + in.layout.at[i]);
          }
        }
        slotState[slot] = 1;
        ++in.posted;
      }
    };
    for (std::size_t k = 0; k < incoming.size(); ++k)
    {
      post(k);
    }

    // 2. Sends: the pieces of the valid rectangle in each peer's rows, all posted at once.
    this->SendRequests.clear();
    std::size_t sendPieces = 0;
    for (const Transfer& t : plan.sends)
    {
      this->chunkSends(t, current.valid, K, dataRects, covers);
      const int dest = order[static_cast<std::size_t>(t.peer)];
      const int n = static_cast<int>(dataRects.size());
      for (int i = 0; i < n; ++i, ++sendPieces)
      {
        if (this->SendBuffers.size() <= sendPieces)
        {
          this->SendBuffers.resize(sendPieces + 1);
        }
        Buffer& buf = this->SendBuffers[sendPieces];
        Segments seg;
        {
          RAF_PROFILE(0);
          seg = this->pack(current, base, dataRects[static_cast<std::size_t>(i)], buf);
        }
        RAF_PROFILE(6);
        Header h;
        std::memcpy(&h, buf.data(), sizeof h);
        h.cover0 = covers[static_cast<std::size_t>(i)].begin;
        h.cover1 = covers[static_cast<std::size_t>(i)].end;
        h.more = n - 1 - i;
        std::memcpy(buf.data(), &h, sizeof h);
        for (int m = 0; m < C; ++m)
        {
          // MPI's send buffers are const void* only since MPI 3
          void* data = const_cast<void*>(seg.data[m]);
          const int bytes = static_cast<int>(seg.bytes[m]);
          MPI_Request req;
          check(this->Synchronous
              ? MPI_Issend(data, bytes, MPI_BYTE, dest, tag, this->Comm, &req)
              : MPI_Isend(data, bytes, MPI_BYTE, dest, tag, this->Comm, &req),
            "MPI_Isend");
          this->SendRequests.push_back(req);
          this->Stats.bytesSent += seg.bytes[m];
        }
      }
      this->Stats.messagesSent += 1;
    }

    // 3. The new piece: own rows kept in place or copied in (the identity elsewhere), then the
    // received pieces composited as they arrive. Storage is reused from an earlier stage's
    // piece (spans only shrink).
    RafPiece next;
    int nextBase = plan.after.begin;
    // In place: the new rows lie inside the rows held, all of them this process's own. Sends
    // still in flight from this storage (whole rows) read only rows of other members' new spans,
    // which are disjoint from this one's, and they complete before the storage changes hands.
    // In the last stage, rows kept in place but not at the front of their storage would have to
    // be moved there afterwards (a pass over all of them): they are composited into new storage
    // instead, each chunk copied in just before its pieces are composited there, in cache.
    const bool last = s + 1 == schedule.stages();
    const bool inPlace = own && own->rows == plan.after && !plan.after.empty() &&
      plan.after.begin >= current.rows.begin && plan.after.end <= current.rows.end &&
      !(last && base != plan.after.begin);
    const PixelRect ownRect = own ? clipRows(current.valid, own->rows) : PixelRect{};
    std::vector<char> placed;
    if (inPlace)
    {
      // outside the valid rectangle the rows are the identity already
      next.image = std::move(current.image);
      next.rows = plan.after;
      next.valid = ownRect;
      nextBase = base;
    }
    else
    {
      next.image = std::move(this->Spare);
      this->startFrom(next, plan.after, ownRect);
      placed.assign(static_cast<std::size_t>(chunks), 0);
    }
    // chunk j of the new rows holds the own rows (the identity elsewhere) from here on
    const auto place = [&](int j)
    {
      if (inPlace || placed[static_cast<std::size_t>(j)])
      {
        return;
      }
      placed[static_cast<std::size_t>(j)] = 1;
      const int y0 = (firstChunk + j) * K;
      RAF_PROFILE(3);
      this->placeRows(next, current, base, ownRect,
        RowSpan{ y0, static_cast<int>(std::min<std::int64_t>(static_cast<std::int64_t>(y0) + K, plan.after.end)) });
    };
    if (own)
    {
      int j0, j1;
      chunkRange(own->rows, j0, j1);
      for (int j = j0; j < j1; ++j)
      {
        seed[j] = own->child;
        done(j, own->child);
      }
    }
    // A piece arrived: each chunk of the rows it covers becomes an item of its child, the one
    // its data lies in (if any) waiting in its slot, the others identity (nothing to composite,
    // but they take their turn in the chunk's order like any piece).
    struct Item
    {
      int chunk, child;
      std::ptrdiff_t slot; ///< -1: identity
    };
    std::vector<Item> held;
    const auto tryItem = [&](const Item& it) -> bool
    {
      const int j = it.chunk, c = it.child;
      const bool behind = lo[j] < 0 ? (seed[j] < 0 || seed[j] == c) : c == hi[j] + 1;
      const bool inFront = lo[j] >= 0 && c == lo[j] - 1;
      if (!behind && !inFront)
      {
        return false;
      }
      if (lo[j] < 0)
      {
        seed[j] = c;
      }
      if (it.slot >= 0 && !inPlace && !placed[static_cast<std::size_t>(j)])
      {
        // the chunk's first data: own rows and the piece composited into the new storage at once
        placed[static_cast<std::size_t>(j)] = 1;
        const int y0 = (firstChunk + j) * K;
        RAF_PROFILE(2);
        this->placeComposited(next, current, base, ownRect,
          RowSpan{ y0, static_cast<int>(std::min<std::int64_t>(static_cast<std::int64_t>(y0) + K, plan.after.end)) },
          pieces[static_cast<std::size_t>(it.slot)], inFront);
      }
      else if (it.slot >= 0)
      {
        place(j);
        RAF_PROFILE(2);
        this->compositeMessage(next, nextBase, pieces[static_cast<std::size_t>(it.slot)], inFront);
      }
      if (remaining[static_cast<std::size_t>(j) * children + c] <= 0)
      {
        throw std::runtime_error("compositing: a chunk received twice (schedule inconsistent)");
      }
      done(j, c);
      return true;
    };
    std::size_t left = incoming.size(); // first pieces; the rest counted once their total is known
    std::vector<int> seq(slots, 0);
    while (left > 0)
    {
      int index = MPI_UNDEFINED;
      MPI_Status status;
      {
        RAF_PROFILE(1);
        check(MPI_Waitany(static_cast<int>(this->Requests.size()), this->Requests.data(), &index, &status),
          "MPI_Waitany (receives)");
      }
      if (index == MPI_UNDEFINED)
      {
        throw std::logic_error("compositing: waiting for pieces that were never asked for");
      }
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      const std::size_t slot = static_cast<std::size_t>(index / C);
      const std::size_t k = slot / D;
      Incoming& in = incoming[k];
      Piece& arrived = pieces[slot];
      arrived.bytes[index % C] = static_cast<std::size_t>(count);
      if (index % C == 0)
      {
        Header h;
        if (arrived.bytes[0] < sizeof h)
        {
          throw std::runtime_error("compositing: a message is shorter than its header");
        }
        std::memcpy(&h, arrived.header, sizeof h);
        const PixelRect r{ h.x0, h.x1, h.y0, h.y1 };
        const bool first = in.total < 0;
        if (h.more < 0 || (!first && h.more != in.total - 1 - arrived.seq) ||
          h.cover0 < in.transfer->rows.begin || h.cover1 > in.transfer->rows.end ||
          h.cover1 <= h.cover0 ||
          (!r.empty() && (r.y0 < h.cover0 || r.y1 > h.cover1 || r.y0 / K != (r.y1 - 1) / K)))
        {
          throw std::runtime_error("compositing: a message's rows do not follow the schedule");
        }
        if (first)
        {
          in.total = 1 + h.more;
          left += static_cast<std::size_t>(h.more);
          post(k);
        }
      }
      if (++arrived.arrived < C)
      {
        continue;
      }
      Header h;
      std::memcpy(&h, arrived.header, sizeof h);
      const PixelRect r{ h.x0, h.x1, h.y0, h.y1 };
      const int dataChunk = !r.empty() && h.runs > 0 ? r.y0 / K - firstChunk : -1;
      int j0, j1;
      chunkRange(RowSpan{ h.cover0, h.cover1 }, j0, j1);
      for (int j = j0; j < j1; ++j)
      {
        held.push_back(Item{ j, arrived.child, j == dataChunk ? static_cast<std::ptrdiff_t>(slot) : -1 });
      }
      --left;
      ++in.consumed;
      if (dataChunk < 0)
      {
        slotState[slot] = 0; // nothing to composite: the slot takes the next piece now
        post(k);
      }
      for (bool progress = true; progress;)
      {
        progress = false;
        for (std::size_t i = 0; i < held.size(); ++i)
        {
          const Item it = held[i];
          if (!tryItem(it))
          {
            continue;
          }
          held.erase(held.begin() + static_cast<std::ptrdiff_t>(i));
          if (it.slot >= 0)
          {
            slotState[static_cast<std::size_t>(it.slot)] = 0;
            post(static_cast<std::size_t>(it.slot) / D);
          }
          progress = true;
          break;
        }
      }
    }
    if (!held.empty())
    {
      throw std::logic_error("compositing: received pieces left over (schedule inconsistent)");
    }
    for (int j = 0; j < chunks; ++j)
    {
      place(j); // chunks whose pieces were all the identity
    }
    {
      RAF_PROFILE(4);
      check(MPI_Waitall(static_cast<int>(this->SendRequests.size()), this->SendRequests.data(),
              MPI_STATUSES_IGNORE),
        "MPI_Waitall (sends)");
    }
    for (const Incoming& in : incoming)
    {
      if (in.consumed != in.total)
      {
        throw std::logic_error("compositing: pieces missing (schedule inconsistent)");
      }
    }
    if (!inPlace)
    {
      this->Spare = std::move(current.image);
    }
    current = std::move(next);
    base = nextBase;
  }
  if (base != current.rows.begin || current.image.height != current.rows.size())
  {
    // the result's rows to the front of the storage they were composited in
    RAF_PROFILE(5);
    this->compact(current, base);
  }
  if (schedule.stages() == 0)
  {
    current.valid = clipRows(valid, current.rows);
  }
  this->Stats.seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return current;
}
}
