#include "rafMpiCompositor.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace raf
{
RafImage identityImage(int width, int rows, int bins, bool depth, bool tau)
{
  return RafImage(width, std::max(0, rows), bins, depth, tau);
}

void resetToIdentity(RafImage& img, int width, int rows, int bins, bool depth, bool tau)
{
  rows = std::max(0, rows);
  const std::size_t px = static_cast<std::size_t>(width) * static_cast<std::size_t>(rows);
  img.width = width;
  img.height = rows;
  img.bins = bins;
  img.attenuation.assign(px * bins, 0.0f);
  img.transmittance.assign(px, 1.0f);
  img.depthMoment.assign(depth ? px * bins : 0, 0.0f);
  img.opticalDepth.assign(tau ? px * bins : 0, 0.0f);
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
    px * sizeof(float), px * N * sizeof(float), px * N * sizeof(float) };
  int k = 0;
  for (int i = 0; i < MaxSegments; ++i)
  {
    if ((i == 3 && !this->Depth) || (i == 4 && !this->Tau))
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
/// Whether pixel p of an image holds the identity (F = D = Tau = 0, T = 1).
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
  for (const std::vector<float>* c : { &img.depthMoment, &img.opticalDepth })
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

/// front := back (+) front, the operator with the incoming pixels in front:
/// F = F_b + T_b F, D = D_b + T_b D, T = T_b T, Tau = Tau_b + Tau.
void compositeInFront(int bins, std::int64_t count, float* F, float* T, float* D, float* Tau,
  const float* bF, const float* bT, const float* bD, const float* bTau)
{
  for (std::int64_t p = 0; p < count; ++p)
  {
    const float tb = bT[p];
    const std::int64_t base = p * bins;
    for (int k = 0; k < bins; ++k)
    {
      F[base + k] = bF[base + k] + tb * F[base + k];
    }
    if (D)
    {
      for (int k = 0; k < bins; ++k)
      {
        D[base + k] = bD[base + k] + tb * D[base + k];
      }
    }
    if (Tau)
    {
      for (int k = 0; k < bins; ++k)
      {
        Tau[base + k] += bTau[base + k];
      }
    }
    T[p] = tb * T[p];
  }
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
  Header h{ r.x0, r.x1, r.y0, r.y1, 0 };
  if (r.empty())
  {
    h = Header{ 0, 0, 0, 0, 0 };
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
  const std::vector<float>* channels[4] = { &img.attenuation, &img.transmittance,
    this->Depth ? &img.depthMoment : &img.opticalDepth, &img.opticalDepth };
  const int per[4] = { N, 1, N, N };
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

void MpiCompositor::compositeMessage(RafPiece& into, int base, const Piece& msg, bool inFront) const
{
  Header h;
  if (msg.bytes[0] < sizeof h)
  {
    throw std::runtime_error("compositing: a message is shorter than its header");
  }
  std::memcpy(&h, msg.header, sizeof h);
  const PixelRect r{ h.x0, h.x1, h.y0, h.y1 };
  if (r.empty() || h.runs == 0)
  {
    return;
  }
  if (r.x0 < 0 || r.x1 > this->Width || r.y0 < into.rows.begin || r.y1 > into.rows.end || h.runs < 0 ||
    msg.bytes[0] != sizeof h + static_cast<std::size_t>(h.runs) * sizeof(Run))
  {
    throw std::runtime_error("compositing: a message's rectangle lies outside the rows it is for");
  }
  const int W = this->Width, N = this->Bins;
  const Run* runs = reinterpret_cast<const Run*>(msg.header + sizeof h);
  std::size_t active = 0;
  for (int i = 0; i < h.runs; ++i)
  {
    active += static_cast<std::size_t>(std::max(0, runs[i].n));
  }
  const int C = this->segments();
  const std::size_t per[4] = { static_cast<std::size_t>(N), 1, static_cast<std::size_t>(N),
    static_cast<std::size_t>(N) };
  for (int c = 0; c + 1 < C; ++c)
  {
    if (msg.bytes[c + 1] != active * per[c] * sizeof(float))
    {
      throw std::runtime_error("compositing: a message's channels do not match its runs");
    }
  }
  const float* F = msg.channel[0];
  const float* T = msg.channel[1];
  const float* D = this->Depth ? msg.channel[2] : nullptr;
  const float* Tau = this->Tau ? msg.channel[this->Depth ? 3 : 2] : nullptr;
  std::size_t at = 0;
  for (int i = 0; i < h.runs; ++i)
  {
    const Run& run = runs[i];
    if (run.y < r.y0 || run.y >= r.y1 || run.x < r.x0 || run.n < 0 || run.x + run.n > r.x1)
    {
      throw std::runtime_error("compositing: a message's run lies outside its rectangle");
    }
    const std::size_t local = static_cast<std::size_t>(run.y - base) * W + run.x;
    float* aF = into.image.attenuation.data() + local * N;
    float* aT = into.image.transmittance.data() + local;
    float* aD = this->Depth ? into.image.depthMoment.data() + local * N : nullptr;
    float* aTau = this->Tau ? into.image.opticalDepth.data() + local * N : nullptr;
    const float* mF = F + at * N;
    const float* mT = T + at;
    const float* mD = D ? D + at * N : nullptr;
    const float* mTau = Tau ? Tau + at * N : nullptr;
    if (inFront)
    {
      compositeInFront(N, run.n, aF, aT, aD, aTau, mF, mT, mD, mTau);
    }
    else
    {
      compositeOver(N, run.n, aF, aT, aD, aTau, mF, mT, mD, mTau);
    }
    at += static_cast<std::size_t>(run.n);
  }
  into.valid = unite(into.valid, r);
}

void MpiCompositor::startFrom(
  RafPiece& next, const RowSpan& rows, const RafPiece& from, int fromBase, const PixelRect& r)
{
  const int W = this->Width, N = this->Bins;
  RafImage& img = next.image;
  const std::size_t px = static_cast<std::size_t>(W) * static_cast<std::size_t>(rows.size());
  img.width = W;
  img.height = rows.size();
  img.bins = N;
  // storage reused from an earlier stage only shrinks here: no value is written twice
  img.attenuation.resize(px * N);
  img.transmittance.resize(px);
  img.depthMoment.resize(this->Depth ? px * N : 0);
  img.opticalDepth.resize(this->Tau ? px * N : 0);
  next.rows = rows;
  next.valid = r;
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
  };
  for (int y = rows.begin; y < rows.end; ++y)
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
  img.width = W;
  img.height = piece.rows.size();
  img.bins = N;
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

  for (int s = 0; s < schedule.stages(); ++s)
  {
    const StagePlan plan = schedule.plan(s, me);
    const int tag = stageTag(s);
    this->Requests.clear();

    // 1. Receives first, each into a buffer large enough for its whole row span: 1 + C messages
    // per piece, each into its own part of the buffer.
    const int C = this->segments();
    std::vector<Piece> pieces;
    const Transfer* own = nullptr;
    for (const Transfer& t : plan.receives)
    {
      if (t.peer == me)
      {
        own = &t;
        continue;
      }
      const std::size_t k = pieces.size();
      if (this->RecvBuffers.size() <= k)
      {
        this->RecvBuffers.resize(k + 1);
      }
      Buffer& buf = this->RecvBuffers[k];
      const PixelRect rows{ 0, this->Width, t.rows.begin, t.rows.end };
      const Layout l = this->layout(rows);
      buf.resize(l.total);
      Piece piece{};
      piece.header = buf.data();
      piece.child = t.child;
      for (int i = 0; i < C; ++i)
      {
        const std::size_t end = i + 1 < C ? l.at[i + 1] : l.total;
        MPI_Request req;
        check(MPI_Irecv(buf.data() + l.at[i], static_cast<int>(end - l.at[i]), MPI_BYTE,
                order[static_cast<std::size_t>(t.peer)], tag, this->Comm, &req),
          "MPI_Irecv");
        this->Requests.push_back(req);
        if (i > 0)
        {
          piece.channel[i - 1] = reinterpret_cast<const float*>(buf.data() + l.at[i]);
        }
      }
      pieces.push_back(piece);
    }
    const std::size_t receives = this->Requests.size();

    // 2. Sends: only the runs of the valid rectangle in the peer's rows.
    if (this->SendBuffers.size() < plan.sends.size())
    {
      this->SendBuffers.resize(plan.sends.size());
    }
    for (std::size_t i = 0; i < plan.sends.size(); ++i)
    {
      const Transfer& t = plan.sends[i];
      const Segments seg =
        this->pack(current, base, clipRows(current.valid, t.rows), this->SendBuffers[i]);
      const int dest = order[static_cast<std::size_t>(t.peer)];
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
        this->Requests.push_back(req);
        this->Stats.bytesSent += seg.bytes[m];
      }
      this->Stats.messagesSent += 1;
    }

    // 3. The new piece: own rows kept in place or copied in (the identity elsewhere), then the
    // received pieces composited as they arrive. Children [lo, hi] are complete; a piece of
    // child hi + 1 goes behind, one of lo - 1 in front; others wait in their buffers. Storage is
    // reused from an earlier stage's piece (spans only shrink).
    std::vector<int> remaining(static_cast<std::size_t>(std::max(plan.children, 1)), 0);
    for (const Transfer& t : plan.receives)
    {
      ++remaining[static_cast<std::size_t>(t.child)];
    }
    RafPiece next;
    int nextBase = plan.after.begin;
    // In place: the new rows lie inside the rows held, all of them this process's own. Sends
    // still in flight from this storage (whole rows) read only rows of other members' new spans,
    // which are disjoint from this one's, and they complete before the storage changes hands.
    const bool inPlace = own && own->rows == plan.after && !plan.after.empty() &&
      plan.after.begin >= current.rows.begin && plan.after.end <= current.rows.end;
    if (!inPlace)
    {
      next.image = std::move(this->Spare);
    }
    int lo = -1, hi = -1, seed = -1;
    const auto absorb = [&]()
    {
      while (hi + 1 < plan.children && remaining[static_cast<std::size_t>(hi + 1)] == 0)
      {
        ++hi;
      }
      while (lo - 1 >= 0 && remaining[static_cast<std::size_t>(lo - 1)] == 0)
      {
        --lo;
      }
    };
    const auto done = [&](int c)
    {
      if (--remaining[static_cast<std::size_t>(c)] > 0)
      {
        return;
      }
      if (lo < 0)
      {
        lo = hi = c;
        seed = -1;
      }
      else if (c == hi + 1)
      {
        hi = c;
      }
      else
      {
        lo = c;
      }
      absorb();
    };
    if (inPlace)
    {
      // outside the valid rectangle the rows are the identity already
      next.image = std::move(current.image);
      next.rows = plan.after;
      next.valid = clipRows(current.valid, own->rows);
      nextBase = base;
      seed = own->child;
      done(own->child);
    }
    else if (own)
    {
      this->startFrom(next, plan.after, current, base, clipRows(current.valid, own->rows));
      seed = own->child;
      done(own->child);
    }
    else
    {
      this->startFrom(next, plan.after, current, base, PixelRect{});
    }
    std::vector<int> held;
    std::vector<MPI_Request> pending(this->Requests.begin(), this->Requests.begin() + receives);
    for (std::size_t left = receives; left > 0; --left)
    {
      int index = MPI_UNDEFINED;
      MPI_Status status;
      check(MPI_Waitany(static_cast<int>(receives), pending.data(), &index, &status),
        "MPI_Waitany (receives)");
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      Piece& arrived = pieces[static_cast<std::size_t>(index / C)];
      arrived.bytes[index % C] = static_cast<std::size_t>(count);
      if (++arrived.arrived < C)
      {
        continue;
      }
      held.push_back(index / C);
      for (bool progress = true; progress;)
      {
        progress = false;
        for (std::size_t i = 0; i < held.size(); ++i)
        {
          const Piece& piece = pieces[static_cast<std::size_t>(held[i])];
          const int c = piece.child;
          const bool behind = lo < 0 ? (seed < 0 || seed == c) : c == hi + 1;
          const bool inFront = lo >= 0 && c == lo - 1;
          if (!behind && !inFront)
          {
            continue;
          }
          if (lo < 0)
          {
            seed = c;
          }
          this->compositeMessage(next, nextBase, piece, inFront);
          held.erase(held.begin() + static_cast<std::ptrdiff_t>(i));
          done(c);
          progress = true;
          break;
        }
      }
    }
    if (!held.empty())
    {
      throw std::logic_error("compositing: received pieces left over (schedule inconsistent)");
    }
    check(MPI_Waitall(static_cast<int>(this->Requests.size() - receives),
            this->Requests.data() + receives, MPI_STATUSES_IGNORE),
      "MPI_Waitall (sends)");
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
