#include "rafVisibilityOrder.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace raf
{
namespace
{
struct Builder
{
  const std::vector<Box>& boxes;
  const CameraSpec& camera;
  Vec3 direction;
  std::vector<int> order;

  // Finds a plane (axis, coordinate) with every box entirely on one side and both sides
  // non-empty; candidates are the boxes' own faces. Sorting by lo makes the scan O(n log n).
  bool split(std::vector<int>& ids, int& axis, double& plane, std::vector<int>& low,
    std::vector<int>& high) const
  {
    for (int a = 0; a < 3; ++a)
    {
      std::vector<int> sorted = ids;
      std::sort(sorted.begin(), sorted.end(),
        [&](int l, int r) { return this->boxes[l].lo[a] < this->boxes[r].lo[a]; });
      double reach = this->boxes[sorted[0]].hi[a];
      for (std::size_t i = 1; i < sorted.size(); ++i)
      {
        const Box& b = this->boxes[sorted[i]];
        if (b.lo[a] >= reach)
        {
          axis = a;
          plane = b.lo[a];
          low.assign(sorted.begin(), sorted.begin() + static_cast<long>(i));
          high.assign(sorted.begin() + static_cast<long>(i), sorted.end());
          return true;
        }
        reach = std::max(reach, b.hi[a]);
      }
    }
    return false;
  }

  void visit(std::vector<int> ids)
  {
    if (ids.size() == 1)
    {
      this->order.push_back(ids[0]);
      return;
    }
    int axis = 0;
    double plane = 0.0;
    std::vector<int> low, high;
    if (!this->split(ids, axis, plane, low, high))
    {
      std::ostringstream msg;
      msg << "the blocks of ranks";
      for (std::size_t i = 0; i < ids.size() && i < 8; ++i)
      {
        msg << " " << ids[i];
      }
      msg << (ids.size() > 8 ? " ..." : "")
          << " overlap so that no axis-aligned plane separates them: no front-to-back order "
             "exists for all rays (use a k-d or regular block decomposition)";
      throw std::invalid_argument(msg.str());
    }
    // The side the rays come from goes first.
    const bool lowFirst = this->camera.parallelProjection ? this->direction[axis] >= 0.0
                                                          : this->camera.position[axis] < plane;
    this->visit(lowFirst ? low : high);
    this->visit(lowFirst ? high : low);
  }
};
}

std::vector<int> visibilityOrder(
  const std::vector<Box>& boxes, const std::vector<bool>& empty, const CameraSpec& camera)
{
  if (empty.size() != boxes.size())
  {
    throw std::invalid_argument("visibilityOrder: one empty flag per box is needed");
  }
  Builder b{ boxes, camera, normalize(camera.focalPoint - camera.position), {} };
  std::vector<int> full, none;
  for (std::size_t i = 0; i < boxes.size(); ++i)
  {
    (empty[i] ? none : full).push_back(static_cast<int>(i));
  }
  if (!full.empty())
  {
    b.visit(full);
  }
  b.order.insert(b.order.end(), none.begin(), none.end());
  return b.order;
}
}
