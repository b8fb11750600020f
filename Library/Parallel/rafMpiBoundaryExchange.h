// The paper's boundary voxel exchange. Simulation blocks usually own disjoint grid points, so
// the cells between two blocks have corners on both. Before sampling, each block receives the
// one layer of points beyond its upper faces (x, then y, then z), and then owns the cells up to
// its neighbours' first points. Three phases, each extending the block along one axis by the
// plane its neighbours send; in phase y the plane already holds the x ghosts, in phase z the x
// and y ghosts, so edge and corner points travel through face neighbours (on a regular grid of
// blocks: 3 messages received per block instead of 7, the "diagonal elimination").
//
// Preconditions: the blocks' point extents tile the whole extent without overlap (each grid
// point in exactly one block); every rank passes the same `extents` (all blocks, by rank).
#ifndef rafMpiBoundaryExchange_h
#define rafMpiBoundaryExchange_h

#include <mpi.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace raf
{
using Extent = std::array<int, 6>; ///< inclusive point extent x0 x1 y0 y1 z0 z1

/// How pieces relate. Shared: neighbours share their boundary points (ParaView pieces; nothing
/// to exchange). Disjoint: the extents tile the whole extent exactly (exchange needed when
/// more than one block is non-empty). Invalid: neither (gaps or overlaps): the reason is given.
enum class PieceLayout
{
  Single,
  Shared,
  Disjoint,
  Invalid
};
PieceLayout classifyPieces(const std::vector<Extent>& extents, const std::vector<bool>& empty,
  const Extent& whole, std::string* reason = nullptr);

struct ExchangeStats
{
  std::uint64_t messagesSent = 0;
  std::uint64_t bytesSent = 0;
  double seconds = 0.0;
};

/// Collective. `values` holds this rank's points (x fastest, `bytesPerValue` each) over
/// extents[rank]; on return it holds the extended block and `extent` its extent (upper bounds
/// grown by one on every axis where the block is not at the whole extent's end).
ExchangeStats exchangeBoundaries(MPI_Comm comm, const std::vector<Extent>& extents,
  const std::vector<bool>& empty, const Extent& whole, int bytesPerValue,
  std::vector<unsigned char>& values, Extent& extent, bool synchronousSends = false);

/// The extent a block has after the exchange (what exchangeBoundaries returns for it).
Extent extendedExtent(const Extent& e, const Extent& whole);
}

#endif
