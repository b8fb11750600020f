// The global checks of a step: every rank's block geometry to every rank, then the same
// verdict everywhere (the whole extent, one grid, the same array, a decomposition whose pieces
// tile the volume: raf::checkPieceGeometry and raf::ownPieces, as the distributed core and the
// VTK filter check them), and the agreed geometry for ranks without data.
#ifndef rafInsituLayout_h
#define rafInsituLayout_h

#include "rafInsituBlock.h"

#include <mpi.h>

#include <vector>

namespace raf
{
namespace insitu
{
/// Every rank's block as every rank sees it (gathered once per step).
class StepLayout
{
public:
  /// Collective: every rank's record of `mine` (`failed`: its local checks failed).
  static StepLayout gather(MPI_Comm comm, int size, const PreparedBlock& mine, bool failed);

  /// Throws Error (RAF_INSITU_ERROR_EXTENT, _GEOMETRY, _ARRAY or _OVERLAP) when the blocks are
  /// not the pieces of one grid holding one array, tiling the whole extent.
  void check(const PreparedBlock& mine) const;

  /// The grid's origin and spacing (from the first rank with data) for `p`, and for a rank
  /// without data the array's name, type and components (a Catalyst channel names it).
  /// Collective when some rank has no data. Also decides `p.readGhosts` (every rank with data
  /// can read its ghosts) and otherwise makes `p.values`.
  void complete(MPI_Comm comm, int rank, PreparedBlock& p) const;

  /// Some rank's local checks failed (its `failed` was true).
  bool anyFailed() const;

  /// Every rank with data has a block whose ghosts can be read in place (PreparedBlock::ghostsUsable).
  bool allGhostsUsable() const;

  bool operator==(const StepLayout& o) const { return this->Records == o.Records; }
  bool operator!=(const StepLayout& o) const { return !(*this == o); }

private:
  int Size = 0;
  std::vector<double> Records;
};
}
}

#endif
