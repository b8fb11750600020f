#include "rafMinMaxGrid.h"

#include "rafRenderer.h"

#include <algorithm>
#include <limits>

namespace raf
{
MinMaxGrid::MinMaxGrid(ScalarType type, const void* values, const GridGeometry& grid)
  : Type(type)
  , Values(values)
{
  std::size_t cells = 1;
  for (int a = 0; a < 3; ++a)
  {
    this->Dims[a] = grid.dim(a);
    this->M[a] = (this->Dims[a] - 2) / Size + 1; // cells 0..dim-2
    cells *= static_cast<std::size_t>(this->M[a]);
  }
  this->Lo.assign(cells, std::numeric_limits<double>::infinity());
  this->Hi.assign(cells, -std::numeric_limits<double>::infinity());
  const std::size_t rows = static_cast<std::size_t>(this->M[1]) * this->M[2];
  this->State.reset(new std::atomic<std::uint8_t>[rows]);
  for (std::size_t r = 0; r < rows; ++r)
  {
    this->State[r].store(Unbuilt, std::memory_order_relaxed);
  }
}

bool MinMaxGrid::buildRow(int mj, int mk) const
{
  const std::size_t row = static_cast<std::size_t>(mj) + static_cast<std::size_t>(this->M[1]) * mk;
  std::uint8_t expected = Unbuilt;
  if (!this->State[row].compare_exchange_strong(expected, Building, std::memory_order_acq_rel))
  {
    return expected == Built;
  }
  switch (this->Type)
  {
    case ScalarType::Int8:
      this->fillRow(static_cast<const std::int8_t*>(this->Values), mj, mk);
      break;
    case ScalarType::UInt8:
      this->fillRow(static_cast<const std::uint8_t*>(this->Values), mj, mk);
      break;
    case ScalarType::Int16:
      this->fillRow(static_cast<const std::int16_t*>(this->Values), mj, mk);
      break;
    case ScalarType::UInt16:
      this->fillRow(static_cast<const std::uint16_t*>(this->Values), mj, mk);
      break;
    case ScalarType::Int32:
      this->fillRow(static_cast<const std::int32_t*>(this->Values), mj, mk);
      break;
    case ScalarType::UInt32:
      this->fillRow(static_cast<const std::uint32_t*>(this->Values), mj, mk);
      break;
    case ScalarType::Int64:
      this->fillRow(static_cast<const std::int64_t*>(this->Values), mj, mk);
      break;
    case ScalarType::UInt64:
      this->fillRow(static_cast<const std::uint64_t*>(this->Values), mj, mk);
      break;
    case ScalarType::Float32:
      this->fillRow(static_cast<const float*>(this->Values), mj, mk);
      break;
    case ScalarType::Float64:
      this->fillRow(static_cast<const double*>(this->Values), mj, mk);
      break;
  }
  this->State[row].store(Built, std::memory_order_release);
  return true;
}

template <typename T>
void MinMaxGrid::fillRow(const T* data, int mj, int mk) const
{
  const std::int64_t sy = this->Dims[0], sz = static_cast<std::int64_t>(this->Dims[0]) * this->Dims[1];
  const int y0 = mj * Size, y1 = std::min(y0 + Size, this->Dims[1] - 1);
  const int z0 = mk * Size, z1 = std::min(z0 + Size, this->Dims[2] - 1);
  const std::size_t base =
    static_cast<std::size_t>(this->M[0]) * (static_cast<std::size_t>(mj) + static_cast<std::size_t>(this->M[1]) * mk);
  for (int mi = 0; mi < this->M[0]; ++mi)
  {
    const int x0 = mi * Size, x1 = std::min(x0 + Size, this->Dims[0] - 1);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int z = z0; z <= z1; ++z)
    {
      for (int y = y0; y <= y1; ++y)
      {
        const T* p = data + sz * z + sy * y;
        for (int x = x0; x <= x1; ++x)
        {
          const double v = static_cast<double>(p[x]);
          lo = v < lo ? v : lo; // NaN compares false: left out
          hi = v > hi ? v : hi;
        }
      }
    }
    this->Lo[base + static_cast<std::size_t>(mi)] = lo;
    this->Hi[base + static_cast<std::size_t>(mi)] = hi;
  }
}
}
