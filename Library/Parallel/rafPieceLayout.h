// Which samples each piece of a decomposed grid owns, for any decomposition a simulation or a
// VTK pipeline hands over: pieces sharing their boundary points (ParaView's readers and
// sources), pieces with disjoint points (simulation blocks: the layer between them is
// exchanged), pieces overlapping by one or more cells (ghost layers, ParaView's legacy
// image-data Catalyst example), several pieces per rank, ranks without a piece.
//
// Rule (docs/conventions.md item 14): every piece owns the half-open box from its own lower
// faces up to the lower faces of the pieces that follow it along each axis, closed at the
// whole extent's upper faces. Overlaps are thereby given to the upper piece, so the owner boxes
// tile the whole box and each sample is taken exactly once: the result equals that of the
// whole field. Pure functions over extents: every rank computes the same plan.
#ifndef rafPieceLayout_h
#define rafPieceLayout_h

#include "rafMpiBoundaryExchange.h"

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace raf
{
/// What is wrong with a set of pieces. The message of a LayoutError starts with the kind's name
/// and names the ranks concerned and their extents.
enum class LayoutProblem
{
  Overlap,          ///< two pieces claim the same cells (e.g. the same block passed twice)
  Gap,              ///< cells of the whole extent that no piece covers
  GeometryMismatch, ///< pieces with different origin or spacing (not one grid)
  WholeExtent,      ///< ranks disagree on the whole extent, or a piece lies outside it
  NotABox           ///< the pieces of one rank do not form a box (cannot be one IAF)
};

class LayoutError : public std::runtime_error
{
public:
  LayoutError(LayoutProblem kind, const std::string& message)
    : std::runtime_error(message)
    , Kind(kind)
  {
  }
  LayoutProblem kind() const { return this->Kind; }

private:
  LayoutProblem Kind;
};

/// "overlap", "gap", "geometry mismatch", "whole-extent disagreement", "not a box".
const char* layoutProblemName(LayoutProblem kind);

/// One non-empty piece: the rank holding it and the point extent its values cover.
struct Piece
{
  int rank = 0;
  Extent extent{ { 0, -1, 0, -1, 0, -1 } };
};

/// "[x0..x1, y0..y1, z0..z1]".
std::string extentText(const Extent& e);

struct PieceOwnership
{
  /// Per piece (same order as the input): the closed point extent whose half-open box
  /// (closed on the whole extent's upper faces) the piece owns.
  std::vector<Extent> owner;
  /// Some piece owns cells up to a point it does not hold (disjoint simulation blocks): the
  /// layer beyond its upper faces must be exchanged first.
  bool needsExchange = false;
};

/// That every rank gives the same whole extent (`wholes`, index = rank; LayoutError
/// WholeExtent naming the first rank that differs from rank 0) and that every piece has the
/// origin and spacing of the first (`geometry`: origin x y z, spacing x y z per piece, in the
/// order of `pieces`; LayoutError GeometryMismatch naming both pieces). Origins agree within
/// 1e-6 and spacings within 1e-9 of a spacing.
void checkPieceGeometry(const std::vector<Extent>& wholes, const std::vector<Piece>& pieces,
  const std::vector<std::array<double, 6>>& geometry);

/// The owner extents of `pieces` (all non-empty pieces of all ranks). With `fillGaps` (the
/// default), a piece followed along an axis by a piece starting one point beyond it owns the
/// cells up to that point (boundary exchange); any cell left uncovered, or covered twice, is a
/// LayoutError. Without it (boundary exchange off), pieces own their own cells only (trimmed at
/// overlaps) and gaps are left unsampled.
PieceOwnership ownPieces(const std::vector<Piece>& pieces, const Extent& whole, bool fillGaps = true);

/// The box one rank owns: the union of the owner extents of its pieces, which must be a box
/// (LayoutError NotABox otherwise). `ownerOfRank` lists the owner extents of that rank's
/// pieces; an empty list gives an empty extent.
Extent rankOwnerExtent(int rank, const std::vector<Extent>& ownerOfRank);

/// The owner extent without the point layer beyond its upper faces (except at the whole
/// extent's end): the points it must hold before a boundary exchange, which restores them.
Extent withoutUpperLayer(const Extent& owner, const Extent& whole);

/// Number of points (0 for an empty extent) and of cells.
double pointCount(const Extent& e);
double cellCount(const Extent& e);
bool contains(const Extent& outer, const Extent& inner);
}

#endif
