// Front-to-back order of the blocks of a decomposition (contract section 7): a k-d tree built
// over the blocks' boxes, traversed visiting at each plane the side that holds the eye
// (perspective) or the side the view comes from (parallel).
#ifndef rafVisibilityOrder_h
#define rafVisibilityOrder_h

#include "rafBox.h"
#include "rafCamera.h"

#include <vector>

namespace raf
{
/// Indices of `boxes` front to back for `camera`. Blocks flagged in `empty` hold no samples:
/// they composite as the identity and go last. Throws std::invalid_argument, naming two blocks,
/// when no axis-aligned plane separates the (non-empty) boxes, since no order of such blocks is
/// right for every ray.
std::vector<int> visibilityOrder(
  const std::vector<Box>& boxes, const std::vector<bool>& empty, const CameraSpec& camera);
}

#endif
