// A rank's block of one step as the adaptor works with it: the simulation's raf_insitu_block,
// checked on its own (geometry, extents, arrays), the selected array in one memory layout
// (x fastest), and the scalar the RAF bins, contiguous, for the core. Global checks (every
// rank's blocks together) are in rafInsituLayout.h.
#ifndef rafInsituBlock_h
#define rafInsituBlock_h

#include "raf_insitu.h"

#include "rafMpiBoundaryExchange.h" // raf::Extent
#include "rafRenderer.h"            // raf::ScalarType
#include "rafScalarField.h"        // raf::ArrayView

#include <string>
#include <vector>

namespace raf
{
namespace insitu
{
struct Config;

/// This rank's part of a step, checked: the selected array, and (unless the rank is empty) its
/// scalar over the block's own extent, contiguous (`values`, zero-copy when the layout allows).
struct PreparedBlock
{
  const raf_insitu_block* block = nullptr;
  bool empty = true;
  int arrayIndex = -1;
  std::string arrayName;
  int components = 1;
  int type = 0;                  ///< raf_insitu_type of the array
  Extent extent{ { 0, -1, 0, -1, 0, -1 } };
  Extent whole{ { 0, -1, 0, -1, 0, -1 } };
  double origin[3] = { 0, 0, 0 }, spacing[3] = { 1, 1, 1 };
  /// The selected array, x fastest over its memory box grown by `ghosts`: the simulation's
  /// memory, or (a z-fastest block) `reordered`, the array without its ghosts, x fastest.
  const void* arrayData = nullptr;
  int ghosts[6] = { 0, 0, 0, 0, 0, 0 };
  std::vector<unsigned char> reordered;
  /// True when `arrayData` is exactly the extent (no ghosts): zero-copy for VTK.
  bool contiguous = false;
  /// The binned scalar (component or magnitude), contiguous over `extent`, for the core; null
  /// while `ghostsUsable` until ownValues() is called (then the in-place read is not taken).
  ScalarType scalarType = ScalarType::Float32;
  const void* values = nullptr;
  std::vector<unsigned char> copy; ///< storage when `values` is not the simulation's memory
  /// The block says its ghosts are current (ghosts_current), is x fastest (with one component,
  /// for the native path), and has a ghost layer on every face that has a neighbour: the path
  /// can read the memory box in place (`arrayData`, ghosts included) and needs no boundary
  /// exchange, when every rank's block can (rafInsituLayout.h decides).
  bool ghostsUsable = false;
  /// Decided for the step: read the memory box with its ghosts (the native path in place; the
  /// Catalyst path hands it over with its ghost cells marked in vtkGhostType).
  bool readGhosts = false;
  /// The path reads `values` (native): ownValues() makes them. The Catalyst path reads
  /// `arrayData` and never needs the copy.
  bool coreValues = false;
  ArrayView view;         ///< the selected array as given, for ownValues()
  int scalarComponent = 0; ///< the configuration's component (-1: magnitude)
};

/// `p.values`: the scalar over the block's own extent (a copy without the ghosts unless the
/// array is one contiguous component), when prepareBlock left it to be decided.
void ownValues(PreparedBlock& p);

/// The memory box of `p` (its extent grown by its ghost layers, which may reach beyond the whole
/// extent) and the extent it stands for when its ghosts are read: its own extent grown by one
/// layer on every upper face that has a neighbour, so that neighbouring blocks share a layer of
/// points (no exchange needed). Inline: the Catalyst module (dlopen'ed) uses them too.
inline Extent memoryBox(const PreparedBlock& p)
{
  Extent m = p.extent;
  for (int i = 0; i < 6; ++i)
  {
    m[static_cast<std::size_t>(i)] += (i % 2 ? 1 : -1) * p.ghosts[i];
  }
  return m;
}

inline Extent extentWithUpperGhosts(const PreparedBlock& p)
{
  Extent x = p.extent;
  for (int k = 0; k < 3; ++k)
  {
    const std::size_t hi = static_cast<std::size_t>(2 * k + 1);
    if (x[hi] < p.whole[hi])
    {
      x[hi] += 1;
    }
  }
  return x;
}

/// raf_insitu_type (RAF_INSITU_INT8 .. RAF_INSITU_FLOAT64) -> the core's scalar type.
ScalarType coreType(int insituType);

/// "int8" .. "float64" for a raf_insitu_type, "?" for anything else.
const char* insituTypeName(int insituType);

/// Local checks of this rank's block and the scalar the RAF bins, as the core reads it. Throws
/// Error with the RAF_INSITU_* code of the first problem.
void prepareBlock(const Config& c, const raf_insitu_block* block, PreparedBlock& p);

/// "[x0..x1, y0..y1, z0..z1]" of a C extent.
std::string extentText(const int* e);
}
}

#endif
