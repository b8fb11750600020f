/**
 * How a RAF image presents itself in a ParaView view (the RayAttenuation filter, the store
 * reader and, through them, the recolour filter): where the image lies in world space, and its
 * helper arrays kept out of the colour-by list.
 *
 * - Placement: the W x H image is laid in the plane z = focal point z, centred on the focal
 *   point, with square pixels as wide as the camera's view at the focal distance. For the
 *   default view (ParaView's reset camera looking down -z) the image covers exactly the part of
 *   the volume it shows, so it appears where the volume was, in the view the user already has,
 *   without Reset Camera. Pixel (i, j) stays point (i, j) of the image: only origin and spacing
 *   change, which no reader of the arrays uses.
 * - Helper arrays: the field data named `raf_*` (bin range, camera, timings...) carry
 *   vtkAbstractArray::GUI_HIDE, which ParaView's array lists honour; the arrays stay in the
 *   data for writers, the recolour filter and Python.
 */
#ifndef vtkRAFOutputPresentation_h
#define vtkRAFOutputPresentation_h

#include "vtkAbstractArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"

#include <cmath>
#include <cstring>

/// Marks every `raf_*` array of `fd` hidden from ParaView's array lists.
inline void vtkRAFHideHelperArrays(vtkFieldData* fd)
{
  for (int i = 0; fd && i < fd->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* a = fd->GetAbstractArray(i);
    if (a && a->GetName() && std::strncmp(a->GetName(), "raf_", 4) == 0)
    {
      a->GetInformation()->Set(vtkAbstractArray::GUI_HIDE(), 1);
    }
  }
}

/// Origin and spacing of a W x H RAF image rendered with `camera` (the 12 values of the
/// `raf_camera` field: position, focal point, view up, view angle, parallel flag, parallel
/// scale). Falls back to origin 0, spacing 1 for a camera that gives no finite size.
inline void vtkRAFPlaceImage(const double camera[12], int W, int H, double origin[3],
  double spacing[3])
{
  origin[0] = origin[1] = origin[2] = 0.0;
  spacing[0] = spacing[1] = spacing[2] = 1.0;
  if (!camera || W < 1 || H < 1)
  {
    return;
  }
  const double dx = camera[0] - camera[3], dy = camera[1] - camera[4], dz = camera[2] - camera[5];
  const double distance = std::sqrt(dx * dx + dy * dy + dz * dz);
  const double pi = 3.14159265358979323846;
  const double height = camera[10] != 0.0 ? 2.0 * camera[11]
                                          : 2.0 * distance * std::tan(camera[9] * pi / 360.0);
  const double s = height / H;
  if (!(std::isfinite(s) && s > 0.0) || !std::isfinite(camera[3]) ||
    !std::isfinite(camera[4]) || !std::isfinite(camera[5]))
  {
    return;
  }
  spacing[0] = spacing[1] = spacing[2] = s;
  origin[0] = camera[3] - 0.5 * (W - 1) * s;
  origin[1] = camera[4] - 0.5 * (H - 1) * s;
  origin[2] = camera[5];
}

#endif
