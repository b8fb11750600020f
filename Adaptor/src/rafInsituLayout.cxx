#include "rafInsituLayout.h"

#include "rafInsituInternal.h"

#include "rafPieceLayout.h"

#include <cstring>
#include <functional>
#include <sstream>

namespace raf
{
namespace insitu
{
namespace
{
/// A rank's record: state (0 data, 1 empty, 2 failed), extent[6], whole[6], origin[3],
/// spacing[3], type, components, the array name's hash, and whether its ghosts can be read.
constexpr int RecordSize = 23;
constexpr int State = 0, ExtentAt = 1, WholeAt = 7, OriginAt = 13, SpacingAt = 16, TypeAt = 19,
              ComponentsAt = 20, NameAt = 21, GhostsAt = 22;
}

StepLayout StepLayout::gather(MPI_Comm comm, int size, const PreparedBlock& p, bool failed)
{
  std::vector<double> mine(RecordSize, 0.0);
  mine[State] = failed ? 2.0 : (p.empty ? 1.0 : 0.0);
  for (int i = 0; i < 6; ++i)
  {
    mine[static_cast<std::size_t>(ExtentAt + i)] = p.extent[static_cast<std::size_t>(i)];
    mine[static_cast<std::size_t>(WholeAt + i)] = p.whole[static_cast<std::size_t>(i)];
  }
  for (int a = 0; a < 3; ++a)
  {
    mine[static_cast<std::size_t>(OriginAt + a)] = p.origin[a];
    mine[static_cast<std::size_t>(SpacingAt + a)] = p.spacing[a];
  }
  mine[TypeAt] = p.type;
  mine[ComponentsAt] = p.components;
  mine[NameAt] = static_cast<double>(std::hash<std::string>()(p.arrayName) % 1000000007ULL);
  mine[GhostsAt] = p.ghostsUsable ? 1.0 : 0.0;
  StepLayout l;
  l.Size = size;
  if (size > 1)
  {
    l.Records.resize(static_cast<std::size_t>(RecordSize) * size);
    MPI_Allgather(mine.data(), RecordSize, MPI_DOUBLE, l.Records.data(), RecordSize, MPI_DOUBLE, comm);
  }
  else
  {
    l.Records = mine;
  }
  return l;
}

void StepLayout::check(const PreparedBlock& mine) const
{
  auto rec = [&](int r) { return this->Records.data() + static_cast<std::size_t>(r) * RecordSize; };
  auto extentAt = [&](int r, int at)
  {
    Extent e;
    for (int k = 0; k < 6; ++k)
    {
      e[static_cast<std::size_t>(k)] = static_cast<int>(rec(r)[at + k]);
    }
    return e;
  };
  std::vector<Extent> wholes;
  std::vector<Piece> pieces;
  std::vector<std::array<double, 6>> geometry;
  for (int r = 0; r < this->Size; ++r)
  {
    wholes.push_back(extentAt(r, WholeAt));
    if (rec(r)[State] == 0.0)
    {
      Piece p;
      p.rank = r;
      p.extent = extentAt(r, ExtentAt);
      pieces.push_back(p);
      std::array<double, 6> g;
      std::copy(rec(r) + OriginAt, rec(r) + OriginAt + 6, g.begin());
      geometry.push_back(g);
    }
  }
  auto code = [](LayoutProblem k)
  {
    return k == LayoutProblem::GeometryMismatch ? RAF_INSITU_ERROR_GEOMETRY
      : k == LayoutProblem::WholeExtent         ? RAF_INSITU_ERROR_EXTENT
                                                : RAF_INSITU_ERROR_OVERLAP;
  };
  try
  {
    checkPieceGeometry(wholes, pieces, geometry);
  }
  catch (const LayoutError& e)
  {
    fail(code(e.kind()), e.what());
  }
  if (pieces.empty())
  {
    fail(RAF_INSITU_ERROR_EXTENT, "no rank holds any part of the volume (every extent is empty)");
  }
  const double* s = rec(pieces[0].rank);
  for (const Piece& p : pieces)
  {
    const double* a = rec(p.rank);
    if (a[TypeAt] != s[TypeAt] || a[ComponentsAt] != s[ComponentsAt] || a[NameAt] != s[NameAt])
    {
      std::ostringstream m;
      m << "ranks " << pieces[0].rank << " and " << p.rank << " give the array in different forms ("
        << insituTypeName(static_cast<int>(s[TypeAt])) << " x " << s[ComponentsAt] << " vs "
        << insituTypeName(static_cast<int>(a[TypeAt])) << " x " << a[ComponentsAt]
        << " components, or another name): every rank must pass the same array";
      fail(RAF_INSITU_ERROR_ARRAY, m.str());
    }
  }
  // Layout: any decomposition whose pieces tile the whole extent, shared boundary points,
  // disjoint points (the boundary exchange fills the cells between them) or overlaps by cells
  // (owned by the half-open owner-box rule); the same diagnosis as the distributed core.
  try
  {
    ownPieces(pieces, mine.whole, true);
  }
  catch (const LayoutError& e)
  {
    fail(code(e.kind()), e.what());
  }
}

bool StepLayout::anyFailed() const
{
  for (int r = 0; r < this->Size; ++r)
  {
    if (this->Records[static_cast<std::size_t>(r) * RecordSize + State] == 2.0)
    {
      return true;
    }
  }
  return false;
}

bool StepLayout::allGhostsUsable() const
{
  bool any = false;
  for (int r = 0; r < this->Size; ++r)
  {
    const double* a = this->Records.data() + static_cast<std::size_t>(r) * RecordSize;
    if (a[State] == 0.0)
    {
      if (a[GhostsAt] == 0.0)
      {
        return false;
      }
      any = true;
    }
  }
  return any;
}

void StepLayout::complete(MPI_Comm comm, int rank, PreparedBlock& p) const
{
  // Ghosts are read in place only when every rank with data can: the blocks then all share a
  // layer with their upper neighbours; otherwise every rank passes its own points (exchange).
  p.readGhosts = p.ghostsUsable && this->allGhostsUsable();
  if (!p.readGhosts)
  {
    ownValues(p);
  }
  int source = -1;
  bool anyEmpty = false;
  for (int r = 0; r < this->Size; ++r)
  {
    const double* a = this->Records.data() + static_cast<std::size_t>(r) * RecordSize;
    anyEmpty = anyEmpty || a[State] != 0.0;
    if (a[State] == 0.0 && source < 0)
    {
      source = r;
      for (int k = 0; k < 3; ++k)
      {
        p.origin[k] = a[OriginAt + k];
        p.spacing[k] = a[SpacingAt + k];
      }
      if (p.empty)
      {
        p.type = static_cast<int>(a[TypeAt]);
        p.components = static_cast<int>(a[ComponentsAt]);
      }
    }
  }
  if (anyEmpty && this->Size > 1 && source >= 0)
  {
    char name[256] = { 0 };
    if (rank == source)
    {
      std::strncpy(name, p.arrayName.c_str(), sizeof(name) - 1);
    }
    MPI_Bcast(name, sizeof(name), MPI_CHAR, source, comm);
    if (p.empty)
    {
      p.arrayName = name;
    }
  }
}
}
}
