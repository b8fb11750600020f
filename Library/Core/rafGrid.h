// A block of a regular grid and trilinear interpolation inside it (section 1 of the conventions).
#ifndef rafGrid_h
#define rafGrid_h

#include "rafBox.h"
#include "rafVec3.h"

#include <cmath>
#include <cstdint>

namespace raf
{
/// Geometry of the points a block holds: point (i, j, k) of `extent` lies at
/// origin + spacing * (i, j, k). Values are stored x fastest.
struct GridGeometry
{
  double origin[3] = { 0, 0, 0 };
  double spacing[3] = { 1, 1, 1 };
  int extent[6] = { 0, 0, 0, 0, 0, 0 };

  int dim(int axis) const { return this->extent[2 * axis + 1] - this->extent[2 * axis] + 1; }
  std::int64_t pointCount() const
  {
    return static_cast<std::int64_t>(this->dim(0)) * this->dim(1) * this->dim(2);
  }
  Box bounds() const
  {
    Box b;
    for (int a = 0; a < 3; ++a)
    {
      b.lo[a] = this->origin[a] + this->spacing[a] * this->extent[2 * a];
      b.hi[a] = this->origin[a] + this->spacing[a] * this->extent[2 * a + 1];
    }
    return b;
  }
};

/// Read-only view of one scalar per point, with trilinear interpolation. T is the stored type; the
/// value is computed in double. Precondition for sample(): p lies inside the grid's bounds (the
/// caller's owner box is inside them), so the clamped cell index is the cell holding p.
template <typename T>
class GridView
{
public:
  GridView(const T* data, const GridGeometry& g)
    : Data(data)
  {
    for (int a = 0; a < 3; ++a)
    {
      this->Dims[a] = g.dim(a);
      this->InvSpacing[a] = 1.0 / g.spacing[a];
      this->Lo[a] = g.origin[a] + g.spacing[a] * g.extent[2 * a];
    }
    this->StrideY = this->Dims[0];
    this->StrideZ = static_cast<std::int64_t>(this->Dims[0]) * this->Dims[1];
  }

  double sample(const Vec3& p) const
  {
    int i[3];
    double f[3];
    for (int a = 0; a < 3; ++a)
    {
      const double u = (p[a] - this->Lo[a]) * this->InvSpacing[a];
      double c = std::floor(u);
      if (c > this->Dims[a] - 2)
      {
        c = this->Dims[a] - 2;
      }
      if (c < 0)
      {
        c = 0;
      }
      i[a] = static_cast<int>(c);
      f[a] = u - c;
    }
    const T* q = this->Data + i[0] + this->StrideY * i[1] + this->StrideZ * i[2];
    const double c000 = q[0], c100 = q[1];
    const double c010 = q[this->StrideY], c110 = q[this->StrideY + 1];
    const double c001 = q[this->StrideZ], c101 = q[this->StrideZ + 1];
    const double c011 = q[this->StrideZ + this->StrideY], c111 = q[this->StrideZ + this->StrideY + 1];
    const double c00 = c000 + f[0] * (c100 - c000);
    const double c10 = c010 + f[0] * (c110 - c010);
    const double c01 = c001 + f[0] * (c101 - c001);
    const double c11 = c011 + f[0] * (c111 - c011);
    const double c0 = c00 + f[1] * (c10 - c00);
    const double c1 = c01 + f[1] * (c11 - c01);
    return c0 + f[2] * (c1 - c0);
  }

private:
  const T* Data;
  int Dims[3];
  double InvSpacing[3];
  double Lo[3];
  std::int64_t StrideY, StrideZ;
};
}

#endif
