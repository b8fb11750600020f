#include "vtkSMRAFSourceProxy.h"

#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPVArrayInformation.h"
#include "vtkPVDataInformation.h"
#include "vtkPVDataSetAttributesInformation.h"
#include "vtkDataSetAttributes.h"
#include "vtkSMInputProperty.h"
#include "vtkSMProperty.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMSessionProxyManager.h"
#include "vtkSMTransferFunctionManager.h"
#include "vtkSMTransferFunctionPresets.h"
#include "vtkSMTransferFunctionProxy.h"

#include <algorithm>
#include <cmath>
#include <cstring>

vtkStandardNewMacro(vtkSMRAFSourceProxy);

namespace
{
const char* colorProperty(bool recolor)
{
  return recolor ? "LookupTable" : "ColorFunction";
}

int intProperty(vtkSMProxy* p, const char* name, int fallback)
{
  return p->GetProperty(name) ? vtkSMPropertyHelper(p, name).GetAsInt() : fallback;
}

/// A piecewise function that rises linearly from 0 to 1 over [lo, hi] (ParaView's default).
void setRamp(vtkSMProxy* opacity, double lo, double hi)
{
  const double points[8] = { lo, 0.0, 0.5, 0.0, hi, 1.0, 0.5, 0.0 };
  vtkSMPropertyHelper(opacity, "Points").Set(points, 8);
  opacity->UpdateVTKObjects();
}

/// Range of the first and last control points of a colour map or opacity function.
bool nodeRange(vtkSMProxy* f, const char* property, int stride, double range[2])
{
  vtkSMPropertyHelper h(f, property);
  const unsigned int n = h.GetNumberOfElements();
  if (n < static_cast<unsigned int>(stride))
  {
    return false;
  }
  range[0] = h.GetAsDouble(0);
  range[1] = h.GetAsDouble(n - stride);
  return true;
}
}

vtkSMRAFSourceProxy::vtkSMRAFSourceProxy() = default;
vtkSMRAFSourceProxy::~vtkSMRAFSourceProxy() = default;

bool vtkSMRAFSourceProxy::IsRecolor()
{
  return this->GetProperty("LookupTable") != nullptr;
}

std::string vtkSMRAFSourceProxy::ArrayName()
{
  if (this->IsRecolor())
  {
    // The recolour filter: the array its input RAF was computed from, when the input is the
    // RayAttenuation filter, else the name given.
    if (this->GetProperty("ColorMapArrayName"))
    {
      const char* given = vtkSMPropertyHelper(this, "ColorMapArrayName").GetAsString();
      if (given && *given)
      {
        return given;
      }
    }
    vtkSMProxy* input = vtkSMPropertyHelper(this, "Input", true).GetAsProxy();
    if (auto* raf = vtkSMRAFSourceProxy::SafeDownCast(input))
    {
      return raf->IsRecolor() ? std::string() : raf->ArrayName();
    }
    return std::string();
  }
  vtkSMPropertyHelper scalars(this, "SelectInputScalars");
  const char* name = scalars.GetNumberOfElements() >= 5 ? scalars.GetAsString(4) : nullptr;
  if (name && *name)
  {
    return name;
  }
  // Nothing selected: the filter bins the active point scalars.
  auto* input = vtkSMSourceProxy::SafeDownCast(vtkSMPropertyHelper(this, "Input", true).GetAsProxy());
  if (!input)
  {
    return std::string();
  }
  const int port = vtkSMPropertyHelper(this, "Input").GetOutputPort();
  vtkPVDataInformation* info = input->GetDataInformation(port);
  vtkPVArrayInformation* a = info
    ? info->GetPointDataInformation()->GetAttributeInformation(vtkDataSetAttributes::SCALARS)
    : nullptr;
  return a && a->GetName() ? a->GetName() : std::string();
}

bool vtkSMRAFSourceProxy::BinRange(double range[2])
{
  if (intProperty(this, "UseCustomRange", 0))
  {
    vtkSMPropertyHelper(this, "ScalarRange").Get(range, 2);
    return range[0] < range[1];
  }
  auto* input = vtkSMSourceProxy::SafeDownCast(vtkSMPropertyHelper(this, "Input", true).GetAsProxy());
  if (!input)
  {
    return false;
  }
  const int port = vtkSMPropertyHelper(this, "Input").GetOutputPort();
  vtkPVDataInformation* info = input->GetDataInformation(port);
  if (!info)
  {
    return false;
  }
  if (this->IsRecolor())
  {
    // The range the RAF was binned with, from its field data.
    // (ParaView may report the one tuple of two values as one component spanning both.)
    vtkPVArrayInformation* a = info->GetFieldDataInformation()->GetArrayInformation("raf_range");
    if (!a || a->GetNumberOfComponents() < 1)
    {
      return false;
    }
    range[0] = a->GetComponentRange(0)[0];
    range[1] = a->GetComponentRange(a->GetNumberOfComponents() - 1)[1];
    return range[0] < range[1];
  }
  const std::string name = this->ArrayName();
  vtkPVArrayInformation* a =
    name.empty() ? nullptr : info->GetPointDataInformation()->GetArrayInformation(name.c_str());
  if (!a)
  {
    return false;
  }
  const int nc = a->GetNumberOfComponents();
  int component = intProperty(this, "Component", 0);
  // One component: that one; several: the chosen one, or the magnitude (-1 for ParaView's
  // array information), which the combo numbers after the components (nc) and -1 also means.
  if (nc == 1)
  {
    component = 0;
  }
  else if (component < 0 || component >= nc)
  {
    component = -1;
  }
  a->GetComponentRange(component, range);
  if (!(range[0] <= range[1]) || !std::isfinite(range[0]) || !std::isfinite(range[1]))
  {
    return false;
  }
  if (range[0] == range[1])
  {
    // A constant field: the filter widens its range to [v - 0.5, v + 0.5] (conventions item 1).
    range[0] -= 0.5;
    range[1] += 0.5;
  }
  return true;
}

void vtkSMRAFSourceProxy::SetFunctions(vtkSMProxy* color, vtkSMProxy* opacity)
{
  const bool recolor = this->IsRecolor();
  this->Choosing = true;
  vtkSMPropertyHelper c(this, colorProperty(recolor));
  if (c.GetAsProxy() != color)
  {
    c.Set(color);
  }
  this->ChosenColor = color;
  // The recolour filter takes a new opacity function only when asked to modulate with one, and
  // keeps one the user gave it, except in Color Map Editor mode, where it follows the map's.
  bool wantsOpacity = !recolor || intProperty(this, "OpacityModulation", 0) == 2;
  if (recolor && wantsOpacity && intProperty(this, "TransferFunctionMode", 0) != COLOR_MAP_EDITOR)
  {
    vtkSMProxy* current = vtkSMPropertyHelper(this, "OpacityFunction").GetAsProxy();
    wantsOpacity = !current || current == this->ChosenOpacity;
  }
  if (wantsOpacity)
  {
    vtkSMPropertyHelper o(this, "OpacityFunction");
    if (o.GetAsProxy() != opacity)
    {
      o.Set(opacity);
    }
    this->ChosenOpacity = opacity;
  }
  this->Choosing = false;
}

bool vtkSMRAFSourceProxy::ChooseTransferFunctions()
{
  const int mode = intProperty(this, "TransferFunctionMode", EXPLICIT);
  if (this->Choosing)
  {
    return true;
  }
  if (mode == EXPLICIT)
  {
    // Explicit means the user's functions only: drop those this proxy chose in another mode.
    this->Choosing = true;
    const char* names[2] = { colorProperty(this->IsRecolor()), "OpacityFunction" };
    vtkSMProxy* chosen[2] = { this->ChosenColor, this->ChosenOpacity };
    for (int i = 0; i < 2; ++i)
    {
      if (chosen[i] && this->GetProperty(names[i]) &&
        vtkSMPropertyHelper(this, names[i]).GetAsProxy() == chosen[i])
      {
        vtkSMPropertyHelper(this, names[i]).RemoveAllValues();
      }
    }
    this->ChosenColor = this->ChosenOpacity = nullptr;
    this->Choosing = false;
    return true;
  }
  vtkSMSessionProxyManager* pxm = this->GetSessionProxyManager();
  double range[2];
  const bool haveRange = this->BinRange(range);
  if (mode == COLOR_MAP_EDITOR)
  {
    const std::string name = this->ArrayName();
    if ((name.empty() && !this->IsRecolor()) || !pxm)
    {
      return true; // nothing to link to yet (no input array): the filter's defaults apply
    }
  }
  if (mode == COLOR_MAP_EDITOR && !this->ArrayName().empty())
  {
    const std::string name = this->ArrayName();
    vtkNew<vtkSMTransferFunctionManager> manager;
    vtkSMProxy* lut = manager->GetColorTransferFunction(name.c_str(), pxm);
    vtkSMProxy* sof = manager->GetOpacityTransferFunction(name.c_str(), pxm);
    if (lut && haveRange && intProperty(lut, "ScalarRangeInitialized", 1) == 0)
    {
      // Never scaled to data: scale it to the bins, as ParaView does when it first colours by
      // the array.
      vtkSMTransferFunctionProxy::RescaleTransferFunction(lut, range[0], range[1], false);
      if (sof)
      {
        vtkSMTransferFunctionProxy::RescaleTransferFunction(sof, range[0], range[1], false);
      }
      vtkSMPropertyHelper(lut, "ScalarRangeInitialized").Set(1);
      lut->UpdateVTKObjects();
    }
    this->SetFunctions(lut, sof);
    return true;
  }

  // PRESET (also the recolour filter's choice when no array names a colour map)
  const char* preset =
    this->GetProperty("Preset") ? vtkSMPropertyHelper(this, "Preset").GetAsString() : nullptr;
  if (!preset || !*preset)
  {
    vtkErrorMacro(<< this->GetXMLLabel() << ": TransferFunctionMode is Preset but no Preset is named");
    return false;
  }
  vtkSMTransferFunctionPresets* presets = vtkSMTransferFunctionPresets::GetInstance();
  if (!presets->HasPreset(preset))
  {
    vtkErrorMacro(<< this->GetXMLLabel() << ": ParaView has no colour map preset named '"
                  << preset << "' (see the preset dialog of the Color Map Editor)");
    return false;
  }
  if (!this->PresetColors)
  {
    this->PresetColors.TakeReference(pxm->NewProxy("lookup_tables", "PVLookupTable"));
    this->PresetOpacity.TakeReference(pxm->NewProxy("piecewise_functions", "PiecewiseFunction"));
    this->PresetColors->SetLocation(this->GetLocation());
    this->PresetOpacity->SetLocation(this->GetLocation());
    vtkSMPropertyHelper(this->PresetColors, "ScalarOpacityFunction").Set(this->PresetOpacity);
    this->PresetColors->UpdateVTKObjects();
    this->PresetOpacity->UpdateVTKObjects();
  }
  const int presetRange = intProperty(this, "PresetRange", 0);
  const bool changed = this->AppliedPreset != preset || this->AppliedPresetRange != presetRange ||
    (presetRange == 0 && haveRange &&
      (this->AppliedRange[0] != range[0] || this->AppliedRange[1] != range[1]));
  if (changed)
  {
    // The preset's own values first, then (by default) stretched onto the bins.
    vtkSMTransferFunctionProxy::ApplyPreset(this->PresetColors, preset, false);
    double own[2] = { 0.0, 1.0 };
    nodeRange(this->PresetColors, "RGBPoints", 4, own);
    int index = -1;
    presets->GetFirstPresetWithName(preset, index);
    if (index < 0 || !presets->GetPresetHasOpacities(static_cast<unsigned int>(index)))
    {
      setRamp(this->PresetOpacity, own[0], own[1]);
    }
    else
    {
      vtkSMTransferFunctionProxy::ApplyPreset(this->PresetOpacity, preset, false);
    }
    if (presetRange == 0 && haveRange)
    {
      vtkSMTransferFunctionProxy::RescaleTransferFunction(this->PresetColors, range[0], range[1], false);
      vtkSMTransferFunctionProxy::RescaleTransferFunction(this->PresetOpacity, range[0], range[1], false);
      this->AppliedRange[0] = range[0];
      this->AppliedRange[1] = range[1];
    }
    this->PresetColors->UpdateVTKObjects();
    this->PresetOpacity->UpdateVTKObjects();
    this->AppliedPreset = preset;
    this->AppliedPresetRange = presetRange;
  }
  this->SetFunctions(this->PresetColors, this->PresetOpacity);
  return true;
}

void vtkSMRAFSourceProxy::UpdateVTKObjects()
{
  this->ChooseTransferFunctions();
  this->Superclass::UpdateVTKObjects();
}

void vtkSMRAFSourceProxy::UpdatePipeline()
{
  // The bin range comes from the input's data information: bring the input up to date first.
  if (auto* input =
        vtkSMSourceProxy::SafeDownCast(vtkSMPropertyHelper(this, "Input", true).GetAsProxy()))
  {
    input->UpdatePipeline();
  }
  this->ChooseTransferFunctions();
  this->Superclass::UpdateVTKObjects();
  this->Superclass::UpdatePipeline();
}

void vtkSMRAFSourceProxy::UpdatePipeline(double time)
{
  if (auto* input =
        vtkSMSourceProxy::SafeDownCast(vtkSMPropertyHelper(this, "Input", true).GetAsProxy()))
  {
    input->UpdatePipeline(time);
  }
  this->ChooseTransferFunctions();
  this->Superclass::UpdateVTKObjects();
  this->Superclass::UpdatePipeline(time);
}

void vtkSMRAFSourceProxy::SetPropertyModifiedFlag(const char* name, int flag)
{
  this->Superclass::SetPropertyModifiedFlag(name, flag);
  if (this->Choosing || !flag || !name)
  {
    return;
  }
  const bool recolor = this->IsRecolor();
  const bool isColor = std::strcmp(name, colorProperty(recolor)) == 0;
  // (The recolour filter's opacity function is a modulation of its own, not a colour choice.)
  const bool isOpacity = !recolor && std::strcmp(name, "OpacityFunction") == 0;
  if (!isColor && !isOpacity)
  {
    return;
  }
  // A function of the user's own (pvpython: f.ColorFunction = GetColorTransferFunction(...)) is
  // used as given; the proxy's own choices and a reset to none are not a choice of the user.
  vtkSMProxy* value = vtkSMPropertyHelper(this, name).GetAsProxy();
  if (!value || value == (isColor ? this->ChosenColor : this->ChosenOpacity))
  {
    return;
  }
  if (this->GetProperty("TransferFunctionMode") &&
    vtkSMPropertyHelper(this, "TransferFunctionMode").GetAsInt() != EXPLICIT)
  {
    this->Choosing = true;
    vtkSMPropertyHelper(this, "TransferFunctionMode").Set(EXPLICIT);
    this->Choosing = false;
  }
}

void vtkSMRAFSourceProxy::AddConsumer(vtkSMProperty* property, vtkSMProxy* proxy)
{
  this->Superclass::AddConsumer(property, proxy);
  // The recoloured image holds colours: a representation of it shows them directly instead of
  // mapping them through a colour map (what "Map Scalars" off means).
  if (this->IsRecolor() && proxy && property && vtkSMInputProperty::SafeDownCast(property) &&
    proxy->GetProperty("MapScalars"))
  {
    vtkSMPropertyHelper(proxy, "MapScalars").Set(0);
    proxy->UpdateProperty("MapScalars");
  }
}

void vtkSMRAFSourceProxy::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "AppliedPreset: " << this->AppliedPreset << "\n";
  os << indent << "AppliedRange: " << this->AppliedRange[0] << " " << this->AppliedRange[1] << "\n";
}
