// Min-max grid of macro-cells for empty-space skipping: for every block of Size^3 grid cells, the
// smallest and largest value of its points. Trilinear interpolation inside a cell is a convex
// combination of the cell's corners, so every sample taken in a macro-cell lies in its [min, max];
// where the classification table says alpha = 0 on that whole range, the marcher skips the
// macro-cell's samples, which is exact (they add nothing to F, T, D or Tau).
//
// The grid is built lazily, one row of macro-cells (fixed y and z) at a time, by whichever render
// thread first needs it; a row that another thread is still building is simply not skipped, so no
// thread ever waits and the result does not depend on the timing.
#ifndef rafMinMaxGrid_h
#define rafMinMaxGrid_h

#include "rafGrid.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

namespace raf
{
enum class ScalarType;

class MinMaxGrid
{
public:
  static constexpr int Shift = 3; ///< macro-cells of 8^3 cells
  static constexpr int Size = 1 << Shift;

  MinMaxGrid(ScalarType type, const void* values, const GridGeometry& grid);

  /// Value range of the macro-cell holding grid cell (i, j, k) (cell indices, i in 0..dim-2),
  /// or false when its row is not built yet and could not be built now. NaN values are left out
  /// (they only produce NaN samples, which contribute nothing); infinities are kept.
  bool range(int i, int j, int k, double& lo, double& hi) const
  {
    const int mi = i >> Shift, mj = j >> Shift, mk = k >> Shift;
    const std::size_t row = static_cast<std::size_t>(mj) + static_cast<std::size_t>(this->M[1]) * mk;
    if (this->State[row].load(std::memory_order_acquire) != Built && !this->buildRow(mj, mk))
    {
      return false;
    }
    const std::size_t c = static_cast<std::size_t>(mi) + static_cast<std::size_t>(this->M[0]) * row;
    lo = this->Lo[c];
    hi = this->Hi[c];
    return true;
  }

private:
  enum : std::uint8_t
  {
    Unbuilt = 0,
    Building = 1,
    Built = 2
  };
  bool buildRow(int mj, int mk) const;
  template <typename T>
  void fillRow(const T* data, int mj, int mk) const;

  ScalarType Type;
  const void* Values;
  int Dims[3];
  int M[3];
  mutable std::vector<double> Lo, Hi;
  std::unique_ptr<std::atomic<std::uint8_t>[]> State;
};
}

#endif
