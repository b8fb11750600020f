"""Transfer functions: ParaView preset parsing, named colour maps, bin centres, bin colours."""

import json
import warnings

import numpy as np
import pytest

import raf
from conftest import PYTHON_DIR

PRESET = {
    "Name": "test",
    "ColorSpace": "RGB",
    "RGBPoints": [-1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.0],
    "Points": [-1.0, 0.0, 0.5, 0.0, 0.0, 0.8, 0.5, 0.0, 1.0, 0.2, 0.5, 0.0],
}


def _write(tmp_path, doc, name="tf.json"):
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


@pytest.mark.parametrize("wrap", [False, True])
def test_load_preset_object_or_list(tmp_path, wrap):
    tf = raf.load_transfer_function(_write(tmp_path, [PRESET] if wrap else PRESET))
    assert tf.name == "test" and tf.color_space == "RGB"
    assert tf.rgb_points == [(-1.0, 0.0, 0.0, 0.0), (1.0, 1.0, 0.5, 0.0)]
    assert tf.opacity_points == [(-1.0, 0.0), (0.0, 0.8), (1.0, 0.2)]
    assert tf.opacity_nodes[1] == (0.0, 0.8, 0.5, 0.0)
    np.testing.assert_allclose(tf.color([-2.0, 0.0, 0.5]), [[0, 0, 0], [0.5, 0.25, 0], [0.75, 0.375, 0]])
    np.testing.assert_allclose(tf.opacity([-1.0, -0.5, 0.5, 3.0]), [0.0, 0.4, 0.5, 0.2])


def test_opacity_only_preset(tmp_path):
    tf = raf.load_transfer_function(_write(tmp_path, {"Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}))
    assert tf.rgb_points == [] and tf.opacity_points == [(0, 0), (1, 1)]
    with pytest.raises(raf.RafError, match="no 'RGBPoints'"):
        raf.sample_colors(tf, 4, (0, 1))


@pytest.mark.parametrize("doc, message", [
    ("{ this is not json", "not valid JSON"),
    ("[]", "the preset list is empty"),
    ("42", "expected a preset object"),
    ({"Name": "x"}, "neither 'RGBPoints' nor 'Points'"),
    ({"RGBPoints": [0, 0, 0, 0, 1, 1, 1]}, "'RGBPoints' has 7 numbers, not a multiple of 4"),
    ({"Points": [0, 0, 0.5, 0, 1, 1]}, "'Points' has 6 numbers, not a multiple of 4"),
    ({"RGBPoints": "0 0 0 0"}, "'RGBPoints' must be a non-empty list"),
    ({"RGBPoints": []}, "'RGBPoints' must be a non-empty list"),
    ('{"RGBPoints": [0, 0, 0, 0, NaN, 1, 1, 1]}', "finite numbers only; element 4 is nan"),
    ('{"RGBPoints": [0, 0, 0, 0, 1, Infinity, 1, 1]}', "finite numbers only; element 5 is inf"),
    ({"RGBPoints": [0, 0, 0, 0, "1", 1, 1, 1]}, "finite numbers only; element 4 is '1'"),
    ({"RGBPoints": [1, 0, 0, 0, 0, 1, 1, 1]}, "'RGBPoints' is not sorted by x: point 1 has 0"),
    ({"Points": [0, 0, 0.5, 0, 2, 0, 0.5, 0, 1, 1, 0.5, 0]}, "'Points' is not sorted by x: point 2"),
    ({"RGBPoints": [0, 0, 0, 0, 1, 1.5, 1, 1]}, "point 1: r, g, b must lie in \\[0, 1\\]"),
    ({"RGBPoints": [0, 0, 0, 0], "Name": 3}, "'Name' and 'ColorSpace' must be strings"),
])
def test_malformed_presets(tmp_path, doc, message):
    path = _write(tmp_path, doc)
    with pytest.raises(raf.RafError, match=message) as info:
        raf.load_transfer_function(path)
    assert str(path) in str(info.value)


def test_missing_preset_file(tmp_path):
    with pytest.raises(raf.RafError, match="file not found"):
        raf.load_transfer_function(tmp_path / "nope.json")


def test_midpoint_and_sharpness_are_warned_about(tmp_path):
    path = _write(tmp_path, {"Points": [0, 0, 0.3, 0, 1, 1, 0.5, 0.2]})
    with pytest.warns(UserWarning, match="midpoint != 0.5 or sharpness != 0"):
        raf.load_transfer_function(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        raf.load_transfer_function(_write(tmp_path, PRESET, "plain.json"))


def test_colour_space_is_honoured(tmp_path):
    """Between blue and red, Diverging passes through (near) white, HSV (no wrap) through a
    saturated magenta, RGB through a dull purple. (The comparison with VTK's own class is Testing/paraview/test_colorspace.py.)"""
    doc = dict(PRESET, RGBPoints=[-1.0, 0.23, 0.299, 0.754, 1.0, 0.706, 0.016, 0.15])
    mid = {}
    for space in ("RGB", "HSV", "Lab", "Diverging"):
        path = _write(tmp_path, dict(doc, ColorSpace=space), space + ".json")
        mid[space] = raf.sample_colors(str(path), 1, (-1.0, 1.0))[0]
    np.testing.assert_allclose(mid["RGB"], [0.468, 0.1575, 0.452])
    assert mid["Diverging"].min() > 0.8
    hsv = raf.colorspace.rgb_to_hsv(mid["HSV"])
    assert 0.75 < hsv[0] < 0.9 and hsv[1] > raf.colorspace.rgb_to_hsv(mid["RGB"])[1]
    assert not np.allclose(mid["Lab"], mid["RGB"], atol=0.02)
    with pytest.raises(raf.RafError, match="colour space 'Step' is not supported"):
        raf.load_transfer_function(_write(tmp_path, dict(doc, ColorSpace="Step"), "step.json"))


def test_bin_centers_and_edges():
    np.testing.assert_allclose(raf.bin_centers(4, (10.0, 18.0)), [11.0, 13.0, 15.0, 17.0])
    np.testing.assert_allclose(raf.bin_edges(4, (10.0, 18.0)), [10, 12, 14, 16, 18])
    np.testing.assert_allclose(raf.bin_centers(1, (-1.0, 1.0)), [0.0])
    with pytest.raises(raf.RafError, match="'bins' must be an integer in 1..256"):
        raf.bin_centers(0, (0, 1))
    with pytest.raises(raf.RafError, match="s0 < s1"):
        raf.bin_centers(3, (1, 0))


def test_colormaps_by_short_and_paraview_name():
    names = raf.colormap_names()
    assert "viridis" in names and "Cool to Warm" in names
    doc = json.loads((PYTHON_DIR / "raf" / "colormaps.json").read_text())
    flat = doc["maps"]["viridis"]["RGBPoints"]
    assert raf.colormap("Viridis") == raf.colormap("viridis (MATPLOTLIB)")
    points = raf.colormap("viridis")
    assert points[0] == tuple(flat[:4]) and points[-1] == tuple(flat[-4:])
    assert points[0][0] == 0.0 and points[-1][0] == 1.0
    with pytest.raises(raf.RafError, match="unknown colour map 'nope'; available: viridis"):
        raf.colormap("nope")


def test_sample_colors_from_colormap_rescaled_to_range():
    """A named map is defined on [0, 1]: bin k of range [s0, s1] gets the map at (k + 0.5) / N."""
    doc = json.loads((PYTHON_DIR / "raf" / "colormaps.json").read_text())
    flat = np.array(doc["maps"]["inferno"]["RGBPoints"]).reshape(-1, 4)
    bins = 5
    got = raf.sample_colors("inferno", bins, (100.0, 300.0))
    for k in range(bins):
        u = (k + 0.5) / bins
        for c in range(3):
            assert got[k, c] == pytest.approx(np.interp(u, flat[:, 0], flat[:, c + 1]))


def test_sample_colors_from_preset_rescaled_or_in_data_units(tmp_path):
    """A preset is rescaled to the bin range as ParaView applies presets; with
    tf_range="preset" its points are in data units as written."""
    path = _write(tmp_path, {"RGBPoints": [0.0, 0.0, 0.0, 0.0, 10.0, 1.0, 1.0, 1.0]})
    got = raf.sample_colors(str(path), 4, (0.0, 20.0), tf_range="preset")  # 2.5, 7.5, ...
    np.testing.assert_allclose(got[:, 0], [0.25, 0.75, 1.0, 1.0])
    np.testing.assert_allclose(raf.sample_colors(path, 4, (0.0, 20.0), "preset"), got)
    rescaled = raf.sample_colors(str(path), 4, (0.0, 20.0))  # stretched onto 0..20
    np.testing.assert_allclose(rescaled[:, 0], [0.125, 0.375, 0.625, 0.875])
    by_hand = _write(tmp_path, {"RGBPoints": [0.0, 0, 0, 0, 20.0, 1, 1, 1]}, "by_hand.json")
    np.testing.assert_array_equal(raf.sample_colors(str(by_hand), 4, (0.0, 20.0)), rescaled)
    with pytest.raises(raf.RafError, match="tf_range must be one of bins, preset"):
        raf.sample_colors(str(path), 4, (0.0, 20.0), tf_range="data")


def test_sample_colors_table_validation():
    table = np.full((3, 3), 0.5)
    np.testing.assert_array_equal(raf.sample_colors(table, 3, (0, 1)), table)
    with pytest.raises(raf.RafError, match="3 bins but 4 colours"):
        raf.sample_colors(np.zeros((4, 3)), 3, (0, 1))
    with pytest.raises(raf.RafError, match="shape \\(N, 3\\)"):
        raf.sample_colors(np.zeros((3, 4)), 3, (0, 1))
    with pytest.raises(raf.RafError, match="divide by 255"):
        raf.sample_colors(np.full((3, 3), 200.0), 3, (0, 1))
    with pytest.raises(raf.RafError, match="finite"):
        raf.sample_colors(np.full((3, 3), np.nan), 3, (0, 1))
