// The C API of the in-situ adaptor: configuration, block checks, agreement on errors across
// ranks, the report (Table 1), and dispatch to the native or the Catalyst path.
#include "rafPieceLayout.h"
#include "raf_insitu.h"

#include "rafInsituInternal.h"

#include "rafAtomicFiles.h"
#include "rafEncodings.h"
#include "rafJson.h"
#include "rafMpiBoundaryExchange.h"

#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

namespace raf
{
namespace insitu
{
const char* version()
{
  return RAF_INSITU_VERSION;
}

std::string libraryDirectory()
{
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&raf_insitu_initialize), &info) && info.dli_fname)
  {
    std::string p = info.dli_fname;
    const auto i = p.find_last_of('/');
    return i == std::string::npos ? std::string(".") : p.substr(0, i);
  }
  return std::string();
}

double directoryBytes(const std::string& path)
{
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0)
  {
    return 0.0;
  }
  if (!S_ISDIR(st.st_mode))
  {
    return static_cast<double>(st.st_size);
  }
  double total = 0.0;
  if (DIR* d = ::opendir(path.c_str()))
  {
    while (dirent* e = ::readdir(d))
    {
      const std::string n = e->d_name;
      if (n != "." && n != "..")
      {
        total += directoryBytes(path + "/" + n);
      }
    }
    ::closedir(d);
  }
  return total;
}

Json sourceMeta(const Config& c, const PreparedBlock& b)
{
  Json s = Json::object();
  s["input"] = "in situ channel '" + c.channel + "'";
  Json dims = Json::array(), bounds = Json::array(), origin = Json::array(),
       spacing = Json::array();
  for (int a = 0; a < 3; ++a)
  {
    const auto lo = b.whole[static_cast<std::size_t>(2 * a)];
    const auto hi = b.whole[static_cast<std::size_t>(2 * a + 1)];
    dims.push_back(hi - lo + 1);
    bounds.push_back(b.origin[a] + b.spacing[a] * lo);
    bounds.push_back(b.origin[a] + b.spacing[a] * hi);
    origin.push_back(b.origin[a]);
    spacing.push_back(b.spacing[a]);
  }
  s["dims"] = dims;
  s["bounds"] = bounds;
  s["origin"] = origin;
  s["spacing"] = spacing;
  static const char* names[] = { "?", "int8", "uint8", "int16", "uint16", "int32", "uint32",
    "int64", "uint64", "float32", "float64" };
  s["dtype"] = b.type >= 1 && b.type <= 10 ? names[b.type] : "?";
  return s;
}

namespace
{
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Record
{
  double sum = 0.0;
  std::int64_t count = 0;
};

struct State
{
  bool initialized = false;
  MPI_Comm comm = MPI_COMM_NULL;
  int rank = 0, size = 1;
  Config config;
  std::unique_ptr<Backend> backend;
  raf_insitu_stats stats{};
  std::map<std::string, Record> records;
  std::vector<double> validatedLayout; ///< the gathered geometry last found valid
  std::vector<std::int64_t> triggeredSteps;
  /// The first triggered step, kept apart: it includes one-time set-up (the Catalyst path
  /// imports Python modules and loads the plugin there).
  Figures first;
  double firstTotal = 0.0;
};

State& state()
{
  static State s;
  return s;
}

std::string& lastError()
{
  static std::string e;
  return e;
}

std::string extentText(const int* e)
{
  std::ostringstream s;
  s << "[" << e[0] << ".." << e[1] << ", " << e[2] << ".." << e[3] << ", " << e[4] << ".." << e[5]
    << "]";
  return s.str();
}

std::string extentText(const Extent& e)
{
  return extentText(e.data());
}

const char* typeName(int t)
{
  static const char* names[] = { "?", "int8", "uint8", "int16", "uint16", "int32", "uint32",
    "int64", "uint64", "float32", "float64" };
  return t >= 1 && t <= 10 ? names[t] : "?";
}

int typeSize(int t)
{
  static const int sizes[] = { 0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8 };
  return t >= 1 && t <= 10 ? sizes[t] : 0;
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

template <typename T>
double valueAt(const void* data, std::int64_t i)
{
  return static_cast<double>(static_cast<const T*>(data)[i]);
}

double readValue(int type, const void* data, std::int64_t i)
{
  switch (type)
  {
    case RAF_INSITU_INT8:
      return valueAt<std::int8_t>(data, i);
    case RAF_INSITU_UINT8:
      return valueAt<std::uint8_t>(data, i);
    case RAF_INSITU_INT16:
      return valueAt<std::int16_t>(data, i);
    case RAF_INSITU_UINT16:
      return valueAt<std::uint16_t>(data, i);
    case RAF_INSITU_INT32:
      return valueAt<std::int32_t>(data, i);
    case RAF_INSITU_UINT32:
      return valueAt<std::uint32_t>(data, i);
    case RAF_INSITU_INT64:
      return valueAt<std::int64_t>(data, i);
    case RAF_INSITU_UINT64:
      return valueAt<std::uint64_t>(data, i);
    case RAF_INSITU_FLOAT32:
      return valueAt<float>(data, i);
    default:
      return valueAt<double>(data, i);
  }
}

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
  const int B = typeSize(a.type);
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

  // The scalar over the block's own extent: the array itself when it is one contiguous
  // component (zero copy), its values without the ghosts when it has one component, and the
  // component (or magnitude) as float64 otherwise, as the VTK filter extracts it.
  const std::int64_t nx = e[1] - e[0] + 1, ny = e[3] - e[2] + 1, nz = e[5] - e[4] + 1;
  const std::int64_t points = nx * ny * nz;
  if (a.components == 1 && p.contiguous)
  {
    p.scalarType = coreType(a.type);
    p.values = p.arrayData;
    return;
  }
  const std::int64_t mx = memDims[0], my = memDims[1];
  auto memIndex = [&](std::int64_t i, std::int64_t j, std::int64_t k)
  {
    return (i + g[0]) + mx * ((j + g[2]) + my * (k + g[4]));
  };
  p.copied = true;
  if (a.components == 1)
  {
    p.scalarType = coreType(a.type);
    p.copy.resize(static_cast<std::size_t>(points * B));
    const auto* src = static_cast<const unsigned char*>(p.arrayData);
    unsigned char* dst = p.copy.data();
    for (std::int64_t k = 0; k < nz; ++k)
    {
      for (std::int64_t j = 0; j < ny; ++j)
      {
        std::memcpy(dst, src + memIndex(0, j, k) * B, static_cast<std::size_t>(nx * B));
        dst += nx * B;
      }
    }
  }
  else
  {
    p.scalarType = ScalarType::Float64;
    p.copy.resize(static_cast<std::size_t>(points) * sizeof(double));
    double* dst = reinterpret_cast<double*>(p.copy.data());
    const int nc = a.components;
    for (std::int64_t k = 0; k < nz; ++k)
    {
      for (std::int64_t j = 0; j < ny; ++j)
      {
        for (std::int64_t i = 0; i < nx; ++i)
        {
          const std::int64_t t = memIndex(i, j, k) * nc;
          if (c.component >= 0)
          {
            *dst++ = readValue(a.type, p.arrayData, t + c.component);
          }
          else
          {
            double s = 0.0;
            for (int q = 0; q < nc; ++q)
            {
              const double v = readValue(a.type, p.arrayData, t + q);
              s += v * v;
            }
            *dst++ = std::sqrt(s);
          }
        }
      }
    }
  }
  p.values = p.copy.data();
}

/// The agreed failure of a collective step: every rank passes its own (code, message) and,
/// optionally, what its part is (its extent); every rank gets the same result, code of the
/// lowest failing rank, and one line per distinct message naming the ranks that gave it (with
/// their parts): "ranks 1 (extent [..]), 3 (extent [..]): message". A message every rank gave
/// alike stands alone. Returns false when no rank failed.
bool agree(MPI_Comm comm, int size, int code, const std::string& message, int& outCode,
  std::string& outMessage, const std::string& part = std::string())
{
  std::vector<int> codes(static_cast<std::size_t>(size));
  if (size > 1)
  {
    MPI_Allgather(&code, 1, MPI_INT, codes.data(), 1, MPI_INT, comm);
  }
  else
  {
    codes[0] = code;
  }
  int first = -1;
  for (int r = 0; r < size; ++r)
  {
    if (codes[static_cast<std::size_t>(r)] != 0 && first < 0)
    {
      first = r;
    }
  }
  if (first < 0)
  {
    return false;
  }
  outCode = codes[static_cast<std::size_t>(first)];
  // Message and part travel together, split at a unit separator.
  std::string mine = code ? message.substr(0, 2000) + '\x1f' + part.substr(0, 200) : std::string();
  std::vector<std::string> messages(static_cast<std::size_t>(size));
  if (size > 1)
  {
    int len = static_cast<int>(mine.size());
    std::vector<int> lens(static_cast<std::size_t>(size)), offs(static_cast<std::size_t>(size));
    MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, comm);
    int total = 0;
    for (int r = 0; r < size; ++r)
    {
      offs[static_cast<std::size_t>(r)] = total;
      total += lens[static_cast<std::size_t>(r)];
    }
    std::vector<char> all(static_cast<std::size_t>(std::max(1, total)));
    MPI_Allgatherv(mine.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, comm);
    for (int r = 0; r < size; ++r)
    {
      messages[static_cast<std::size_t>(r)] = std::string(
        all.data() + offs[static_cast<std::size_t>(r)], static_cast<std::size_t>(lens[static_cast<std::size_t>(r)]));
    }
  }
  else
  {
    messages[0] = mine;
  }
  std::vector<std::string> texts(static_cast<std::size_t>(size)), parts(texts.size());
  for (std::size_t r = 0; r < texts.size(); ++r)
  {
    const auto cut = messages[r].find('\x1f');
    texts[r] = messages[r].substr(0, cut);
    parts[r] = cut == std::string::npos ? std::string() : messages[r].substr(cut + 1);
  }
  bool alike = true;
  for (int r = 0; r < size; ++r)
  {
    alike = alike && codes[static_cast<std::size_t>(r)] != 0 &&
      texts[static_cast<std::size_t>(r)] == texts[0];
  }
  if (alike)
  {
    outMessage = texts[0];
    return true;
  }
  // One line per distinct message, in the order of the first rank giving it.
  std::vector<std::string> distinct;
  std::vector<std::vector<int>> who;
  for (int r = 0; r < size; ++r)
  {
    if (codes[static_cast<std::size_t>(r)] == 0)
    {
      continue;
    }
    const auto at = std::find(distinct.begin(), distinct.end(), texts[static_cast<std::size_t>(r)]);
    if (at == distinct.end())
    {
      distinct.push_back(texts[static_cast<std::size_t>(r)]);
      who.push_back({ r });
    }
    else
    {
      who[static_cast<std::size_t>(at - distinct.begin())].push_back(r);
    }
  }
  outMessage.clear();
  for (std::size_t d = 0; d < distinct.size(); ++d)
  {
    std::string line = who[d].size() == 1 ? "rank " : "ranks ";
    for (std::size_t i = 0; i < who[d].size(); ++i)
    {
      const auto r = static_cast<std::size_t>(who[d][i]);
      line += (i ? ", " : "") + std::to_string(who[d][i]) +
        (parts[r].empty() ? std::string() : " (" + parts[r] + ")");
    }
    outMessage += (d ? "\n" : "") + line + ": " + distinct[d];
  }
  return true;
}

/// Global checks of a step's blocks, from every rank's geometry (the same on every rank, so
/// every rank reaches the same verdict). Record per rank: empty, extent[6], whole[6],
/// origin[3], spacing[3], type, components, and the array name's hash.
constexpr int RecordSize = 22;

void checkLayout(const std::vector<double>& all, int size, const PreparedBlock& mine)
{
  auto rec = [&](int r) { return all.data() + static_cast<std::size_t>(r) * RecordSize; };
  int source = -1;
  for (int r = 0; r < size; ++r)
  {
    const double* a = rec(r);
    for (int i = 0; i < 6; ++i)
    {
      if (a[7 + i] != rec(0)[7 + i])
      {
        Extent theirs, first;
        for (int k = 0; k < 6; ++k)
        {
          theirs[static_cast<std::size_t>(k)] = static_cast<int>(a[7 + k]);
          first[static_cast<std::size_t>(k)] = static_cast<int>(rec(0)[7 + k]);
        }
        fail(RAF_INSITU_ERROR_EXTENT, "whole-extent disagreement: rank 0 gives the whole extent " +
            extentText(first) + ", rank " + std::to_string(r) + " gives " + extentText(theirs));
      }
    }
    if (a[0] == 0.0 && source < 0)
    {
      source = r;
    }
  }
  if (source < 0)
  {
    fail(RAF_INSITU_ERROR_EXTENT, "no rank holds any part of the volume (every extent is empty)");
  }
  const double* s = rec(source);
  for (int r = 0; r < size; ++r)
  {
    const double* a = rec(r);
    if (a[0] != 0.0)
    {
      continue;
    }
    for (int i = 13; i < 19; ++i)
    {
      if (a[i] != s[i])
      {
        fail(RAF_INSITU_ERROR_GEOMETRY, "ranks " + std::to_string(source) + " and " +
            std::to_string(r) + " give different origin or spacing: the blocks must be pieces "
                                "of one grid");
      }
    }
    if (a[19] != s[19] || a[20] != s[20] || a[21] != s[21])
    {
      std::ostringstream m;
      m << "ranks " << source << " and " << r << " give the array in different forms ("
        << typeName(static_cast<int>(s[19])) << " x " << s[20] << " vs "
        << typeName(static_cast<int>(a[19])) << " x " << a[20]
        << " components, or another name): every rank must pass the same array";
      fail(RAF_INSITU_ERROR_ARRAY, m.str());
    }
  }
  // Layout: any decomposition whose pieces tile the whole extent, shared boundary points,
  // disjoint points (the boundary exchange fills the cells between them) or overlaps by cells
  // (owned by the half-open owner-box rule); the same diagnosis as the distributed core.
  std::vector<raf::Piece> pieces;
  for (int r = 0; r < size; ++r)
  {
    if (rec(r)[0] == 0.0)
    {
      raf::Piece p;
      p.rank = r;
      for (int i = 0; i < 6; ++i)
      {
        p.extent[static_cast<std::size_t>(i)] = static_cast<int>(rec(r)[1 + i]);
      }
      pieces.push_back(p);
    }
  }
  try
  {
    raf::ownPieces(pieces, mine.whole, true);
  }
  catch (const raf::LayoutError& e)
  {
    fail(e.kind() == raf::LayoutProblem::GeometryMismatch ? RAF_INSITU_ERROR_GEOMETRY
        : e.kind() == raf::LayoutProblem::WholeExtent     ? RAF_INSITU_ERROR_EXTENT
                                                          : RAF_INSITU_ERROR_OVERLAP,
      e.what());
  }
}

/// "step N: message", and for several distinct messages (one per line) "step N: ..." on each.
std::string stepMessage(std::int64_t step, const std::string& messages)
{
  const std::string prefix = "step " + std::to_string(step) + ": ";
  std::string out = prefix;
  for (char ch : messages)
  {
    out += ch;
    if (ch == '\n')
    {
      out += prefix;
    }
  }
  return out;
}

int setError(int code, const std::string& message)
{
  lastError() = message;
  return code;
}

/// Runs `f` on every rank and agrees on the outcome; returns the agreed code.
template <typename F>
int collective(State& s, int errorCode, F&& f)
{
  int code = 0;
  std::string message;
  try
  {
    f();
  }
  catch (const Error& e)
  {
    code = e.code();
    message = e.what();
  }
  catch (const std::exception& e)
  {
    code = errorCode;
    message = e.what();
  }
  catch (...)
  {
    code = errorCode;
    message = "unknown failure";
  }
  int agreed = 0;
  std::string all;
  if (agree(s.comm, s.size, code, message, agreed, all))
  {
    return setError(agreed, all);
  }
  return 0;
}

std::unique_ptr<Backend> loadCatalyst()
{
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("RAF_INSITU_CATALYST_MODULE"))
  {
    candidates.push_back(env);
  }
  const std::string dir = libraryDirectory();
  if (!dir.empty())
  {
    candidates.push_back(dir + "/raf_insitu_catalyst.so");
  }
  std::string errors;
  for (const auto& path : candidates)
  {
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (!handle)
    {
      errors += std::string(errors.empty() ? "" : "; ") + ::dlerror();
      continue;
    }
    auto factory =
      reinterpret_cast<CatalystFactory>(::dlsym(handle, RAF_INSITU_CATALYST_FACTORY));
    if (!factory)
    {
      errors += (errors.empty() ? "" : "; ") + path + " has no " + RAF_INSITU_CATALYST_FACTORY;
      continue;
    }
    // Never dlclose: ParaView and Python keep state that must outlive the backend.
    return std::unique_ptr<Backend>(factory());
  }
  fail(RAF_INSITU_ERROR_CATALYST, "cannot load the Catalyst path (raf_insitu_catalyst.so): " +
      (errors.empty() ? std::string("not found") : errors) +
      "; set $RAF_INSITU_CATALYST_MODULE or use mode 'native'");
}

void reset(State& s)
{
  s.backend.reset();
  if (s.comm != MPI_COMM_NULL)
  {
    MPI_Comm_free(&s.comm);
  }
  s = State();
}

struct ReportValue
{
  double mean = 0.0; ///< per sample: max over ranks (times) or sum over ranks (bytes)
  std::int64_t samples = 0;
};

Json buildReport(State& s, const std::map<std::string, ReportValue>& v, double entryBytes,
  std::int64_t triggered, std::int64_t calls, std::int64_t entries)
{
  const Config& c = s.config;
  auto mean = [&](const std::string& k) { return v.count(k) ? v.at(k).mean : 0.0; };
  Json r = Json::object();
  r["format"] = "raf-insitu-report";
  r["path"] = c.mode;
  r["generator"] = std::string("raf_insitu ") + version();
  r["ranks"] = s.size;
  r["image"] = Json::array({ c.width, c.height });
  r["bins"] = c.bins;
  r["views"] = static_cast<int>(c.views.size());
  r["encoding"] = c.encoding;
  r["frequency"] = c.frequency;
  r["calls"] = calls;
  r["triggered_steps"] = triggered;
  r["entries"] = entries;
  // Only what was measured: a figure no rank recorded (no raw write in this run, no step that
  // rendered nothing) has no key, rather than a 0 that reads as a measurement.
  auto has = [&](const std::string& k) { return v.count(k) > 0 && v.at(k).samples > 0; };
  Json per = Json::object();
  const double sim = mean("simulation_s");
  const bool hasSim = has("simulation_s") && sim > 0;
  auto put = [&](const char* key, const char* figure)
  {
    if (has(figure))
    {
      per[key] = mean(figure);
    }
  };
  auto percent = [&](const char* key, const char* figure)
  {
    if (hasSim && has(figure))
    {
      per[key] = 100.0 * mean(figure) / sim;
    }
  };
  put("simulation_s", "simulation_s");
  put("raw_write_s", "raw_write_s");
  put("raf_total_s", "raf_total_s");
  put("raf_first_step_s", "raf_first_step_s");
  put("boundary_exchange_s", "raf_exchange_s");
  put("iaf_construction_s", "raf_sampling_s");
  put("iaf_compositing_s", "raf_compositing_s");
  put("gather_s", "raf_gather_s");
  put("raf_writing_s", "raf_write_s");
  percent("raf_percent_of_step", "raf_total_s");
  percent("raw_write_percent_of_step", "raw_write_s");
  put("idle_call_s", "idle_s");
  percent("idle_percent_of_step", "idle_s");
  put("raw_bytes", "raw_bytes");
  if (triggered > 0)
  {
    per["raf_entry_bytes"] = entryBytes / triggered;
  }
  r["per_step"] = per;
  Json other = Json::object();
  for (const auto& kv : v)
  {
    static const char* known[] = { "simulation_s", "raw_write_s", "raw_bytes", "raf_total_s",
      "raf_first_step_s",
      "raf_exchange_s", "raf_sampling_s", "raf_compositing_s", "raf_gather_s", "raf_write_s",
      "idle_s" };
    if (std::find_if(std::begin(known), std::end(known),
          [&](const char* k) { return kv.first == k; }) == std::end(known))
    {
      other[kv.first] = kv.second.mean;
    }
  }
  if (!other.empty())
  {
    r["recorded"] = other;
  }
  r["note"] = "per-step means of what was measured (a figure nobody recorded is absent); times "
              "are the maximum over ranks of each rank's mean, bytes the sum over ranks; RAF "
              "rows are per triggered step (without the first, raf_first_step_s, which "
              "includes the set-up, when there are more), idle_call_s per step that renders "
              "nothing";
  return r;
}

std::string formatSeconds(double s)
{
  std::ostringstream o;
  if (s == 0.0)
  {
    o << "0";
  }
  else if (s < 1e-3)
  {
    o << std::setprecision(3) << s * 1e6 << " us";
  }
  else if (s < 1.0)
  {
    o << std::fixed << std::setprecision(2) << s * 1e3 << " ms";
  }
  else
  {
    o << std::fixed << std::setprecision(3) << s << " s";
  }
  return o.str();
}

std::string formatBytes(double b)
{
  std::ostringstream o;
  if (b >= 1024.0 * 1024.0)
  {
    o << std::fixed << std::setprecision(2) << b / (1024.0 * 1024.0) << " MiB";
  }
  else if (b >= 1024.0)
  {
    o << std::fixed << std::setprecision(1) << b / 1024.0 << " KiB";
  }
  else
  {
    o << static_cast<long long>(b) << " B";
  }
  return o.str();
}

std::string reportText(const Json& r)
{
  const Json& p = r["per_step"];
  const double sim = p.contains("simulation_s") ? p["simulation_s"].get<double>() : 0.0;
  auto pct = [&](double t)
  {
    std::ostringstream o;
    if (sim > 0)
    {
      o << std::fixed << std::setprecision(2) << 100.0 * t / sim << " %";
    }
    else
    {
      o << "-";
    }
    return o.str();
  };
  std::ostringstream o;
  o << "RAF in situ report: path " << r["path"].get<std::string>() << ", " << r["ranks"]
    << " rank(s), image " << r["image"][0] << " x " << r["image"][1] << ", " << r["bins"]
    << " bins, " << r["views"] << " view(s), " << r["encoding"].get<std::string>() << ", "
    << r["triggered_steps"] << " of " << r["calls"] << " steps rendered\n";
  o << "| per step | time | % of simulation step |\n|---|---:|---:|\n";
  // Rows for the figures the report holds (what was measured), none for the others.
  auto row = [&](const char* label, const char* key)
  {
    if (!p.contains(key))
    {
      return;
    }
    const double t = p[key].get<double>();
    o << "| " << label << " | " << formatSeconds(t) << " | " << pct(t) << " |\n";
  };
  row("simulation", "simulation_s");
  row("raw field write (MPI-IO)", "raw_write_s");
  row("RAF total (triggered step)", "raf_total_s");
  row("- boundary exchange", "boundary_exchange_s");
  row("- IAF construction", "iaf_construction_s");
  row("- IAF compositing", "iaf_compositing_s");
  row("- gather to rank 0", "gather_s");
  row("- RAF writing", "raf_writing_s");
  row("first triggered step (with set-up)", "raf_first_step_s");
  row("adaptor, step not triggered", "idle_call_s");
  if (p.contains("raw_bytes"))
  {
    o << "| bytes: raw field per write | " << formatBytes(p["raw_bytes"].get<double>())
      << " | |\n";
  }
  if (p.contains("raf_entry_bytes"))
  {
    o << "| bytes: RAF entries per triggered step | "
      << formatBytes(p["raf_entry_bytes"].get<double>()) << " | |\n";
  }
  return o.str();
}
}
}
}

using namespace raf::insitu;

extern "C"
{
void raf_insitu_block_init(raf_insitu_block* b)
{
  if (!b)
  {
    return;
  }
  std::memset(b, 0, sizeof(*b));
  for (int a = 0; a < 3; ++a)
  {
    b->spacing[a] = 1.0;
    b->extent[2 * a] = 0;
    b->extent[2 * a + 1] = -1;
    b->whole_extent[2 * a] = 0;
    b->whole_extent[2 * a + 1] = -1;
  }
}

const char* raf_insitu_last_error(void)
{
  return lastError().c_str();
}

const char* raf_insitu_status_name(int status)
{
  switch (status)
  {
    case RAF_INSITU_OK:
      return "RAF_INSITU_OK";
    case RAF_INSITU_ERROR_STATE:
      return "RAF_INSITU_ERROR_STATE";
    case RAF_INSITU_ERROR_CONFIG:
      return "RAF_INSITU_ERROR_CONFIG";
    case RAF_INSITU_ERROR_NULL:
      return "RAF_INSITU_ERROR_NULL";
    case RAF_INSITU_ERROR_EXTENT:
      return "RAF_INSITU_ERROR_EXTENT";
    case RAF_INSITU_ERROR_OVERLAP:
      return "RAF_INSITU_ERROR_OVERLAP";
    case RAF_INSITU_ERROR_ARRAY:
      return "RAF_INSITU_ERROR_ARRAY";
    case RAF_INSITU_ERROR_TYPE:
      return "RAF_INSITU_ERROR_TYPE";
    case RAF_INSITU_ERROR_GEOMETRY:
      return "RAF_INSITU_ERROR_GEOMETRY";
    case RAF_INSITU_ERROR_COMPUTE:
      return "RAF_INSITU_ERROR_COMPUTE";
    case RAF_INSITU_ERROR_WRITE:
      return "RAF_INSITU_ERROR_WRITE";
    case RAF_INSITU_ERROR_CATALYST:
      return "RAF_INSITU_ERROR_CATALYST";
    case RAF_INSITU_ERROR_MPI:
      return "RAF_INSITU_ERROR_MPI";
    default:
      return "RAF_INSITU_UNKNOWN_STATUS";
  }
}

int raf_insitu_initialize(MPI_Comm comm, const char* config)
{
  State& s = state();
  lastError().clear();
  if (s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_initialize: already initialized");
  }
  int mpi = 0;
  MPI_Initialized(&mpi);
  if (!mpi)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_initialize: MPI is not initialized");
  }
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized || comm == MPI_COMM_NULL)
  {
    return setError(RAF_INSITU_ERROR_STATE,
      "raf_insitu_initialize: MPI is finalized or the communicator is MPI_COMM_NULL");
  }
  if (MPI_Comm_dup(comm, &s.comm) != MPI_SUCCESS)
  {
    s.comm = MPI_COMM_NULL;
    return setError(RAF_INSITU_ERROR_MPI, "raf_insitu_initialize: MPI_Comm_dup failed");
  }
  MPI_Comm_set_errhandler(s.comm, MPI_ERRORS_RETURN);
  MPI_Comm_rank(s.comm, &s.rank);
  MPI_Comm_size(s.comm, &s.size);
  int code = collective(s, RAF_INSITU_ERROR_CONFIG,
    [&]()
    {
      s.config = readConfig(config ? config : "");
    });
  if (code)
  {
    reset(s);
    return code;
  }
  // A store to replace goes before the first step (rank 0), once everyone agreed.
  code = collective(s, RAF_INSITU_ERROR_WRITE,
    [&]()
    {
      struct stat st;
      if (s.rank == 0 && s.config.overwrite &&
        ::stat((s.config.output + "/raf.json").c_str(), &st) == 0)
      {
        raf::files::removeTree(s.config.output);
        if (::stat(s.config.output.c_str(), &st) == 0)
        {
          fail(RAF_INSITU_ERROR_WRITE, "cannot remove the old store " + s.config.output);
        }
      }
    });
  if (code)
  {
    reset(s);
    return code;
  }
  code = collective(s, RAF_INSITU_ERROR_CATALYST,
    [&]()
    {
      s.backend = s.config.mode == "catalyst" ? loadCatalyst() : newNativeBackend();
    });
  if (code)
  {
    reset(s);
    return code;
  }
  Context ctx;
  ctx.comm = s.comm;
  ctx.rank = s.rank;
  ctx.size = s.size;
  ctx.config = &s.config;
  code = collective(s, s.config.mode == "catalyst" ? RAF_INSITU_ERROR_CATALYST : RAF_INSITU_ERROR_COMPUTE,
    [&]() { s.backend->initialize(ctx); });
  if (code)
  {
    // The backend may hold MPI and ParaView state: finalize it before forgetting it.
    try
    {
      s.backend->finalize();
    }
    catch (...)
    {
    }
    reset(s);
    return code;
  }
  s.initialized = true;
  return RAF_INSITU_OK;
}

int raf_insitu_initialize_f(MPI_Fint comm, const char* config)
{
  return raf_insitu_initialize(MPI_Comm_f2c(comm), config);
}

int raf_insitu_is_triggered(int64_t step)
{
  const State& s = state();
  return s.initialized && s.config.triggered(step) ? 1 : 0;
}

int raf_insitu_record(const char* name, double value)
{
  State& s = state();
  lastError().clear();
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_record: not initialized");
  }
  if (!name || !*name)
  {
    return setError(RAF_INSITU_ERROR_NULL, "raf_insitu_record: the name is null or empty");
  }
  if (!std::isfinite(value))
  {
    return setError(RAF_INSITU_ERROR_CONFIG,
      std::string("raf_insitu_record: value of '") + name + "' is not finite");
  }
  Record& r = s.records[name];
  r.sum += value;
  r.count += 1;
  return RAF_INSITU_OK;
}

int raf_insitu_get_stats(raf_insitu_stats* out)
{
  State& s = state();
  lastError().clear();
  if (!out)
  {
    return setError(RAF_INSITU_ERROR_NULL, "raf_insitu_get_stats: null pointer");
  }
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_get_stats: not initialized");
  }
  *out = s.stats;
  return RAF_INSITU_OK;
}

int raf_insitu_execute(int64_t step, double time, const raf_insitu_block* block)
{
  const Clock::time_point start = Clock::now();
  State& s = state();
  lastError().clear();
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_execute: not initialized");
  }
  s.stats.calls += 1;
  if (!s.config.triggered(step))
  {
    s.stats.idle_s += since(start);
    return RAF_INSITU_OK;
  }
  const Config& c = s.config;
  PreparedBlock p;
  int code = 0;
  std::string message;
  try
  {
    if (step < 0 || step > std::numeric_limits<int>::max() || !std::isfinite(time))
    {
      fail(RAF_INSITU_ERROR_CONFIG, "step must be 0.." +
          std::to_string(std::numeric_limits<int>::max()) + " and time finite");
    }
    prepareBlock(c, block, p);
  }
  catch (const Error& e)
  {
    code = e.code();
    message = e.what();
  }
  catch (const std::exception& e)
  {
    code = RAF_INSITU_ERROR_COMPUTE;
    message = e.what();
  }
  // Every rank's geometry (and verdict) to every rank, then the same global checks everywhere.
  std::vector<double> mine(RecordSize, 0.0), all(static_cast<std::size_t>(RecordSize) * s.size);
  mine[0] = code ? 2.0 : (p.empty ? 1.0 : 0.0);
  for (int i = 0; i < 6; ++i)
  {
    mine[static_cast<std::size_t>(1 + i)] = p.extent[static_cast<std::size_t>(i)];
    mine[static_cast<std::size_t>(7 + i)] = p.whole[static_cast<std::size_t>(i)];
  }
  for (int a = 0; a < 3; ++a)
  {
    mine[static_cast<std::size_t>(13 + a)] = p.origin[a];
    mine[static_cast<std::size_t>(16 + a)] = p.spacing[a];
  }
  mine[19] = p.type;
  mine[20] = p.components;
  mine[21] = static_cast<double>(std::hash<std::string>()(p.arrayName) % 1000000007ULL);
  // What this rank holds, for messages naming it.
  const bool noData = !block || block->extent[1] < block->extent[0] ||
    block->extent[3] < block->extent[2] || block->extent[5] < block->extent[4];
  const std::string part = !block ? std::string("no block")
    : noData                      ? std::string("no data")
                                  : "extent " + extentText(block->extent);
  {
    int agreed = 0;
    std::string all_messages;
    if (agree(s.comm, s.size, code, message, agreed, all_messages, part))
    {
      return setError(agreed, stepMessage(step, all_messages));
    }
  }
  if (s.size > 1)
  {
    MPI_Allgather(mine.data(), RecordSize, MPI_DOUBLE, all.data(), RecordSize, MPI_DOUBLE, s.comm);
  }
  else
  {
    all = mine;
  }
  if (all != s.validatedLayout)
  {
    try
    {
      checkLayout(all, s.size, p);
      s.validatedLayout = all;
    }
    catch (const Error& e)
    {
      return setError(e.code(), "step " + std::to_string(step) + ": " + e.what());
    }
  }
  // The agreed geometry of the grid (from the first non-empty rank) for every rank, and for
  // ranks without data the array's name, type and components (a Catalyst channel names it).
  int source = -1;
  bool anyEmpty = false;
  for (int r = 0; r < s.size; ++r)
  {
    const double* a = all.data() + static_cast<std::size_t>(r) * RecordSize;
    anyEmpty = anyEmpty || a[0] != 0.0;
    if (a[0] == 0.0 && source < 0)
    {
      source = r;
      for (int k = 0; k < 3; ++k)
      {
        p.origin[k] = a[13 + k];
        p.spacing[k] = a[16 + k];
      }
      if (p.empty)
      {
        p.type = static_cast<int>(a[19]);
        p.components = static_cast<int>(a[20]);
      }
    }
  }
  if (anyEmpty && s.size > 1)
  {
    char name[256] = { 0 };
    if (s.rank == source)
    {
      std::strncpy(name, p.arrayName.c_str(), sizeof(name) - 1);
    }
    MPI_Bcast(name, sizeof(name), MPI_CHAR, source, s.comm);
    if (p.empty)
    {
      p.arrayName = name;
    }
  }

  Figures f;
  code = 0;
  message.clear();
  try
  {
    f = s.backend->execute(step, time, p, message, code);
    if (!message.empty() && code == 0)
    {
      code = RAF_INSITU_ERROR_COMPUTE;
    }
  }
  catch (const Error& e)
  {
    code = e.code();
    message = e.what();
  }
  catch (const std::exception& e)
  {
    code = s.config.mode == "catalyst" ? RAF_INSITU_ERROR_CATALYST : RAF_INSITU_ERROR_COMPUTE;
    message = e.what();
  }
  {
    int agreed = 0;
    std::string all_messages;
    if (agree(s.comm, s.size, code, message, agreed, all_messages, part))
    {
      return setError(agreed, stepMessage(step, all_messages));
    }
  }
  const double total = since(start);
  if (s.stats.triggered == 0)
  {
    s.first = f;
    s.firstTotal = total;
  }
  s.stats.triggered += 1;
  s.stats.entries += f.entries;
  s.stats.total_s += total;
  s.stats.exchange_s += f.exchange;
  s.stats.sampling_s += f.sampling;
  s.stats.compositing_s += f.compositing;
  s.stats.gather_s += f.gather;
  s.stats.write_s += f.write;
  s.stats.entry_bytes += f.bytes;
  s.triggeredSteps.push_back(step);
  return RAF_INSITU_OK;
}

int raf_insitu_finalize(void)
{
  State& s = state();
  lastError().clear();
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_finalize: not initialized");
  }
  int code = collective(s, s.config.mode == "catalyst" ? RAF_INSITU_ERROR_CATALYST : RAF_INSITU_ERROR_COMPUTE,
    [&]() { s.backend->finalize(); });
  // The report: every figure's per-rank mean, then max (times) or sum (bytes) over ranks.
  std::map<std::string, Record> rec = s.records;
  const raf_insitu_stats& st = s.stats;
  const double trig = static_cast<double>(std::max<std::int64_t>(1, st.triggered));
  auto put = [&](const char* k, double sum, std::int64_t n)
  {
    if (n > 0)
    {
      rec[k] = Record{ sum, n };
    }
  };
  // Means over the triggered steps after the first (which holds the set-up), when there are.
  const bool skip = st.triggered >= 2;
  const std::int64_t nt = skip ? st.triggered - 1 : st.triggered;
  put("raf_total_s", st.total_s - (skip ? s.firstTotal : 0.0), nt);
  put("raf_exchange_s", st.exchange_s - (skip ? s.first.exchange : 0.0), nt);
  put("raf_sampling_s", st.sampling_s - (skip ? s.first.sampling : 0.0), nt);
  put("raf_compositing_s", st.compositing_s - (skip ? s.first.compositing : 0.0), nt);
  put("raf_gather_s", st.gather_s - (skip ? s.first.gather : 0.0), nt);
  put("raf_write_s", st.write_s - (skip ? s.first.write : 0.0), nt);
  put("raf_first_step_s", s.firstTotal, st.triggered > 0 ? 1 : 0);
  put("idle_s", st.idle_s, st.calls - st.triggered);
  (void)trig;
  // Names differ between ranks in principle: agree on the union (rank 0's names, broadcast,
  // plus everyone's through a gather of the concatenated names).
  std::string names;
  for (const auto& kv : rec)
  {
    names += kv.first + '\n';
  }
  std::vector<std::string> keys;
  {
    int len = static_cast<int>(names.size());
    std::vector<int> lens(static_cast<std::size_t>(s.size)), offs(static_cast<std::size_t>(s.size));
    MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, s.comm);
    int total = 0;
    for (int r = 0; r < s.size; ++r)
    {
      offs[static_cast<std::size_t>(r)] = total;
      total += lens[static_cast<std::size_t>(r)];
    }
    std::vector<char> buf(static_cast<std::size_t>(std::max(1, total)));
    MPI_Allgatherv(names.data(), len, MPI_CHAR, buf.data(), lens.data(), offs.data(), MPI_CHAR, s.comm);
    std::string joined(buf.data(), static_cast<std::size_t>(total));
    std::stringstream ss(joined);
    std::string k;
    while (std::getline(ss, k))
    {
      if (!k.empty() && std::find(keys.begin(), keys.end(), k) == keys.end())
      {
        keys.push_back(k);
      }
    }
    std::sort(keys.begin(), keys.end());
  }
  std::map<std::string, ReportValue> values;
  for (const auto& k : keys)
  {
    const bool bytes = k.size() >= 5 && k.compare(k.size() - 5, 5, "bytes") == 0;
    const auto it = rec.find(k);
    double m = it != rec.end() && it->second.count > 0 ? it->second.sum / it->second.count : 0.0;
    double out = 0.0;
    MPI_Allreduce(&m, &out, 1, MPI_DOUBLE, bytes ? MPI_SUM : MPI_MAX, s.comm);
    // Samples of the rank that recorded most (a figure only some ranks record still counts).
    long long n = it != rec.end() ? static_cast<long long>(it->second.count) : 0, most = 0;
    MPI_Allreduce(&n, &most, 1, MPI_LONG_LONG, MPI_MAX, s.comm);
    values[k] = ReportValue{ out, static_cast<std::int64_t>(most) };
  }
  double entryBytes = 0.0;
  MPI_Allreduce(&s.stats.entry_bytes, &entryBytes, 1, MPI_DOUBLE, MPI_MAX, s.comm);
  const Json report = buildReport(s, values, entryBytes, st.triggered, st.calls, st.entries);
  if (s.rank == 0)
  {
    if (s.config.report)
    {
      std::fputs(reportText(report).c_str(), stdout);
      std::fflush(stdout);
    }
    struct stat sb;
    if (::stat((s.config.output + "/raf.json").c_str(), &sb) == 0)
    {
      try
      {
        raf::files::replaceFile(s.config.output + "/insitu_report.json",
          raf::formatJson(report, "insitu_report.json"));
      }
      catch (const std::exception& e)
      {
        if (!code)
        {
          code = setError(RAF_INSITU_ERROR_WRITE, std::string("cannot write the report: ") + e.what());
        }
      }
    }
  }
  int written = code;
  MPI_Bcast(&written, 1, MPI_INT, 0, s.comm);
  if (written && !code)
  {
    code = setError(written, "rank 0 could not finalize the store (see its message)");
  }
  const std::string keep = lastError();
  reset(s);
  lastError() = keep;
  return code;
}
}
