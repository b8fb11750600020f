"""The web viewer (Web/) in headless Chromium against raf.reconstruct (issue 7).

Each test writes a store, serves it with ``python -m raf serve``, drives the page through its
controls (selects, text fields, sliders, keys, the mouse, the download button) with
``run_viewer.mjs`` (playwright-core and Debian's chromium, software WebGL2), reads the canvas
back and compares it with the Python reconstruction of the same entry and settings: at most
1/255 apart (issue 14 item 4). Screenshots go to RAF_WEB_OUTPUT (CTest: Testing/web/output in the build tree).
"""

import json
import shutil

import numpy as np
import pytest

import webstore
from webtest import (WEB_ROOT, ROOT, colors_of_points, editable_points, factor_of_y,
                     hex_color, max_diff, output_dir, raf, read_rgba, reference, run_scenario,
                     serve, y_of_factor)

TOLERANCE = 1  # of 255


@pytest.fixture(scope="module")
def out():
    return output_dir(ROOT / "build" / "web-test-output")


def test_viewer_is_built():
    assert (WEB_ROOT / "index.html").is_file() and (WEB_ROOT / "viewer.js").is_file(), \
        "build the viewer: cd Web && npm ci && npm run build"


def _factors(bins):
    """A modulation that changes the image a lot: faint low bins, opaque high ones."""
    return np.array([0.3 + 3.0 * (k / (bins - 1)) ** 2 for k in range(bins)])


@pytest.mark.parametrize("encoding", ["png16", "png8", "float32"])
def test_recolour_and_modulate_like_python(tmp_path, out, encoding):
    bins = 16
    store = webstore.write(tmp_path / ("%s.raf" % encoding), width=80, height=56, bins=bins,
                           encoding=encoding)
    entry = store.entry(time_step=0, view=0)
    bg = (0.2, 0.4, 0.6)
    s = _factors(bins)
    text = ", ".join("%.6g" % v for v in s)
    s = np.array([float("%.6g" % v) for v in s])
    steps = [
        {"do": "wait"},
        {"do": "select", "sel": "#colormap", "value": "Cool to Warm"},
        {"do": "color", "sel": "#background", "value": hex_color(bg)},
        {"do": "pixels", "name": "%s_plain" % encoding},
        {"do": "fill", "sel": "#factors", "value": text},
        {"do": "select", "sel": "#method", "value": "layers"},
        {"do": "pixels", "name": "%s_layers" % encoding},
        {"do": "select", "sel": "#method", "value": "depth"},
        {"do": "pixels", "name": "%s_depth" % encoding},
        {"do": "select", "sel": "#method", "value": "consistent"},
        {"do": "pixels", "name": "%s_consistent" % encoding},
        {"do": "select", "sel": "#method", "value": "auto"},
        {"do": "download", "name": "%s_auto.png" % encoding},
        {"do": "probe", "x": 40, "y": 28},
        {"do": "state"},
        {"do": "screenshot", "name": "viewer_%s.png" % encoding},
    ]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / encoding)
    assert not report["pageErrors"], report["pageErrors"]
    w, h = entry.size if hasattr(entry, "size") else (80, 56)
    cases = {"plain": (None, "auto"), "layers": (s, "layers"), "depth": (s, "depth"),
             "consistent": (s, "consistent")}
    got = {}
    for name, (factors, method) in cases.items():
        got[name] = read_rgba(out / encoding, "%s_%s" % (encoding, name), 80, 56)
        want = reference(entry, "Cool to Warm", bg, factors, method)
        d = max_diff(got[name], want)
        print("%s %s: max difference %d/255" % (encoding, name, d))
        assert d <= TOLERANCE, "%s, %s: the page differs from raf.reconstruct by %d/255" \
            % (encoding, name, d)
    # the methods really differ on this store, so the comparisons above tell them apart
    assert max_diff(got["layers"], got["depth"]) > 3 * TOLERANCE
    assert max_diff(got["plain"], got["layers"]) > 3 * TOLERANCE
    # "Download PNG" gives the image of the best method (consistent here)
    png = raf.read_png(out / encoding / ("%s_auto.png" % encoding))[..., :3]
    assert max_diff(png, reference(entry, "Cool to Warm", bg, s, "consistent")) <= TOLERANCE
    state = report["steps"][-2]["state"]
    assert "pixel (40, 28)" in state["probe"]
    assert not [m for m in state["messages"] if m["kind"] == "error"], state["messages"]


def test_custom_colours_gain_slider_and_keyboard_editing(tmp_path, out):
    bins = 12
    store = webstore.write(tmp_path / "k.raf", width=64, height=40, bins=bins)
    entry = store.entry(time_step=0, view=0)
    points = editable_points("viridis")
    points[3][1:] = [1.0, 0.0, 0.0]  # the page: point 4 made red with its colour input
    # keyboard on the histogram editor: bin 0 -> 3 (three ArrowRight), then five ArrowDown
    y = y_of_factor(1.0)
    for _ in range(5):
        y = factor_of_y(y - 0.02)
        y = y_of_factor(y)
    f3 = factor_of_y(y)
    s = np.ones(bins)
    s[3] = f3
    s *= 2.0 ** 0.5  # the opacity slider at +0.5 (x 2^0.5)
    steps = [
        {"do": "wait"},
        {"do": "select", "sel": "#colormap", "value": "custom"},
        {"do": "select", "sel": "#point", "value": "3"},
        {"do": "color", "sel": "#point-color", "value": "#ff0000"},
        {"do": "key", "sel": "#tf", "key": "ArrowRight", "times": 3},
        {"do": "key", "sel": "#tf", "key": "ArrowDown", "times": 5},
        {"do": "range", "sel": "#gain", "value": "0.5"},
        {"do": "select", "sel": "#method", "value": "depth"},
        {"do": "pixels", "name": "custom"},
        {"do": "key", "sel": "#image", "key": "ArrowRight", "times": 2},
        {"do": "state"},
        {"do": "screenshot", "name": "viewer_custom.png"},
    ]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "custom")
    colors = colors_of_points(points, bins, entry.range)
    got = read_rgba(out / "custom", "custom", 64, 40)
    want = reference(entry, colors, (0, 0, 0), s, "depth")
    assert max_diff(got, want) <= TOLERANCE
    state = report["steps"][-2]["state"]
    assert "pixel (34, 20)" in state["probe"]  # the probe starts mid-image, then 2 to the right


def test_time_steps_and_views(tmp_path, out):
    store = webstore.write(tmp_path / "series.raf", width=48, height=32, bins=8, steps=3,
                           views=2, encoding="png8")
    steps = [
        {"do": "wait"},
        {"do": "key", "sel": "#time", "key": "ArrowRight", "times": 2},
        {"do": "wait"},
        {"do": "select", "sel": "#view", "value": "1"},
        {"do": "wait"},
        {"do": "select", "sel": "#colormap", "value": "inferno"},
        {"do": "pixels", "name": "t2v1"},
        {"do": "state"},
        {"do": "click", "sel": "#play"},
        {"do": "waitfor", "text": "Time step 0, view 1", "timeout": 20000},
        {"do": "click", "sel": "#play"},
        {"do": "state"},
    ]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "series")
    state = report["steps"][7]["state"]
    assert state["shown"]["time_step"] == 2 and state["shown"]["view"] == 1
    got = read_rgba(out / "series", "t2v1", 48, 32)
    want = reference(store.entry(time_step=2, view=1), "inferno", (0, 0, 0))
    assert max_diff(got, want) <= TOLERANCE


def _break(path, entry_dir, how):
    """Damage one payload of an entry."""
    d = path / entry_dir
    if how == "missing":
        (d / "attenuation" / "bin_003.png").unlink()
    elif how == "corrupt":
        f = d / "attenuation" / "bin_005.png"
        b = bytearray(f.read_bytes())
        b[len(b) // 2] ^= 0xFF  # inside IDAT: the CRC no longer matches
        f.write_bytes(bytes(b))
    elif how == "truncated":
        f = d / "transmittance.png"
        f.write_bytes(f.read_bytes()[:60])
    elif how == "channel":
        (d / "depth_moment" / "bin_002.png").unlink()
    elif how == "huge":
        meta = json.loads((d / "meta.json").read_text())
        meta["size"] = [3840, 2160]
        n = 256
        meta["bins"] = n
        for name, rec in meta["arrays"].items():
            rec["shape"] = [2160, 3840] + ([n] if len(rec["shape"]) == 3 else [])
            if len(rec["shape"]) == 3:
                rec["files"] = ["%s/bin_%03d.png" % (name, k) for k in range(n)]
                rec["offset"] = [0.0] * n
                rec["scale"] = [1.0] * n
        (d / "meta.json").write_text(json.dumps(meta))


def test_broken_entries_are_reported_and_the_image_kept(tmp_path, out):
    store = webstore.write(tmp_path / "broken.raf", width=48, height=32, bins=8, steps=6)
    for ts, how in enumerate(["missing", "corrupt", "truncated", "huge", "channel"], start=1):
        _break(store.path, "t%06d_v000" % ts, how)
    steps = [
        {"do": "wait"},
        {"do": "pixels", "name": "before"},
        {"do": "key", "sel": "#time", "key": "ArrowRight"},
        {"do": "waitfor", "text": "bin_003.png"},
        {"do": "state"},
        {"do": "pixels", "name": "after_missing"},
        {"do": "key", "sel": "#time", "key": "ArrowRight"},
        {"do": "waitfor", "text": "bin_005.png"},
        {"do": "key", "sel": "#time", "key": "ArrowRight"},
        {"do": "waitfor", "text": "transmittance.png"},
        {"do": "key", "sel": "#time", "key": "ArrowRight"},
        {"do": "waitfor", "text": "too large"},
        {"do": "pixels", "name": "after_all"},
        {"do": "key", "sel": "#time", "key": "ArrowRight"},
        {"do": "waitfor", "text": "depth_moment channel is left out"},
        {"do": "wait"},
        {"do": "state"},
        {"do": "screenshot", "name": "viewer_broken.png"},
    ]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "broken")
    assert not report["pageErrors"], report["pageErrors"]
    before = read_rgba(out / "broken", "before", 48, 32)
    for name in ("after_missing", "after_all"):
        assert max_diff(read_rgba(out / "broken", name, 48, 32), before) == 0
    first = report["steps"][4]["state"]
    texts = " | ".join(m["text"] for m in first["messages"])
    assert "t000001_v000/attenuation/bin_003.png" in texts and "missing file" in texts
    assert "still time step 0" in texts
    assert first["shown"]["time_step"] == 0
    last = report["steps"][16]["state"]
    errors = [m["text"] for m in last["messages"] if m["kind"] == "error"]
    joined = " | ".join(errors)
    assert "bin_005.png" in joined and "CRC" in joined
    assert "transmittance.png" in joined and "truncated" in joined
    assert "too large" in joined and "3840 × 2160" in joined
    # the entry with a broken channel is shown without it: only the layers method is left
    assert last["shown"]["time_step"] == 5
    disabled = {m["value"] for m in last["methods"] if m["disabled"]}
    assert {"depth", "consistent"} <= disabled


def test_a_store_that_is_not_there(tmp_path, out):
    empty = tmp_path / "empty"
    empty.mkdir()
    steps = [{"do": "waitfor", "text": "raf.json"}, {"do": "state"},
             {"do": "screenshot", "name": "viewer_no_store.png"}]
    with serve(empty) as url:
        report = run_scenario(url, steps, out / "nostore")
    state = report["steps"][1]["state"]
    assert any("raf.json: missing file (HTTP 404)" in m["text"] for m in state["messages"])
    assert not report["pageErrors"]


def test_phone_sized_screen(tmp_path, out):
    store = webstore.write(tmp_path / "phone.raf", width=120, height=80, bins=16)
    steps = [{"do": "wait"}, {"do": "select", "sel": "#colormap", "value": "turbo"},
             {"do": "probe", "x": 60, "y": 40},
             {"do": "screenshot", "name": "viewer_phone.png", "full": True}]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / "phone", viewport=(390, 844),
                              deviceScaleFactor=2, isMobile=True)
        layout = run_scenario(url, [{"do": "wait"}], out / "phone", viewport=(390, 844),
                              isMobile=True)
    assert not report["pageErrors"] and not layout["pageErrors"]
    assert "pixel (60, 40)" in report["steps"][2]["text"]


def test_committed_bundle_is_current():
    """Web/dist is what the sources build to (the test build goes to RAF_WEB_ROOT)."""
    committed = ROOT / "Web" / "dist"
    if WEB_ROOT.resolve() == committed.resolve():
        pytest.skip("RAF_WEB_ROOT is Web/dist itself")
    for name in ("index.html", "style.css", "viewer.js", "worker.js"):
        assert (committed / name).read_bytes() == (WEB_ROOT / name).read_bytes(), \
            "Web/dist/%s is stale: run 'npm run build' in Web/ and commit it" % name
