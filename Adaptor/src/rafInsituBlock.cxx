// Local checks of a rank's block and the scalar the RAF bins (rafInsituBlock.h).
#include "rafInsituBlock.h"

#include "rafInsituInternal.h"

#include "rafScalarField.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace raf
{
namespace insitu
{
std::string extentText(const int* e)
{
  std::ostringstream s;
  s << "[" << e[0] << ".." << e[1] << ", " << e[2] << ".." << e[3] << ", " << e[4] << ".." << e[5]
    << "]";
  return s.str();
}

ScalarType coreType(int t)
{
  switch (t)
  {
    case RAF_INSITU_INT8:
      return ScalarType::Int8;
    case RAF_INSITU_UINT8:
      return ScalarType::UInt8;
    case RAF_INSITU_INT16:
      return ScalarType::Int16;
    case RAF_INSITU_UINT16:
      return ScalarType::UInt16;
    case RAF_INSITU_INT32:
      return ScalarType::Int32;
    case RAF_INSITU_UINT32:
      return ScalarType::UInt32;
    case RAF_INSITU_INT64:
      return ScalarType::Int64;
    case RAF_INSITU_UINT64:
      return ScalarType::UInt64;
    case RAF_INSITU_FLOAT64:
      return ScalarType::Float64;
    default:
      return ScalarType::Float32;
  }
}

const char* insituTypeName(int t)
{
  return t >= RAF_INSITU_INT8 && t <= RAF_INSITU_FLOAT64 ? scalarTypeName(coreType(t)) : "?";
}

namespace
{
/// A z-fastest array (all its components) without its ghosts, reordered x fastest into
/// `p.reordered`: the rest of the adaptor, both paths, then reads one layout. Reads run along z
/// (the source's contiguous direction) within tiles of x so that the writes stay in cache.
void reorderZFastest(const raf_insitu_block* block, const raf_insitu_array& a,
  const std::int64_t memDims[3], std::size_t tuple, PreparedBlock& p)
{
  const int* e = block->extent;
  const int* g = block->ghost_layers;
  const std::int64_t nx = e[1] - e[0] + 1, ny = e[3] - e[2] + 1, nz = e[5] - e[4] + 1;
  const std::int64_t my = memDims[1], mz = memDims[2];
  p.reordered.resize(static_cast<std::size_t>(nx * ny * nz) * tuple);
  const auto* src = static_cast<const unsigned char*>(a.data);
  unsigned char* dst = p.reordered.data();
  constexpr std::int64_t Tile = 16;
  for (std::int64_t i0 = 0; i0 < nx; i0 += Tile)
  {
    const std::int64_t i1 = std::min(nx, i0 + Tile);
    for (std::int64_t j = 0; j < ny; ++j)
    {
      for (std::int64_t i = i0; i < i1; ++i)
      {
        const unsigned char* from = src + ((g[4]) + mz * ((j + g[2]) + my * (i + g[0]))) *
            static_cast<std::int64_t>(tuple);
        unsigned char* to = dst + (i + nx * j) * static_cast<std::int64_t>(tuple);
        const std::int64_t zstride = nx * ny * static_cast<std::int64_t>(tuple);
        for (std::int64_t k = 0; k < nz; ++k)
        {
          std::memcpy(to + k * zstride, from + k * static_cast<std::int64_t>(tuple), tuple);
        }
      }
    }
  }
  p.arrayData = p.reordered.data();
  for (int i = 0; i < 6; ++i)
  {
    p.ghosts[i] = 0;
  }
}

/// Local checks of this rank's block and the scalar the RAF bins, as the core reads it.
}

void prepareBlock(const Config& c, const raf_insitu_block* block, PreparedBlock& p)
{
  p = PreparedBlock();
  p.block = block;
  if (!block)
  {
    fail(RAF_INSITU_ERROR_NULL, "the block is a null pointer");
  }
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(block->origin[a]) || !std::isfinite(block->spacing[a]))
    {
      fail(RAF_INSITU_ERROR_GEOMETRY, "origin and spacing must be finite numbers");
    }
    if (!(block->spacing[a] > 0.0))
    {
      std::ostringstream m;
      m << "spacing[" << a << "] is " << block->spacing[a] << "; every spacing must be > 0";
      fail(RAF_INSITU_ERROR_GEOMETRY, m.str());
    }
  }
  const int* w = block->whole_extent;
  for (int a = 0; a < 3; ++a)
  {
    if (w[2 * a + 1] - w[2 * a] < 1)
    {
      fail(RAF_INSITU_ERROR_EXTENT, "whole extent " + extentText(w) +
          " needs at least 2 points on every axis (a 3D volume)");
    }
  }
  const int* e = block->extent;
  bool empty = false;
  for (int a = 0; a < 3; ++a)
  {
    empty = empty || e[2 * a + 1] < e[2 * a];
  }
  for (int i = 0; i < 6; ++i)
  {
    p.whole[static_cast<std::size_t>(i)] = w[i];
    p.extent[static_cast<std::size_t>(i)] = e[i];
    if (block->ghost_layers[i] < 0)
    {
      fail(RAF_INSITU_ERROR_EXTENT, "ghost_layers must be >= 0, got " +
          std::to_string(block->ghost_layers[i]) + " at position " + std::to_string(i));
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    p.origin[a] = block->origin[a];
    p.spacing[a] = block->spacing[a];
  }
  if (!empty)
  {
    for (int a = 0; a < 3; ++a)
    {
      if (e[2 * a] < w[2 * a] || e[2 * a + 1] > w[2 * a + 1])
      {
        static const char axes[] = "xyz";
        fail(RAF_INSITU_ERROR_EXTENT, "extent " + extentText(e) + " lies outside the whole extent " +
            extentText(w) + " on axis " + axes[a]);
      }
    }
  }
  if (block->num_arrays < 0)
  {
    fail(RAF_INSITU_ERROR_ARRAY, "num_arrays is " + std::to_string(block->num_arrays));
  }
  if (block->num_arrays > 0 && !block->arrays)
  {
    fail(RAF_INSITU_ERROR_NULL, "num_arrays is " + std::to_string(block->num_arrays) +
        " but arrays is a null pointer");
  }
  if (block->memory_layout != RAF_INSITU_X_FASTEST && block->memory_layout != RAF_INSITU_Z_FASTEST)
  {
    fail(RAF_INSITU_ERROR_ARRAY, "memory_layout is " + std::to_string(block->memory_layout) +
        "; use RAF_INSITU_X_FASTEST (0) or RAF_INSITU_Z_FASTEST (1)");
  }
  std::int64_t memory = 1;
  std::int64_t memDims[3] = { 0, 0, 0 };
  for (int a = 0; a < 3; ++a)
  {
    memDims[a] = empty ? 0
                       : static_cast<std::int64_t>(e[2 * a + 1]) - e[2 * a] + 1 +
        block->ghost_layers[2 * a] + block->ghost_layers[2 * a + 1];
    memory *= memDims[a];
  }
  std::string names;
  for (int i = 0; i < block->num_arrays; ++i)
  {
    const raf_insitu_array& a = block->arrays[i];
    const std::string label = "array " + std::to_string(i);
    if (!a.name)
    {
      fail(RAF_INSITU_ERROR_NULL, label + " has a null name");
    }
    const std::string name = a.name;
    for (int j = 0; j < i; ++j)
    {
      if (block->arrays[j].name && name == block->arrays[j].name)
      {
        fail(RAF_INSITU_ERROR_ARRAY, "two arrays are named '" + name + "'");
      }
    }
    names += (names.empty() ? "" : ", ") + name;
    if (a.type < RAF_INSITU_INT8 || a.type > RAF_INSITU_FLOAT64)
    {
      fail(RAF_INSITU_ERROR_TYPE, "array '" + name + "' has unknown type " +
          std::to_string(a.type) + " (use RAF_INSITU_INT8 = 1 .. RAF_INSITU_FLOAT64 = 10)");
    }
    if (a.components < 1)
    {
      fail(RAF_INSITU_ERROR_ARRAY, "array '" + name + "' has " + std::to_string(a.components) +
          " components; it needs at least 1");
    }
    if (!empty && a.num_tuples != memory)
    {
      std::ostringstream m;
      m << "array '" << name << "' holds " << a.num_tuples << " tuples, but the block's memory box "
        << "(extent " << extentText(e) << " grown by ghost layers " << block->ghost_layers[0]
        << " " << block->ghost_layers[1] << " " << block->ghost_layers[2] << " "
        << block->ghost_layers[3] << " " << block->ghost_layers[4] << " "
        << block->ghost_layers[5] << ") has " << memory << " points";
      fail(RAF_INSITU_ERROR_ARRAY, m.str());
    }
    if (!empty && !a.data && memory > 0)
    {
      fail(RAF_INSITU_ERROR_NULL, "array '" + name + "' has a null data pointer");
    }
  }
  if (empty)
  {
    p.empty = true;
    // An empty rank may still name the array (its type tells the others nothing: they decide).
    for (int i = 0; i < block->num_arrays; ++i)
    {
      if (c.array.empty() ? i == 0 : c.array == block->arrays[i].name)
      {
        p.arrayIndex = i;
        p.arrayName = block->arrays[i].name;
        p.components = block->arrays[i].components;
        p.type = block->arrays[i].type;
      }
    }
    return;
  }
  if (block->num_arrays == 0)
  {
    fail(RAF_INSITU_ERROR_ARRAY, "the block holds points but no arrays");
  }
  for (int i = 0; i < block->num_arrays && p.arrayIndex < 0; ++i)
  {
    if (c.array.empty() || c.array == block->arrays[i].name)
    {
      p.arrayIndex = i;
    }
  }
  if (p.arrayIndex < 0)
  {
    fail(RAF_INSITU_ERROR_ARRAY,
      "the block has no array '" + c.array + "' (arrays: " + names + ")");
  }
  const raf_insitu_array& a = block->arrays[p.arrayIndex];
  p.arrayName = a.name;
  p.components = a.components;
  p.type = a.type;
  p.empty = false;
  if (c.component >= a.components)
  {
    fail(RAF_INSITU_ERROR_ARRAY, "'component' " + std::to_string(c.component) + ": array '" +
        p.arrayName + "' has " + std::to_string(a.components) + " component(s)");
  }
  const int B = scalarSize(coreType(a.type));
  p.arrayData = a.data;
  for (int i = 0; i < 6; ++i)
  {
    p.ghosts[i] = block->ghost_layers[i];
  }
  if (block->memory_layout == RAF_INSITU_Z_FASTEST)
  {
    reorderZFastest(block, a, memDims, static_cast<std::size_t>(B) * a.components, p);
    memDims[0] = e[1] - e[0] + 1;
    memDims[1] = e[3] - e[2] + 1;
    memDims[2] = e[5] - e[4] + 1;
  }
  const int* g = p.ghosts;
  p.contiguous = g[0] == 0 && g[1] == 0 && g[2] == 0 && g[3] == 0 && g[4] == 0 && g[5] == 0;

  // The scalar over the block's own extent, as the VTK filter takes it (raf::extractScalar):
  // the array itself when it is one contiguous component (zero copy), its values without the
  // ghosts when it has one component, the component (or magnitude) as float64 otherwise.
  ArrayView& view = p.view;
  view.type = coreType(a.type);
  view.data = p.arrayData;
  view.components = a.components;
  for (int k = 0; k < 3; ++k)
  {
    view.memory[k] = memDims[k];
    view.offset[k] = g[2 * k];
    view.dims[k] = e[2 * k + 1] - e[2 * k] + 1;
  }
  // Current ghosts on every face with a neighbour: the memory box may be read in place (the
  // native path's core reads one component; the Catalyst channel holds all of them and the
  // filter picks one); the copy without ghosts is made only if some rank cannot (ownValues).
  p.coreValues = c.mode == "native";
  bool usable = block->ghosts_current == 1 && block->memory_layout == RAF_INSITU_X_FASTEST &&
    (a.components == 1 || !p.coreValues);
  for (int k = 0; k < 3 && usable; ++k)
  {
    usable = e[2 * k + 1] == w[2 * k + 1] || g[2 * k + 1] >= 1;
  }
  p.ghostsUsable = usable;
  p.scalarType = view.type;
  p.scalarComponent = c.component;
  if (!usable)
  {
    ownValues(p);
  }
}

void ownValues(PreparedBlock& p)
{
  if (p.values || p.empty || !p.coreValues)
  {
    return;
  }
  const ScalarField field = extractScalar(p.view, p.scalarComponent, p.copy);
  p.scalarType = field.type;
  p.values = field.values;
}
}
}
