"""Colour spaces and preset ranges as ParaView applies them (issue 11, item 2), in pvpython.

Truth is VTK's own ``vtkColorTransferFunction`` (ColorSpace, HSVWrap as ParaView's colour maps
have it) and ParaView's own preset application (``ApplyPreset`` with rescaling). The numpy
evaluation of ``raf.tf`` must agree within 1/255 for every preset the project ships and for a
ParaView preset of each colour space.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from paraview import simple  # noqa: F401  (a session, so that proxies can be made)
from paraview import servermanager as sm
from paraview.modules.vtkRemotingViews import vtkSMTransferFunctionPresets
from vtkmodules.vtkRenderingCore import vtkColorTransferFunction

import raf
from raf import colorspace, tf

ROOT = Path(__file__).resolve().parents[2]
SPACES = {"RGB": 0, "HSV": 1, "Lab": 2, "Diverging": 3}


def shipped_presets():
    out = []
    for path in sorted((ROOT / "Python" / "presets").glob("*.json")):
        t = raf.load_transfer_function(path)
        if t.rgb_points:
            out.append(pytest.param(t, id=path.name))
    for name in tf.colormap_names():
        out.append(pytest.param(tf.TransferFunction(name=name, color_space="RGB",
                                                    rgb_points=tf.colormap(name)), id=name))
    return out


def paraview_preset(space):
    """The first ParaView preset (by its list order) interpolated in ``space``."""
    presets = vtkSMTransferFunctionPresets.GetInstance()
    for i in range(presets.GetNumberOfPresets()):
        doc = json.loads(presets.GetPresetAsString(i))
        if doc.get("ColorSpace", "RGB") == space and len(doc.get("RGBPoints", [])) >= 8 \
                and not doc.get("IndexedColors"):
            flat = doc["RGBPoints"]
            return tf.TransferFunction(name=doc["Name"], color_space=space,
                                       rgb_points=[tuple(flat[j:j + 4])
                                                   for j in range(0, len(flat), 4)],
                                       hsv_wrap=bool(doc.get("HSVWrap", False)))
    pytest.skip("ParaView ships no preset in colour space %s" % space)


def vtk_colors(t, values):
    ctf = vtkColorTransferFunction()
    ctf.SetColorSpace(SPACES[t.color_space])
    ctf.SetHSVWrap(1 if t.hsv_wrap else 0)
    ctf.AllowDuplicateScalarsOn()  # as ParaView's colour maps
    for x, r, g, b in t.rgb_points:
        ctf.AddRGBPoint(x, r, g, b)
    out = np.empty((len(values), 3))
    rgb = [0.0, 0.0, 0.0]
    for i, v in enumerate(values):
        ctf.GetColor(float(v), rgb)
        out[i] = rgb
    return out


def sample_values(t):
    x = np.array([p[0] for p in t.rgb_points])
    lo, hi = x[0], x[-1]
    span = hi - lo if hi > lo else 1.0
    return np.concatenate([np.linspace(lo - 0.1 * span, hi + 0.1 * span, 2001), x])


def check_against_vtk(t):
    v = sample_values(t)
    diff = np.abs(t.color(v) - vtk_colors(t, v)).max()
    assert diff <= 1.0 / 255.0, "%s (%s): %g" % (t.name, t.color_space, diff)
    return diff


@pytest.mark.parametrize("preset", shipped_presets())
def test_every_shipped_preset_interpolates_as_vtk(preset):
    check_against_vtk(preset)


@pytest.mark.parametrize("space", list(SPACES))
def test_a_paraview_preset_of_each_colour_space_interpolates_as_vtk(space):
    t = paraview_preset(space)
    check_against_vtk(t)
    # The wrapped hue path too (a preset may ask for it).
    if space == "HSV":
        check_against_vtk(tf.TransferFunction(name=t.name, color_space="HSV",
                                              rgb_points=t.rgb_points, hsv_wrap=True))


def test_unsupported_colour_space_is_refused(tmp_path):
    p = tmp_path / "step.json"
    p.write_text(json.dumps({"ColorSpace": "Step", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}))
    with pytest.raises(raf.RafError, match="Step"):
        raf.load_transfer_function(p)


@pytest.mark.parametrize("name", ["Cool to Warm", "Viridis (matplotlib)", "Black-Body Radiation"])
def test_preset_rescaled_as_paraview_rescales_it(name):
    lut = sm.rendering.PVLookupTable()
    lut.ApplyPreset(name, False)
    own = np.reshape(lut.RGBPoints, (-1, 4))
    lut.RescaleTransferFunction(37.5, 276.25)
    want = np.reshape(lut.RGBPoints, (-1, 4))
    t = tf.TransferFunction(name=name, color_space=colorspace.check_space(
        {0: "RGB", 1: "HSV", 2: "Lab", 3: "Diverging"}[lut.GetClientSideObject().GetColorSpace()]),
        rgb_points=[tuple(p) for p in own])
    got = np.array(t.for_range((37.5, 276.25)).rgb_points)
    assert np.abs(got - want).max() < 1e-9
    # ... and "preset" keeps the preset's own values.
    assert np.array_equal(np.array(t.for_range((37.5, 276.25), "preset").rgb_points), own)
    # Bin colours from the rescaled preset are VTK's colours of ParaView's rescaled map.
    centers = raf.bin_centers(12, (37.5, 276.25))
    plain = vtkColorTransferFunction()
    plain.DeepCopy(lut.GetClientSideObject())
    rgb = [0.0, 0.0, 0.0]
    ref = []
    for c in centers:
        plain.GetColor(float(c), rgb)
        ref.append(list(rgb))
    assert np.abs(raf.sample_colors(t, 12, (37.5, 276.25)) - np.array(ref)).max() <= 1 / 255
