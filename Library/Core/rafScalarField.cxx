#include "rafScalarField.h"

#include <cmath>
#include <cstring>

namespace raf
{
const char* scalarTypeName(ScalarType t)
{
  switch (t)
  {
    case ScalarType::Int8:
      return "int8";
    case ScalarType::UInt8:
      return "uint8";
    case ScalarType::Int16:
      return "int16";
    case ScalarType::UInt16:
      return "uint16";
    case ScalarType::Int32:
      return "int32";
    case ScalarType::UInt32:
      return "uint32";
    case ScalarType::Int64:
      return "int64";
    case ScalarType::UInt64:
      return "uint64";
    case ScalarType::Float32:
      return "float32";
    case ScalarType::Float64:
      return "float64";
  }
  return "?";
}

namespace
{
template <typename T>
double at(const void* data, std::int64_t i)
{
  return static_cast<double>(static_cast<const T*>(data)[i]);
}
}

double scalarValue(ScalarType t, const void* data, std::int64_t i)
{
  switch (t)
  {
    case ScalarType::Int8:
      return at<std::int8_t>(data, i);
    case ScalarType::UInt8:
      return at<std::uint8_t>(data, i);
    case ScalarType::Int16:
      return at<std::int16_t>(data, i);
    case ScalarType::UInt16:
      return at<std::uint16_t>(data, i);
    case ScalarType::Int32:
      return at<std::int32_t>(data, i);
    case ScalarType::UInt32:
      return at<std::uint32_t>(data, i);
    case ScalarType::Int64:
      return at<std::int64_t>(data, i);
    case ScalarType::UInt64:
      return at<std::uint64_t>(data, i);
    case ScalarType::Float32:
      return at<float>(data, i);
    case ScalarType::Float64:
      return at<double>(data, i);
  }
  return 0.0;
}

ScalarField extractScalar(const ArrayView& a, int component, std::vector<unsigned char>& storage)
{
  ScalarField f;
  const std::int64_t nx = a.dims[0], ny = a.dims[1], nz = a.dims[2];
  const std::int64_t mx = a.memory[0], my = a.memory[1];
  const bool noGhosts = a.offset[0] == 0 && a.offset[1] == 0 && a.offset[2] == 0 &&
    mx == nx && my == ny && a.memory[2] == nz;
  if (a.components == 1 && noGhosts)
  {
    f.type = a.type;
    f.values = a.data;
    return f;
  }
  auto memIndex = [&](std::int64_t j, std::int64_t k)
  { return a.offset[0] + mx * ((j + a.offset[1]) + my * (k + a.offset[2])); };
  const std::int64_t points = nx * ny * nz;
  if (a.components == 1)
  {
    const int B = scalarSize(a.type);
    storage.resize(static_cast<std::size_t>(points * B));
    const auto* src = static_cast<const unsigned char*>(a.data);
    unsigned char* dst = storage.data();
    for (std::int64_t k = 0; k < nz; ++k)
    {
      for (std::int64_t j = 0; j < ny; ++j)
      {
        std::memcpy(dst, src + memIndex(j, k) * B, static_cast<std::size_t>(nx * B));
        dst += nx * B;
      }
    }
    f.type = a.type;
    f.values = storage.data();
    return f;
  }
  storage.resize(static_cast<std::size_t>(points) * sizeof(double));
  double* dst = reinterpret_cast<double*>(storage.data());
  const int nc = a.components;
  for (std::int64_t k = 0; k < nz; ++k)
  {
    for (std::int64_t j = 0; j < ny; ++j)
    {
      const std::int64_t row = memIndex(j, k);
      for (std::int64_t i = 0; i < nx; ++i)
      {
        const std::int64_t t = (row + i) * nc;
        if (component >= 0)
        {
          *dst++ = scalarValue(a.type, a.data, t + component);
        }
        else
        {
          double s = 0.0;
          for (int q = 0; q < nc; ++q)
          {
            const double v = scalarValue(a.type, a.data, t + q);
            s += v * v;
          }
          *dst++ = std::sqrt(s);
        }
      }
    }
  }
  f.type = ScalarType::Float64;
  f.values = storage.data();
  return f;
}
}
