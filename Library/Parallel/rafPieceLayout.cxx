#include "rafPieceLayout.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace raf
{
namespace
{
int cellsAlong(const Extent& e, int a)
{
  return e[static_cast<std::size_t>(2 * a + 1)] - e[static_cast<std::size_t>(2 * a)];
}

int lo(const Extent& e, int a)
{
  return e[static_cast<std::size_t>(2 * a)];
}

int hi(const Extent& e, int a)
{
  return e[static_cast<std::size_t>(2 * a + 1)];
}

std::string pieceText(const Piece& p)
{
  return "rank " + std::to_string(p.rank) + " " + extentText(p.extent);
}
}

const char* layoutProblemName(LayoutProblem kind)
{
  switch (kind)
  {
    case LayoutProblem::Overlap:
      return "overlap";
    case LayoutProblem::Gap:
      return "gap";
    case LayoutProblem::GeometryMismatch:
      return "geometry mismatch";
    case LayoutProblem::WholeExtent:
      return "whole-extent disagreement";
    case LayoutProblem::NotABox:
      return "not a box";
  }
  return "layout";
}

std::string extentText(const Extent& e)
{
  std::ostringstream m;
  m << "[" << e[0] << ".." << e[1] << ", " << e[2] << ".." << e[3] << ", " << e[4] << ".." << e[5]
    << "]";
  return m.str();
}

void checkPieceGeometry(const std::vector<Extent>& wholes, const std::vector<Piece>& pieces,
  const std::vector<std::array<double, 6>>& geometry)
{
  for (std::size_t r = 1; r < wholes.size(); ++r)
  {
    if (wholes[r] != wholes[0])
    {
      std::ostringstream m;
      m << layoutProblemName(LayoutProblem::WholeExtent) << ": rank 0 gives the whole extent "
        << extentText(wholes[0]) << ", rank " << r << " gives " << extentText(wholes[r]);
      throw LayoutError(LayoutProblem::WholeExtent, m.str());
    }
  }
  for (std::size_t p = 1; p < pieces.size() && p < geometry.size(); ++p)
  {
    const auto& a = geometry[0];
    const auto& b = geometry[p];
    bool same = true;
    for (int i = 0; i < 3; ++i)
    {
      const double h = std::abs(a[static_cast<std::size_t>(3 + i)]);
      same = same && std::abs(a[static_cast<std::size_t>(i)] - b[static_cast<std::size_t>(i)]) <= 1e-6 * h &&
        std::abs(a[static_cast<std::size_t>(3 + i)] - b[static_cast<std::size_t>(3 + i)]) <= 1e-9 * h;
    }
    if (!same)
    {
      std::ostringstream m;
      m.precision(17);
      m << layoutProblemName(LayoutProblem::GeometryMismatch) << ": rank " << pieces[0].rank
        << " " << extentText(pieces[0].extent) << " has origin (" << a[0] << ", " << a[1]
        << ", " << a[2] << ") spacing (" << a[3] << ", " << a[4] << ", " << a[5] << "), rank "
        << pieces[p].rank << " " << extentText(pieces[p].extent) << " has origin (" << b[0]
        << ", " << b[1] << ", " << b[2] << ") spacing (" << b[3] << ", " << b[4] << ", " << b[5]
        << "): the pieces must be pieces of one grid (different origin or spacing)";
      throw LayoutError(LayoutProblem::GeometryMismatch, m.str());
    }
  }
}

double pointCount(const Extent& e)
{
  double n = 1.0;
  for (int a = 0; a < 3; ++a)
  {
    const int d = cellsAlong(e, a) + 1;
    if (d <= 0)
    {
      return 0.0;
    }
    n *= d;
  }
  return n;
}

double cellCount(const Extent& e)
{
  double n = 1.0;
  for (int a = 0; a < 3; ++a)
  {
    n *= std::max(0, cellsAlong(e, a));
  }
  return n;
}

bool contains(const Extent& outer, const Extent& inner)
{
  for (int a = 0; a < 3; ++a)
  {
    if (lo(inner, a) < lo(outer, a) || hi(inner, a) > hi(outer, a))
    {
      return false;
    }
  }
  return true;
}

Extent withoutUpperLayer(const Extent& owner, const Extent& whole)
{
  Extent e = owner;
  for (int a = 0; a < 3; ++a)
  {
    if (hi(e, a) < hi(whole, a))
    {
      e[static_cast<std::size_t>(2 * a + 1)] -= 1;
    }
  }
  return e;
}

namespace
{
PieceOwnership ownByCorner(const std::vector<Piece>& pieces, const Extent& whole, bool fillGaps)
{
  const Extent none{ { 0, -1, 0, -1, 0, -1 } };
  PieceOwnership out;
  out.owner.assign(pieces.size(), none);
  for (const Piece& p : pieces)
  {
    if (!contains(whole, p.extent))
    {
      throw LayoutError(LayoutProblem::WholeExtent,
        std::string(layoutProblemName(LayoutProblem::WholeExtent)) + ": the piece of " +
          pieceText(p) + " lies outside the whole extent " + extentText(whole));
    }
  }
  // The reach of a piece: its points, and (filling gaps) the layer beyond its upper faces that
  // a boundary exchange would bring.
  std::vector<Extent> reach(pieces.size());
  for (std::size_t b = 0; b < pieces.size(); ++b)
  {
    reach[b] = pieces[b].extent;
    for (int a = 0; a < 3 && fillGaps; ++a)
    {
      reach[b][static_cast<std::size_t>(2 * a + 1)] = std::min(hi(whole, a), hi(reach[b], a) + 1);
    }
  }
  // Every cell goes to the piece holding it whose lower corner is greatest (x, then y, then z;
  // on equal corners the one ending first): overlaps go to the upper piece, whose own points
  // start there. Cells no piece holds go the
  // same way to a piece reaching them. Decided on the coarse grid of all pieces' faces, where
  // each coarse cell is held by the same pieces throughout.
  std::vector<int> cuts[3];
  for (int a = 0; a < 3; ++a)
  {
    cuts[a] = { lo(whole, a), hi(whole, a) };
    for (std::size_t b = 0; b < pieces.size(); ++b)
    {
      for (int v : { lo(pieces[b].extent, a), hi(pieces[b].extent, a), hi(reach[b], a) })
      {
        if (v >= lo(whole, a) && v <= hi(whole, a))
        {
          cuts[a].push_back(v);
        }
      }
    }
    std::sort(cuts[a].begin(), cuts[a].end());
    cuts[a].erase(std::unique(cuts[a].begin(), cuts[a].end()), cuts[a].end());
  }
  auto holds = [](const Extent& e, const int c[6])
  {
    for (int a = 0; a < 3; ++a)
    {
      if (lo(e, a) > c[2 * a] || hi(e, a) < c[2 * a + 1])
      {
        return false;
      }
    }
    return true;
  };
  auto greater = [&](std::size_t x, std::size_t y)
  {
    for (int a = 0; a < 3; ++a)
    {
      if (lo(pieces[x].extent, a) != lo(pieces[y].extent, a))
      {
        return lo(pieces[x].extent, a) > lo(pieces[y].extent, a);
      }
    }
    // Same corner (pieces grown by ghost layers at the whole extent's faces): the one that ends
    // first, whose points those cells are more likely to be.
    for (int a = 0; a < 3; ++a)
    {
      if (hi(pieces[x].extent, a) != hi(pieces[y].extent, a))
      {
        return hi(pieces[x].extent, a) < hi(pieces[y].extent, a);
      }
    }
    return false;
  };
  std::vector<double> ownedCells(pieces.size(), 0.0);
  for (std::size_t k = 0; k + 1 < cuts[2].size(); ++k)
    for (std::size_t j = 0; j + 1 < cuts[1].size(); ++j)
      for (std::size_t i = 0; i + 1 < cuts[0].size(); ++i)
      {
        const int cell[6] = { cuts[0][i], cuts[0][i + 1], cuts[1][j], cuts[1][j + 1], cuts[2][k], cuts[2][k + 1] };
        long best = -1;
        bool tie = false;
        for (int pass = 0; pass < 2 && best < 0; ++pass)
        {
          for (std::size_t b = 0; b < pieces.size(); ++b)
          {
            if (!holds(pass == 0 ? pieces[b].extent : reach[b], cell))
            {
              continue;
            }
            if (best < 0 || greater(b, static_cast<std::size_t>(best)))
            {
              best = static_cast<long>(b);
              tie = false;
            }
            else if (!greater(static_cast<std::size_t>(best), b))
            {
              tie = true;
              if (pass == 0)
              {
                throw LayoutError(LayoutProblem::Overlap,
                  std::string(layoutProblemName(LayoutProblem::Overlap)) + ": the pieces of " +
                    pieceText(pieces[static_cast<std::size_t>(best)]) + " and " + pieceText(pieces[b]) +
                    " hold the same cells (the same piece passed twice?)");
              }
            }
          }
        }
        const Extent cellExtent{ { cell[0], cell[1], cell[2], cell[3], cell[4], cell[5] } };
        if (best >= 0 && !holds(pieces[static_cast<std::size_t>(best)].extent, cell))
        {
          // Reached, not held: the exchange can only bring points some piece holds.
          for (int c = 0; c < 8 && best >= 0; ++c)
          {
            const int corner[3] = { cell[(c & 1) ? 1 : 0], cell[(c & 2) ? 3 : 2], cell[(c & 4) ? 5 : 4] };
            bool held = false;
            for (std::size_t b = 0; b < pieces.size() && !held; ++b)
            {
              const Extent& e = pieces[b].extent;
              held = corner[0] >= e[0] && corner[0] <= e[1] && corner[1] >= e[2] && corner[1] <= e[3] &&
                corner[2] >= e[4] && corner[2] <= e[5];
            }
            if (!held)
            {
              best = -1;
            }
          }
        }
        if (best < 0 || tie)
        {
          if (!fillGaps)
          {
            continue;
          }
          std::ostringstream m;
          m << layoutProblemName(LayoutProblem::Gap) << ": the pieces leave gaps: no piece holds the cells "
            << extentText(cellExtent) << " of the whole extent " << extentText(whole)
            << " (nor reaches them with one exchanged layer); pieces:";
          std::size_t listed = 0;
          for (const Piece& p : pieces)
          {
            if (listed++ == 16)
            {
              m << " ...";
              break;
            }
            m << (listed > 1 ? "," : "") << " " << pieceText(p);
          }
          throw LayoutError(LayoutProblem::Gap, m.str());
        }
        Extent& o = out.owner[static_cast<std::size_t>(best)];
        if (o[0] > o[1])
        {
          o = cellExtent;
        }
        for (int a = 0; a < 3; ++a)
        {
          o[static_cast<std::size_t>(2 * a)] = std::min(lo(o, a), cell[2 * a]);
          o[static_cast<std::size_t>(2 * a + 1)] = std::max(hi(o, a), cell[2 * a + 1]);
        }
        ownedCells[static_cast<std::size_t>(best)] += cellCount(cellExtent);
      }
  for (std::size_t b = 0; b < pieces.size(); ++b)
  {
    const Extent& o = out.owner[b];
    if (o[0] > o[1])
    {
      continue;
    }
    if (cellCount(o) != ownedCells[b])
    {
      std::ostringstream m;
      m << layoutProblemName(LayoutProblem::Overlap) << ": the cells the piece of "
        << pieceText(pieces[b]) << " owns (within " << extentText(o)
        << ") do not form a box: its neighbours overlap it unevenly";
      throw LayoutError(LayoutProblem::Overlap, m.str());
    }
    if (!contains(pieces[b].extent, o))
    {
      out.needsExchange = true;
    }
  }
  return out;
}


/// Fallback for k-d decompositions whose pieces overlap unevenly: split the region recursively
/// at a lower face of some piece, giving the cells below it to the pieces that start below and
/// reach it, and those above to the pieces starting there or above (trying the possible cuts
/// until one works, within a budget); a region left to one piece is its owner box.
bool ownByKdSplit(const std::vector<Piece>& pieces, const std::vector<Extent>& reach,
  const Extent& region, const std::vector<std::size_t>& set, bool fillGaps, PieceOwnership& out,
  int& budget)
{
  if (--budget < 0)
  {
    return false;
  }
  auto clipLo = [&](std::size_t p, int a) { return std::max(lo(pieces[p].extent, a), lo(region, a)); };
  if (set.size() == 1)
  {
    const std::size_t p = set[0];
    if (!fillGaps || contains(reach[p], region))
    {
      out.owner[p] = region;
      return true;
    }
    return false;
  }
  if (set.empty())
  {
    return !fillGaps;
  }
  for (int a = 0; a < 3; ++a)
  {
    std::vector<int> cuts;
    for (std::size_t p : set)
    {
      if (clipLo(p, a) > lo(region, a))
      {
        cuts.push_back(clipLo(p, a));
      }
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    for (int c : cuts)
    {
      std::vector<std::size_t> below, above;
      bool ok = true;
      for (std::size_t p : set)
      {
        if (clipLo(p, a) < c)
        {
          below.push_back(p);
          ok = ok && hi(reach[p], a) >= c;
        }
        else
        {
          above.push_back(p);
        }
      }
      if (!ok || below.empty() || above.empty())
      {
        continue;
      }
      // The pieces starting at the cut must cover the region's cross-section there, and so
      // must the pieces below it: otherwise this cut cannot be the right one.
      double face = 1.0, starting = 0.0, ending = 0.0;
      for (int o = 0; o < 3; ++o)
      {
        face *= o == a ? 1.0 : std::max(0, cellsAlong(region, o));
      }
      for (std::size_t p : set)
      {
        double area = 1.0;
        for (int o = 0; o < 3; ++o)
        {
          if (o != a)
          {
            area *= std::max(0, std::min(hi(reach[p], o), hi(region, o)) - std::max(lo(pieces[p].extent, o), lo(region, o)));
          }
        }
        if (clipLo(p, a) == c)
        {
          starting += area;
        }
        else if (clipLo(p, a) < c)
        {
          ending += area;
        }
      }
      if (starting < face || ending < face)
      {
        continue;
      }
      Extent low = region, high = region;
      low[static_cast<std::size_t>(2 * a + 1)] = c;
      high[static_cast<std::size_t>(2 * a)] = c;
      if (ownByKdSplit(pieces, reach, low, below, fillGaps, out, budget) &&
        ownByKdSplit(pieces, reach, high, above, fillGaps, out, budget))
      {
        return true;
      }
    }
  }
  return false;
}
}

PieceOwnership ownPieces(const std::vector<Piece>& pieces, const Extent& whole, bool fillGaps)
{
  try
  {
    return ownByCorner(pieces, whole, fillGaps);
  }
  catch (const LayoutError& e)
  {
    if (e.kind() != LayoutProblem::Overlap || std::string(e.what()).find("do not form a box") == std::string::npos)
    {
      throw;
    }
    PieceOwnership out;
    out.owner.assign(pieces.size(), Extent{ { 0, -1, 0, -1, 0, -1 } });
    std::vector<Extent> reach(pieces.size());
    std::vector<std::size_t> all;
    for (std::size_t b = 0; b < pieces.size(); ++b)
    {
      reach[b] = pieces[b].extent;
      for (int a = 0; a < 3 && fillGaps; ++a)
      {
        reach[b][static_cast<std::size_t>(2 * a + 1)] = std::min(hi(whole, a), hi(reach[b], a) + 1);
      }
      if (cellCount(pieces[b].extent) > 0.0)
      {
        all.push_back(b);
      }
    }
    int budget = 100000;
    if (!ownByKdSplit(pieces, reach, whole, all, fillGaps, out, budget))
    {
      throw;
    }
    for (std::size_t b = 0; b < pieces.size(); ++b)
    {
      if (out.owner[b][0] <= out.owner[b][1] && !contains(pieces[b].extent, out.owner[b]))
      {
        out.needsExchange = true;
      }
    }
    return out;
  }
}

Extent rankOwnerExtent(int rank, const std::vector<Extent>& owners)
{
  Extent box{ { 0, -1, 0, -1, 0, -1 } };
  bool any = false;
  double cells = 0.0;
  for (const Extent& o : owners)
  {
    if (cellCount(o) <= 0.0)
    {
      continue;
    }
    cells += cellCount(o);
    if (!any)
    {
      box = o;
      any = true;
      continue;
    }
    for (int a = 0; a < 3; ++a)
    {
      box[static_cast<std::size_t>(2 * a)] = std::min(lo(box, a), lo(o, a));
      box[static_cast<std::size_t>(2 * a + 1)] = std::max(hi(box, a), hi(o, a));
    }
  }
  if (any && cellCount(box) != cells)
  {
    std::ostringstream m;
    m << layoutProblemName(LayoutProblem::NotABox) << ": the pieces of rank " << rank
      << " own cells that do not form one box (bounding box " << extentText(box) << ", pieces";
    for (const Extent& o : owners)
    {
      m << " " << extentText(o);
    }
    m << "); each rank's pieces must be adjacent";
    throw LayoutError(LayoutProblem::NotABox, m.str());
  }
  return box;
}
}
