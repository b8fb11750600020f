"""Transfer functions from ParaView (issue 11, items 1 and 2) in pvpython.

The RayAttenuation filter follows the colour map and opacity function ParaView keeps for its
array (what the Color Map Editor edits), a named preset rescaled to the bin range as ParaView's
preset dialog does (or with its own values), or functions set explicitly. Truth: the RAF
reconstruction with bin colours taken from VTK's own evaluation of the same function
(``vtkColorTransferFunction.GetColor``) equals the ground-truth DVR with per-bin colours
(contract section 8), and the opacity the filter reports is the function's.
"""

import numpy as np
import pytest

from paraview import servermanager as sm
from paraview import simple
from vtkmodules.vtkRenderingCore import vtkColorTransferFunction

import raf
from raf import pvsupport

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
NS = globals()
BINS = 8


def source():
    return simple.Wavelet(WholeExtent=[-6, 6, -6, 6, -6, 6])


def new_filter(src, **props):
    return NS["RayAttenuationFunction"](Input=src, Scalars=["POINTS", "RTData"],
                                         NumberOfBins=BINS, ImageSize=[24, 20], **props)


def bin_colours_of(ctf, bins, rng):
    """VTK's own colours at the bin centres."""
    out = []
    for c in raf.bin_centers(bins, rng):
        rgb = [0.0, 0.0, 0.0]
        ctf.GetColor(float(c), rgb)
        out.append(rgb)
    return np.array(out)


def check_dvr_uses(f, ctf):
    """DVR with per-bin colours of ``f`` equals the RAF of the same settings recoloured with
    VTK's evaluation of ``ctf`` at the bin centres (the continuous function: ParaView's colour
    maps are copied into a plain vtkColorTransferFunction, not discretized)."""
    plain = vtkColorTransferFunction()
    plain.DeepCopy(ctf)
    ctf = plain
    f.OutputMode = 0
    ra = pvsupport.fetch_result(f)
    f.OutputMode = 1
    f.PerBinColors = 1
    rd = pvsupport.fetch_result(f)
    colours = bin_colours_of(ctf, BINS, ra["meta"]["range"])
    recon = np.einsum("hwk,kc->hwc", ra["attenuation"].astype(np.float64), colours)
    assert np.abs(recon - rd["rgb"]).max() < 1e-4
    return ra, rd


def test_default_follows_the_colour_map_editor_and_re_runs_after_an_edit():
    src = source()
    f = new_filter(src)
    assert f.TransferFunctionMode == "Color Map Editor"
    lut = simple.GetColorTransferFunction("RTData")
    lut.ApplyPreset("Cool to Warm", True)
    sof = simple.GetOpacityTransferFunction("RTData")
    f.UpdatePipeline()
    assert f.ColorFunction.SMProxy is lut.SMProxy
    assert f.OpacityFunction.SMProxy is sof.SMProxy
    # A colour map never scaled to data is scaled to the bins, as ParaView does when it first
    # colours by the array.
    rng = src.PointData["RTData"].GetRange()
    assert lut.RGBPoints[0] == pytest.approx(rng[0]) and lut.RGBPoints[-4] == pytest.approx(rng[1])
    ra, rd = check_dvr_uses(f, lut.GetClientSideObject())
    assert not np.allclose(rd["rgb"], rd["rgb"].mean(axis=2, keepdims=True)), "grey: not the map"
    assert ra["meta"]["opacity"] == [[p[0], p[1]] for p in np.reshape(sof.Points, (-1, 4))]

    # Edit in the "Color Map Editor" (the same proxies): the filter re-runs with the new map.
    lut.ApplyPreset("Inferno (matplotlib)", True)
    sof.Points = [rng[0], 0.0, 0.5, 0.0, rng[1], 0.4, 0.5, 0.0]
    _, rd2 = check_dvr_uses(f, lut.GetClientSideObject())
    assert np.abs(rd2["rgb"] - rd["rgb"]).max() > 0.01
    assert pvsupport.fetch_result(f)["meta"]["opacity"][-1] == [rng[1], 0.4]


def test_explicit_functions_from_python_are_used_as_given():
    src = source()
    f = new_filter(src)
    ctf = sm.rendering.PVLookupTable(ColorSpace="RGB",
                                     RGBPoints=[40, 1, 0, 0, 160, 0, 1, 0, 280, 0, 0, 1])
    f.ColorFunction = ctf
    assert f.TransferFunctionMode == "Explicit"
    check_dvr_uses(f, ctf.GetClientSideObject())


def test_without_any_colour_function_dvr_is_never_white_by_accident():
    f = new_filter(source(), OutputMode=1)
    rd = pvsupport.fetch_result(f)
    assert np.ptp(rd["rgb"] / np.maximum(rd["rgb"].sum(axis=2, keepdims=True), 1e-9)) > 0.05


def preset_ctf(name, rng=None):
    """A vtkColorTransferFunction with ParaView's preset ``name``, rescaled by hand to ``rng``."""
    lut = sm.rendering.PVLookupTable()
    lut.ApplyPreset(name, False)
    pts = np.reshape(lut.RGBPoints, (-1, 4)).copy()
    if rng is not None:
        x0, x1 = pts[0, 0], pts[-1, 0]
        pts[:, 0] = rng[0] + (pts[:, 0] - x0) * (rng[1] - rng[0]) / (x1 - x0)
    ctf = vtkColorTransferFunction()
    ctf.SetColorSpace(lut.GetClientSideObject().GetColorSpace())
    ctf.SetHSVWrap(0)
    for x, r, g, b in pts:
        ctf.AddRGBPoint(x, r, g, b)
    return ctf


@pytest.mark.parametrize("custom", [None, (60.0, 250.0)])
def test_preset_is_rescaled_to_the_bin_range_by_default(custom):
    src = source()
    f = new_filter(src, TransferFunctionMode="Preset", Preset="Viridis (matplotlib)")
    if custom:
        f.UseCustomRange = 1
        f.ScalarRange = list(custom)
    rng = custom or src.PointData["RTData"].GetRange()
    ra, _ = check_dvr_uses(f, preset_ctf("Viridis (matplotlib)", rng))
    assert ra["meta"]["range"] == pytest.approx(list(rng))
    # Viridis has no opacity points: a linear ramp over the bins, as without a function.
    assert np.ravel(ra["meta"]["opacity"]) == pytest.approx([rng[0], 0.0, rng[1], 1.0])


def test_preset_with_its_own_values_is_not_rescaled():
    src = source()
    f = new_filter(src, TransferFunctionMode="Preset", Preset="Cool to Warm", PresetRange=1)
    # Cool to Warm is written on [0, 1]: every RTData value (37..277) lies above it.
    ra, rd = check_dvr_uses(f, preset_ctf("Cool to Warm"))
    assert np.ravel(ra["meta"]["opacity"]) == pytest.approx([0.0, 0.0, 1.0, 1.0])
