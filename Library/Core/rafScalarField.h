// The scalar a RAF bins, taken from an array as a simulation or a VTK pipeline holds it: one
// component or the magnitude of a multi-component array, over a block's own points when the
// array also holds ghost layers. One table of the names of the core's scalar types (as the
// store's metadata spells them; their sizes are raf::scalarSize), shared by the VTK filter and the in-situ adaptor.
#ifndef rafScalarField_h
#define rafScalarField_h

#include "rafRenderer.h"

#include <cstdint>
#include <vector>

namespace raf
{
/// "int8" ... "float64" (numpy's names, as in an entry's source.dtype).
const char* scalarTypeName(ScalarType t);

/// Value `i` of an array of type `t`, as a double.
double scalarValue(ScalarType t, const void* data, std::int64_t i);

/// An interleaved array (x fastest, `components` values per point) over its memory box
/// `memory` (points per axis), of which the block's points are the box of `dims` points that
/// starts at `offset` (the lower ghost layers).
struct ArrayView
{
  ScalarType type = ScalarType::Float32;
  const void* data = nullptr;
  int components = 1;
  std::int64_t memory[3] = { 0, 0, 0 };
  std::int64_t offset[3] = { 0, 0, 0 };
  std::int64_t dims[3] = { 0, 0, 0 };
};

/// The binned scalar, contiguous over the block's points, x fastest.
struct ScalarField
{
  ScalarType type = ScalarType::Float32;
  const void* values = nullptr;
};

/// The scalar of `a`: component `component`, or the magnitude (component -1: the square root
/// of the sum of the squared components, in double precision). The array's own memory when it
/// has one component and no ghosts (zero copy); its values without the ghosts, in its own
/// type, when it has one component; float64 otherwise. Copies go to `storage`, which must
/// outlive the result. Precondition: -1 <= component < a.components.
ScalarField extractScalar(const ArrayView& a, int component, std::vector<unsigned char>& storage);
}

#endif
