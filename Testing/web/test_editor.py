"""The web viewer's opacity-curve editor, colour legend and view angles (issue 14 item 4),
in headless Chromium as in test_viewer.py.

The opacity curve is dragged with the mouse and typed into its field; the page's factors must
be those of ``raf.modulation.opacity_scale_from_opacity`` for the same points, and its image
that of ``raf.reconstruct`` with the new opacity function (within 1/255). The legend's bar must
show the bin colours of ``raf.sample_colors``; the view list the angles of cameras placed at
known azimuths and elevations (and the Cinema index's phi / theta when data.csv has them).
"""

import csv
import math

import numpy as np
import pytest

import webstore
from webtest import ROOT, max_diff, output_dir, raf, read_rgba, reference, run_scenario, serve
from raf.writer.cinema import HEADER  # noqa: E402  (the package webtest puts on the path)

TOLERANCE = 1  # of 255
W, H, BINS = 48, 32, 12
# zero below 0.16: bins 0 and 1 have no opacity at their centres (bin 1 some near its top edge,
# so its factor comes from the bin means), the others a ramp
OLD = [[0.0, 0.0], [0.16, 0.0], [1.0, 0.6]]


@pytest.fixture(scope="module")
def out():
    return output_dir(ROOT / "build" / "web-test-output")


def python_factors(points):
    s, _ = raf.modulation.opacity_scale_from_opacity(OLD, points, BINS, (0.0, 1.0))
    return s


def new_opacity(points):
    return raf.TransferFunction(name="edited", color_space="RGB", opacity_points=points)


def test_opacity_curve_editor_like_python(tmp_path, out):
    store = webstore.write(tmp_path / "curve.raf", width=W, height=H, bins=BINS, opacity=OLD)
    entry = store.entry(time_step=0, view=0)
    typed = [[0.0, 0.0], [0.1, 0.4], [0.45, 0.05], [0.7, 0.9], [1.0, 0.3]]
    steps = [
        {"do": "wait"},
        {"do": "select", "sel": "#colormap", "value": "viridis"},
        {"do": "select", "sel": "#tf-mode", "value": "opacity"},
        {"do": "viewer"},
        # press on the plot away from the points (adds one there), drag it up and left
        {"do": "drag", "sel": "#tf", "from": [0.55, 0.6], "to": [0.35, 0.2]},
        {"do": "select", "sel": "#method", "value": "consistent"},
        {"do": "viewer"},
        {"do": "pixels", "name": "dragged"},
        {"do": "fill", "sel": "#opacity-points", "value": ", ".join("%g %g" % tuple(p) for p in typed)},
        {"do": "viewer"},
        {"do": "pixels", "name": "typed"},
        {"do": "state"},
    ]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "curve")
    assert not report["pageErrors"], report["pageErrors"]
    views = [s["viewer"] for s in report["steps"] if "viewer" in s]
    # the curve starts as the stored function
    assert views[0]["tfMode"] == "opacity"
    assert np.allclose(views[0]["opacityPoints"], OLD)
    assert np.allclose(views[0]["factors"], 1.0)
    # the drag added one point, moved to where the mouse let go
    dragged = views[1]["opacityPoints"]
    assert len(dragged) == len(OLD) + 1, dragged
    moved = [p for p in dragged if p not in OLD]
    assert len(moved) == 1 and 0.2 < moved[0][0] < 0.5 and moved[0][1] > 0.6, dragged
    for got_view, points, name in ((views[1], dragged, "dragged"), (views[2], typed, "typed")):
        want = python_factors(points)
        assert np.allclose(got_view["factors"], want, rtol=1e-9, atol=1e-12), \
            (name, got_view["factors"], want.tolist())
        img = read_rgba(out / "curve", name, W, H)
        ref = raf.to_uint8(raf.reconstruct(entry, "viridis", opacity_scale=new_opacity(points),
                                           method="consistent", tf_range="preset"))
        d = max_diff(img, ref)
        print("opacity curve (%s): max difference %d/255" % (name, d))
        assert d <= TOLERANCE, "%s curve: the page differs from raf.reconstruct by %d/255" % (name, d)
    assert np.allclose(views[2]["opacityPoints"], typed)
    # the typed curve changes the image (the comparison above can fail)
    plain = reference(entry, "viridis", (0, 0, 0))
    assert max_diff(read_rgba(out / "curve", "typed", W, H), plain) > 10


def test_colour_legend_shows_bin_colours_and_range(tmp_path, out):
    store = webstore.write(tmp_path / "legend.raf", width=W, height=H, bins=BINS)
    steps = [{"do": "wait"}, {"do": "select", "sel": "#colormap", "value": "inferno"},
             {"do": "viewer"}]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "legend")
    v = report["steps"][-1]["viewer"]
    assert not v["legendHidden"]
    assert v["legend"].startswith("density: 0 … 1 (12 bins"), v["legend"]
    colours = raf.sample_colors("inferno", BINS, (0.0, 1.0))
    for got, k in ((v["legendFirst"], 0), (v["legendLast"], BINS - 1)):
        want = np.round(np.asarray(colours[k]) * 255)
        assert np.abs(np.asarray(got) - want).max() <= 1, (k, got, want)


def camera(phi, theta, r=5.0):
    """A camera at azimuth ``phi`` about +y from +z and elevation ``theta`` (degrees)."""
    p, t = math.radians(phi), math.radians(theta)
    pos = [r * math.cos(t) * math.sin(p), r * math.sin(t), r * math.cos(t) * math.cos(p)]
    return {"position": pos, "focal_point": [0.0, 0.0, 0.0], "view_up": [0.0, 1.0, 0.0],
            "view_angle": 30.0, "parallel_projection": False, "parallel_scale": 1.0}


def test_view_angles_from_cameras_and_from_the_cinema_index(tmp_path, out):
    angles = [(0, 0), (90, 0), (200, 30)]
    store = webstore.write(tmp_path / "views.raf", width=W, height=H, bins=8, views=3,
                           encoding="png8", cameras=[camera(*a) for a in angles])
    steps = [{"do": "wait"}, {"do": "viewer", "waitViews": True}]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "views")
    labels = report["steps"][-1]["viewer"]["views"]
    assert labels == ["view 0 (φ 0°, θ 0°)", "view 1 (φ 90°, θ 0°)", "view 2 (φ 200°, θ 30°)"], labels
    # a Cinema index with phi / theta columns is used as it is: the writer's own index (it has
    # those columns already), with only their values changed
    path = store.path / "data.csv"
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        fields, rows = list(reader.fieldnames), list(reader)
    assert fields == HEADER, fields
    for r, (phi, theta) in zip(rows, [(10, -5), (130, 0), (250, 45)]):
        r["phi"], r["theta"] = phi, theta
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "views_csv")
    labels = report["steps"][-1]["viewer"]["views"]
    assert labels == ["view 0 (φ 10°, θ -5°)", "view 1 (φ 130°, θ 0°)", "view 2 (φ 250°, θ 45°)"], labels
