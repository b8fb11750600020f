#include "rafMpiBoundaryExchange.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

namespace raf
{
namespace
{
constexpr int TagBase = 0x5B00; ///< phase a uses TagBase + a

std::int64_t points(const Extent& e)
{
  std::int64_t n = 1;
  for (int a = 0; a < 3; ++a)
  {
    const int d = e[2 * a + 1] - e[2 * a] + 1;
    if (d <= 0)
    {
      return 0;
    }
    n *= d;
  }
  return n;
}

bool overlaps(const Extent& a, const Extent& b)
{
  for (int ax = 0; ax < 3; ++ax)
  {
    if (a[2 * ax + 1] < b[2 * ax] || b[2 * ax + 1] < a[2 * ax])
    {
      return false;
    }
  }
  return true;
}

bool inside(const Extent& e, int i, int j, int k)
{
  return i >= e[0] && i <= e[1] && j >= e[2] && j <= e[3] && k >= e[4] && k <= e[5];
}

int overlapLength(int a0, int a1, int b0, int b1)
{
  return std::max(0, std::min(a1, b1) - std::max(a0, b0) + 1);
}

/// Which block sends point (i, j, k) of block b's phase-a request: one whose original extent
/// holds the point's coordinate along a and along the axes not yet exchanged, and whose current
/// extent holds it along the axes already exchanged; among those the one that looks most like
/// b's face neighbour (largest overlap with b on the other axes), then the lowest rank. The
/// point's owner is always a candidate, so there is always a supplier; any candidate holds the
/// right value.
int supplier(const std::vector<Extent>& orig, const std::vector<Extent>& cur,
  const std::vector<int>& near, int b, int a, const int p[3])
{
  int best = -1, bestScore = -1;
  for (int c : near)
  {
    if (c == b)
    {
      continue;
    }
    bool ok = true;
    int score = 0;
    for (int e = 0; e < 3 && ok; ++e)
    {
      const Extent& x = (e < a) ? cur[static_cast<std::size_t>(c)] : orig[static_cast<std::size_t>(c)];
      ok = p[e] >= x[2 * e] && p[e] <= x[2 * e + 1];
      if (e != a)
      {
        score += overlapLength(orig[static_cast<std::size_t>(c)][2 * e], orig[static_cast<std::size_t>(c)][2 * e + 1],
          orig[static_cast<std::size_t>(b)][2 * e], orig[static_cast<std::size_t>(b)][2 * e + 1]);
      }
    }
    if (ok && score > bestScore)
    {
      best = c;
      bestScore = score;
    }
  }
  return best;
}

void check(int code, const char* what)
{
  if (code != MPI_SUCCESS)
  {
    throw std::runtime_error(std::string("boundary exchange: ") + what + " failed");
  }
}
}

Extent extendedExtent(const Extent& e, const Extent& whole)
{
  Extent x = e;
  for (int a = 0; a < 3; ++a)
  {
    if (x[2 * a + 1] < whole[2 * a + 1])
    {
      x[2 * a + 1] += 1;
    }
  }
  return x;
}

PieceLayout classifyPieces(const std::vector<Extent>& extents, const std::vector<bool>& empty,
  const Extent& whole, std::string* reason)
{
  std::vector<std::size_t> used;
  for (std::size_t b = 0; b < extents.size(); ++b)
  {
    if (!empty[b])
    {
      used.push_back(b);
    }
  }
  if (used.size() <= 1)
  {
    return PieceLayout::Single;
  }
  std::int64_t sum = 0;
  bool anyOverlap = false;
  for (std::size_t i = 0; i < used.size(); ++i)
  {
    sum += points(extents[used[i]]);
    for (std::size_t j = i + 1; j < used.size(); ++j)
    {
      anyOverlap = anyOverlap || overlaps(extents[used[i]], extents[used[j]]);
    }
  }
  if (anyOverlap)
  {
    return PieceLayout::Shared;
  }
  if (sum == points(whole))
  {
    return PieceLayout::Disjoint;
  }
  if (reason)
  {
    std::ostringstream msg;
    msg << "the pieces hold " << sum << " points without sharing any, but the whole extent has "
        << points(whole) << ": they do not tile it";
    *reason = msg.str();
  }
  return PieceLayout::Invalid;
}

ExchangeStats exchangeBoundaries(MPI_Comm comm, const std::vector<Extent>& extents,
  const std::vector<bool>& empty, const Extent& whole, int bytesPerValue,
  std::vector<unsigned char>& values, Extent& extent, bool synchronousSends)
{
  const auto start = std::chrono::steady_clock::now();
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  if (static_cast<int>(extents.size()) != size || static_cast<int>(empty.size()) != size)
  {
    throw std::invalid_argument("boundary exchange: one extent per rank is needed");
  }
  ExchangeStats stats;
  const std::size_t B = static_cast<std::size_t>(bytesPerValue);
  std::vector<Extent> cur = extents;
  std::vector<int> blocks;
  for (int b = 0; b < size; ++b)
  {
    if (!empty[static_cast<std::size_t>(b)])
    {
      blocks.push_back(b);
    }
  }

  for (int a = 0; a < 3; ++a)
  {
    // The request of block b in this phase: the plane beyond its upper a face, spanning its
    // current extent on the other axes. Empty when b ends at the whole extent.
    auto request = [&](int b)
    {
      Extent r = cur[static_cast<std::size_t>(b)];
      const int h = extents[static_cast<std::size_t>(b)][2 * a + 1];
      r[2 * a] = r[2 * a + 1] = h + 1;
      if (h >= whole[2 * a + 1] || empty[static_cast<std::size_t>(b)])
      {
        r[2 * a + 1] = r[2 * a] - 1; // empty
      }
      return r;
    };
    // Blocks that may supply part of a request region (their current box meets it).
    auto near = [&](const Extent& r)
    {
      std::vector<int> out;
      for (int c : blocks)
      {
        if (overlaps(cur[static_cast<std::size_t>(c)], r))
        {
          out.push_back(c);
        }
      }
      return out;
    };

    // What this rank receives: its own request, point by point, grouped by supplier.
    const Extent mine = request(rank);
    std::vector<int> fromPoint; // supplier of each point of `mine`, in k, j, i order
    std::vector<std::pair<int, std::size_t>> incoming; // supplier, number of points
    if (points(mine) > 0)
    {
      const std::vector<int> candidates = near(mine);
      for (int k = mine[4]; k <= mine[5]; ++k)
        for (int j = mine[2]; j <= mine[3]; ++j)
          for (int i = mine[0]; i <= mine[1]; ++i)
          {
            const int p[3] = { i, j, k };
            const int s = supplier(extents, cur, candidates, rank, a, p);
            if (s < 0)
            {
              std::ostringstream msg;
              msg << "no block holds point (" << i << ", " << j << ", " << k << ") needed by rank " << rank;
              throw std::runtime_error(msg.str());
            }
            fromPoint.push_back(s);
            auto it = std::find_if(incoming.begin(), incoming.end(),
              [&](const std::pair<int, std::size_t>& x) { return x.first == s; });
            if (it == incoming.end())
            {
              incoming.push_back({ s, 1 });
            }
            else
            {
              ++it->second;
            }
          }
    }
    // What this rank sends: the points of other blocks' requests it was chosen for.
    std::vector<std::pair<int, std::vector<unsigned char>>> outgoing;
    const Extent& have = cur[static_cast<std::size_t>(rank)];
    if (!empty[static_cast<std::size_t>(rank)])
    {
      for (int b : blocks)
      {
        if (b == rank)
        {
          continue;
        }
        const Extent r = request(b);
        if (points(r) == 0 || !overlaps(r, have))
        {
          continue;
        }
        const std::vector<int> candidates = near(r);
        std::vector<unsigned char> buf;
        for (int k = r[4]; k <= r[5]; ++k)
          for (int j = r[2]; j <= r[3]; ++j)
            for (int i = r[0]; i <= r[1]; ++i)
            {
              if (!inside(have, i, j, k))
              {
                continue;
              }
              const int p[3] = { i, j, k };
              if (supplier(extents, cur, candidates, b, a, p) != rank)
              {
                continue;
              }
              const std::size_t at = static_cast<std::size_t>(i - have[0]) +
                static_cast<std::size_t>(have[1] - have[0] + 1) *
                  (static_cast<std::size_t>(j - have[2]) +
                    static_cast<std::size_t>(have[3] - have[2] + 1) * static_cast<std::size_t>(k - have[4]));
              buf.insert(buf.end(), values.begin() + static_cast<long>(at * B),
                values.begin() + static_cast<long>((at + 1) * B));
            }
        if (!buf.empty())
        {
          outgoing.push_back({ b, std::move(buf) });
        }
      }
    }

    // Move: receives first, then sends, all non-blocking.
    std::vector<std::vector<unsigned char>> inbox(incoming.size());
    std::vector<MPI_Request> req;
    for (std::size_t n = 0; n < incoming.size(); ++n)
    {
      inbox[n].resize(incoming[n].second * B);
      MPI_Request r;
      check(MPI_Irecv(inbox[n].data(), static_cast<int>(inbox[n].size()), MPI_BYTE,
              incoming[n].first, TagBase + a, comm, &r),
        "MPI_Irecv");
      req.push_back(r);
    }
    for (auto& o : outgoing)
    {
      MPI_Request r;
      check(synchronousSends
          ? MPI_Issend(o.second.data(), static_cast<int>(o.second.size()), MPI_BYTE, o.first, TagBase + a, comm, &r)
          : MPI_Isend(o.second.data(), static_cast<int>(o.second.size()), MPI_BYTE, o.first, TagBase + a, comm, &r),
        "MPI_Isend");
      req.push_back(r);
      stats.messagesSent += 1;
      stats.bytesSent += o.second.size();
    }
    check(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");

    // Grow this block by the received plane.
    if (points(mine) > 0)
    {
      const Extent old = have;
      Extent grown = old;
      grown[2 * a + 1] += 1;
      const std::size_t nx = static_cast<std::size_t>(grown[1] - grown[0] + 1);
      const std::size_t ny = static_cast<std::size_t>(grown[3] - grown[2] + 1);
      const std::size_t onx = static_cast<std::size_t>(old[1] - old[0] + 1);
      const std::size_t ony = static_cast<std::size_t>(old[3] - old[2] + 1);
      std::vector<unsigned char> next(static_cast<std::size_t>(points(grown)) * B);
      for (int k = old[4]; k <= old[5]; ++k)
        for (int j = old[2]; j <= old[3]; ++j)
        {
          const std::size_t src = onx * (static_cast<std::size_t>(j - old[2]) + ony * static_cast<std::size_t>(k - old[4]));
          const std::size_t dst = nx * (static_cast<std::size_t>(j - grown[2]) + ny * static_cast<std::size_t>(k - grown[4]));
          std::memcpy(next.data() + dst * B, values.data() + src * B, onx * B);
        }
      std::vector<std::size_t> cursor(incoming.size(), 0);
      std::size_t n = 0;
      for (int k = mine[4]; k <= mine[5]; ++k)
        for (int j = mine[2]; j <= mine[3]; ++j)
          for (int i = mine[0]; i <= mine[1]; ++i)
          {
            const int s = fromPoint[n++];
            const std::size_t slot = static_cast<std::size_t>(std::find_if(incoming.begin(), incoming.end(),
              [&](const std::pair<int, std::size_t>& x) { return x.first == s; }) - incoming.begin());
            const std::size_t dst = static_cast<std::size_t>(i - grown[0]) +
              nx * (static_cast<std::size_t>(j - grown[2]) + ny * static_cast<std::size_t>(k - grown[4]));
            std::memcpy(next.data() + dst * B, inbox[slot].data() + cursor[slot] * B, B);
            ++cursor[slot];
          }
      values.swap(next);
    }
    // Every rank updates every block's current extent the same way.
    for (int b : blocks)
    {
      if (points(request(b)) > 0)
      {
        cur[static_cast<std::size_t>(b)][2 * a + 1] += 1;
      }
    }
  }
  extent = cur[static_cast<std::size_t>(rank)];
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}
}
