/**
 * @class   vtkSMRAFSourceProxy
 * @brief   proxy of the RAF filters that ties their transfer functions to ParaView's colour maps
 *
 * The VTK filters (vtkRayAttenuationFunction, vtkRAFRecolor) take plain VTK transfer functions.
 * This proxy chooses them the way a ParaView user expects, following the integer property
 * `TransferFunctionMode`:
 *
 * - 0, "Color Map Editor": the colour map and opacity function ParaView keeps for the binned
 *   array (what `GetColorTransferFunction(name)` / `GetOpacityTransferFunction(name)` return and
 *   the Color Map Editor edits). A colour map that was never scaled to data is first rescaled to
 *   the bin range, as ParaView does when it first colours by an array. Editing it re-runs the
 *   filter, since the filter proxy is then one of the colour map's consumers.
 * - 1, "Preset": the ParaView preset named by `Preset`, applied to a colour map of this proxy's
 *   own and, when `PresetRange` is 0, rescaled to the bin range, as ParaView's preset dialog
 *   does (1 keeps the preset's own values).
 * - 2, "Explicit": the functions as set on the colour and opacity properties (pvpython). Setting
 *   either property to a function of one's own switches to this mode.
 *
 * The bin range is the custom range when one is used, otherwise the range ParaView reports for
 * the array (the RayAttenuation filter), or the range recorded in the RAF's field data
 * (`raf_range`, the recolour filter). The recolour proxy also turns scalar mapping off in the
 * representations that show its output: the image holds colours, not values.
 */
#ifndef vtkSMRAFSourceProxy_h
#define vtkSMRAFSourceProxy_h

#include "RAFServerManagerModule.h"
#include "vtkSMSourceProxy.h"
#include "vtkSmartPointer.h"

#include <string>

class RAFSERVERMANAGER_EXPORT vtkSMRAFSourceProxy : public vtkSMSourceProxy
{
public:
  static vtkSMRAFSourceProxy* New();
  vtkTypeMacro(vtkSMRAFSourceProxy, vtkSMSourceProxy);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum TransferFunctionModes
  {
    COLOR_MAP_EDITOR = 0,
    PRESET = 1,
    EXPLICIT = 2
  };

  /// Chooses the transfer functions (see the class description) before the properties go to the
  /// filter.
  void UpdateVTKObjects() override;
  void UpdatePipeline() override;
  void UpdatePipeline(double time) override;

  /// The transfer functions the proxy would use now: sets the colour and opacity properties.
  /// Returns false (with an error message) when a named preset does not exist.
  bool ChooseTransferFunctions();

  void SetPropertyModifiedFlag(const char* name, int flag) override;
  void AddConsumer(vtkSMProperty* property, vtkSMProxy* proxy) override;

protected:
  vtkSMRAFSourceProxy();
  ~vtkSMRAFSourceProxy() override;

private:
  vtkSMRAFSourceProxy(const vtkSMRAFSourceProxy&) = delete;
  void operator=(const vtkSMRAFSourceProxy&) = delete;

  bool IsRecolor();
  /// Name of the binned scalar ("" when unknown).
  std::string ArrayName();
  /// The bin range; false when it is not known yet.
  bool BinRange(double range[2]);
  void SetFunctions(vtkSMProxy* color, vtkSMProxy* opacity);

  bool Choosing = false;
  vtkSmartPointer<vtkSMProxy> PresetColors;
  vtkSmartPointer<vtkSMProxy> PresetOpacity;
  std::string AppliedPreset;
  double AppliedRange[2] = { 0.0, 0.0 };
  int AppliedPresetRange = -1;
  vtkSMProxy* ChosenColor = nullptr;   ///< what this proxy set (not owned)
  vtkSMProxy* ChosenOpacity = nullptr; ///< what this proxy set (not owned)
};

#endif
