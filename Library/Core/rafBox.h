// Axis-aligned boxes and the sample-ownership rule of section 3 of the RAF conventions.
#ifndef rafBox_h
#define rafBox_h

#include "rafVec3.h"

namespace raf
{
/// Closed box [lo, hi] per axis.
struct Box
{
  double lo[3] = { 0, 0, 0 };
  double hi[3] = { 0, 0, 0 };
  Vec3 center() const
  {
    return { 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]) };
  }
};

/// The region of space whose samples a block owns: lo <= p < hi per axis, except that the upper
/// face is closed where it lies on the global box's upper face. Deciding from coordinates (not
/// from entry/exit distances) guarantees that no sample on a seam is counted twice or lost.
struct OwnerBox
{
  Box box;
  bool closedHi[3] = { true, true, true };

  /// The whole (serial) domain: closed on every face.
  static OwnerBox whole(const Box& global)
  {
    OwnerBox o;
    o.box = global;
    return o;
  }
  /// One block of a decomposition of `global`.
  static OwnerBox block(const Box& blockBox, const Box& global)
  {
    OwnerBox o;
    o.box = blockBox;
    for (int a = 0; a < 3; ++a)
    {
      o.closedHi[a] = blockBox.hi[a] >= global.hi[a];
    }
    return o;
  }

  bool contains(const Vec3& p) const
  {
    for (int a = 0; a < 3; ++a)
    {
      const double v = p[a];
      if (!(v >= this->box.lo[a]))
      {
        return false;
      }
      if (this->closedHi[a] ? !(v <= this->box.hi[a]) : !(v < this->box.hi[a]))
      {
        return false;
      }
    }
    return true;
  }
};
}

#endif
