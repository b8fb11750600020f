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

std::size_t MpiCompositor::packedBytes(const PixelRect& r) const
{
  const std::size_t px = static_cast<std::size_t>(r.pixels());
  const std::size_t perPixel =
    static_cast<std::size_t>(this->Bins) * (1 + (this->Depth ? 1 : 0) + (this->Tau ? 1 : 0)) + 1;
  return sizeof(Header) + px * perPixel * sizeof(float);
}

// Layout: Header, then F of the rectangle (row by row, N per pixel), T, D, Tau.
void MpiCompositor::pack(const RafPiece& from, const PixelRect& r, std::vector<char>& out) const
{
  out.resize(this->packedBytes(r));
  Header h{ r.x0, r.x1, r.y0, r.y1 };
  std::memcpy(out.data(), &h, sizeof h);
  char* p = out.data() + sizeof h;
  if (r.empty())
  {
    return;
  }
  const int W = this->Width, N = this->Bins, w = r.x1 - r.x0;
  auto copyRows = [&](const std::vector<float>& v, int per)
  {
    for (int y = r.y0; y < r.y1; ++y)
    {
      const std::size_t at = (static_cast<std::size_t>(y - from.rows.begin) * W + r.x0) * per;
      const std::size_t n = static_cast<std::size_t>(w) * per * sizeof(float);
      std::memcpy(p, v.data() + at, n);
      p += n;
    }
  };
  copyRows(from.image.attenuation, N);
  copyRows(from.image.transmittance, 1);
  if (this->Depth)
  {
    copyRows(from.image.depthMoment, N);
  }
  if (this->Tau)
  {
    copyRows(from.image.opticalDepth, N);
  }
}

void MpiCompositor::compositeUnder(RafPiece& into, const char* msg) const
{
  Header h;
  std::memcpy(&h, msg, sizeof h);
  const PixelRect r{ h.x0, h.x1, h.y0, h.y1 };
  if (r.empty())
  {
    return;
  }
  if (r.x0 < 0 || r.x1 > this->Width || r.y0 < into.rows.begin || r.y1 > into.rows.end)
  {
    throw std::runtime_error("compositing: a message's rectangle lies outside the rows it is for");
  }
  const int W = this->Width, N = this->Bins, w = r.x1 - r.x0;
  const std::size_t rowPixels = static_cast<std::size_t>(w);
  const float* F = reinterpret_cast<const float*>(msg + sizeof h);
  const std::size_t px = static_cast<std::size_t>(r.pixels());
  const float* T = F + px * N;
  const float* D = this->Depth ? T + px : nullptr;
  const float* Tau = this->Tau ? (D ? D + px * N : T + px) : nullptr;
  for (int y = r.y0; y < r.y1; ++y)
  {
    const std::size_t local = static_cast<std::size_t>(y - into.rows.begin) * W + r.x0;
    const std::size_t remote = static_cast<std::size_t>(y - r.y0) * rowPixels;
    compositeOver(N, w, into.image.attenuation.data() + local * N,
      into.image.transmittance.data() + local,
      this->Depth ? into.image.depthMoment.data() + local * N : nullptr,
      this->Tau ? into.image.opticalDepth.data() + local * N : nullptr, F + remote * N,
      T + remote, D ? D + remote * N : nullptr, Tau ? Tau + remote * N : nullptr);
  }
  into.valid = unite(into.valid, r);
}

void MpiCompositor::compositeUnder(RafPiece& into, const RafPiece& back, const PixelRect& r) const
{
  if (r.empty())
  {
    return;
  }
  const int W = this->Width, N = this->Bins, w = r.x1 - r.x0;
  for (int y = r.y0; y < r.y1; ++y)
  {
    const std::size_t a = static_cast<std::size_t>(y - into.rows.begin) * W + r.x0;
    const std::size_t b = static_cast<std::size_t>(y - back.rows.begin) * W + r.x0;
    compositeOver(N, w, into.image.attenuation.data() + a * N, into.image.transmittance.data() + a,
      this->Depth ? into.image.depthMoment.data() + a * N : nullptr,
      this->Tau ? into.image.opticalDepth.data() + a * N : nullptr,
      back.image.attenuation.data() + b * N, back.image.transmittance.data() + b,
      this->Depth ? back.image.depthMoment.data() + b * N : nullptr,
      this->Tau ? back.image.opticalDepth.data() + b * N : nullptr);
  }
  into.valid = unite(into.valid, r);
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
  this->Stats = CompositeStats{};

  for (int s = 0; s < schedule.stages(); ++s)
  {
    const StagePlan plan = schedule.plan(s, me);
    const int tag = TagBase + s;
    this->Requests.clear();

    // 1. Receives first, each into a buffer large enough for its whole row span.
    std::size_t nr = 0;
    for (const Transfer& t : plan.receives)
    {
      if (t.peer != me)
      {
        ++nr;
      }
    }
    if (this->RecvBuffers.size() < nr)
    {
      this->RecvBuffers.resize(nr);
    }
    std::vector<const Transfer*> remote;
    for (const Transfer& t : plan.receives)
    {
      if (t.peer == me)
      {
        continue;
      }
      std::vector<char>& buf = this->RecvBuffers[remote.size()];
      buf.resize(this->packedBytes({ 0, this->Width, t.rows.begin, t.rows.end }));
      MPI_Request req;
      check(MPI_Irecv(buf.data(), static_cast<int>(buf.size()), MPI_BYTE,
              order[static_cast<std::size_t>(t.peer)], tag, this->Comm, &req),
        "MPI_Irecv");
      this->Requests.push_back(req);
      remote.push_back(&t);
    }
    const std::size_t receives = this->Requests.size();

    // 2. Sends: only the part of the valid rectangle in the peer's rows.
    if (this->SendBuffers.size() < plan.sends.size())
    {
      this->SendBuffers.resize(plan.sends.size());
    }
    for (std::size_t i = 0; i < plan.sends.size(); ++i)
    {
      const Transfer& t = plan.sends[i];
      this->pack(current, clipRows(current.valid, t.rows), this->SendBuffers[i]);
      MPI_Request req;
      const int dest = order[static_cast<std::size_t>(t.peer)];
      std::vector<char>& buf = this->SendBuffers[i];
      check(this->Synchronous
          ? MPI_Issend(buf.data(), static_cast<int>(buf.size()), MPI_BYTE, dest, tag, this->Comm, &req)
          : MPI_Isend(buf.data(), static_cast<int>(buf.size()), MPI_BYTE, dest, tag, this->Comm, &req),
        "MPI_Isend");
      this->Requests.push_back(req);
      this->Stats.messagesSent += 1;
      this->Stats.bytesSent += buf.size();
    }

    // 3. Composite children front to back into a fresh piece of the new rows.
    check(MPI_Waitall(static_cast<int>(receives), this->Requests.data(), MPI_STATUSES_IGNORE),
      "MPI_Waitall (receives)");
    // The new piece reuses the storage of an earlier stage's piece: spans only shrink, so after
    // the first stage no memory is allocated (and no fresh pages are touched).
    RafPiece next;
    next.rows = plan.after;
    next.image = std::move(this->Spare);
    resetToIdentity(next.image, this->Width, plan.after.size(), this->Bins, this->Depth, this->Tau);
    for (int c = 0; c < plan.children; ++c)
    {
      for (const Transfer& t : plan.receives)
      {
        if (t.child != c)
        {
          continue;
        }
        if (t.peer == me)
        {
          this->compositeUnder(next, current, clipRows(current.valid, t.rows));
        }
        else
        {
          const auto k = static_cast<std::size_t>(std::find(remote.begin(), remote.end(), &t) - remote.begin());
          this->compositeUnder(next, this->RecvBuffers[k].data());
        }
      }
    }
    check(MPI_Waitall(static_cast<int>(this->Requests.size() - receives),
            this->Requests.data() + receives, MPI_STATUSES_IGNORE),
      "MPI_Waitall (sends)");
    this->Spare = std::move(current.image);
    current = std::move(next);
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
