"""Every encoding and every modulation method of the web viewer against raf.reconstruct
(issue 14 item 4), in headless Chromium as in test_viewer.py.

The stores are written here by the Python writer from synthetic rays (webstore.py): one per
encoding the Python reader reads (float32, png16, png8, png16-log, gmm, gmm-fixed, kde; png-light
and png-depth, which are png16-log with channels, also without them) and
depth-layered ones (raf.writer with ``layers``). The page decodes each in its workers; its
read-back canvas must be within 1/255 of ``raf.reconstruct`` on the same entry, colours,
factors and method: the two read the same codes and differ only by float32 against float64
arithmetic, so one level of 8-bit rounding is all that may separate them.
"""

import numpy as np
import pytest

import webstore
from webtest import ROOT, hex_color, max_diff, output_dir, read_rgba, reference, run_scenario, serve

TOLERANCE = 1  # of 255
W, H, BINS = 48, 32, 12
ENCODINGS = ["float32", "png16", "png8", "png16-log", "gmm", "gmm-fixed", "kde"]


@pytest.fixture(scope="module")
def out():
    return output_dir(ROOT / "build" / "web-test-output")


def factors(bins):
    """Faint low bins, opaque high ones: the methods give visibly different images."""
    return np.array([float("%.6g" % (0.3 + 3.0 * (k / (bins - 1)) ** 2)) for k in range(bins)])


def method_steps(prefix, methods, s):
    steps = [{"do": "wait"},
             {"do": "select", "sel": "#colormap", "value": "Cool to Warm"},
             {"do": "color", "sel": "#background", "value": hex_color((0.2, 0.4, 0.6))},
             {"do": "pixels", "name": "%s_plain" % prefix},
             {"do": "fill", "sel": "#factors", "value": ", ".join("%.6g" % v for v in s)}]
    for m in methods:
        steps += [{"do": "select", "sel": "#method", "value": m},
                  {"do": "pixels", "name": "%s_%s" % (prefix, m)}]
    return steps + [{"do": "probe", "x": W // 2, "y": H // 2}, {"do": "state"}]


def check(out_dir, prefix, entry, cases):
    """Compare the read-back images with the Python reconstruction; returns them by case."""
    got = {}
    for name, (s, method) in cases.items():
        got[name] = read_rgba(out_dir, "%s_%s" % (prefix, name), W, H)
        want = reference(entry, "Cool to Warm", (0.2, 0.4, 0.6), s, method)
        d = max_diff(got[name], want)
        print("%s %s: max difference %d/255" % (prefix, name, d))
        assert d <= TOLERANCE, "%s, %s: the page differs from raf.reconstruct by %d/255" \
            % (prefix, name, d)
    return got


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_every_encoding_and_method_like_python(tmp_path, out, encoding):
    store = webstore.write(tmp_path / ("%s.raf" % encoding), width=W, height=H, bins=BINS,
                           encoding=encoding)
    entry = store.entry(time_step=0, view=0)
    s = factors(BINS)
    methods = ["layers", "depth", "consistent"]
    with serve(store.path) as url:
        report = run_scenario(url, method_steps(encoding, methods, s), out / ("enc_" + encoding))
    assert not report["pageErrors"], report["pageErrors"]
    state = report["steps"][-1]["state"]
    assert not [m for m in state["messages"] if m["kind"] == "error"], state["messages"]
    assert encoding in state["status"], state["status"]
    cases = {"plain": (None, "auto")}
    cases.update({m: (s, m) for m in methods})
    got = check(out / ("enc_" + encoding), encoding, entry, cases)
    # the comparisons tell the methods apart on this store
    assert max_diff(got["layers"], got["depth"]) > 3 * TOLERANCE
    assert max_diff(got["plain"], got["layers"]) > 3 * TOLERANCE


@pytest.mark.parametrize("encoding", ["png-light", "png-depth"])
def test_light_and_depth_stores_without_channels_like_python(tmp_path, out, encoding):
    """png-light's and png-depth's own planes (F and T as light or optical-depth codes: a store
    without depth channels, what the generator writes by default)."""
    store = webstore.write(tmp_path / ("%s.raf" % encoding), width=W, height=H, bins=BINS,
                           encoding=encoding, channels=False)
    entry = store.entry(time_step=0, view=0)
    assert entry.meta["arrays"]["attenuation"]["encoding"] == encoding
    assert entry.meta["arrays"]["transmittance"]["encoding"] == encoding
    s = factors(BINS)
    prefix = "nochannels_" + encoding
    with serve(store.path) as url:
        report = run_scenario(url, method_steps(prefix, ["layers"], s), out / prefix)
    assert not report["pageErrors"], report["pageErrors"]
    state = report["steps"][-1]["state"]
    assert not [m for m in state["messages"] if m["kind"] == "error"], state["messages"]
    got = check(out / prefix, prefix, entry, {"plain": (None, "auto"), "layers": (s, "layers")})
    assert max_diff(got["plain"], got["layers"]) > 3 * TOLERANCE


@pytest.mark.parametrize("encoding,channels", [("float32", True), ("png16", True),
                                               ("png16-log", True), ("png8", False),
                                               ("kde", True), ("png-light", False),
                                               ("png-depth", False)])
def test_layered_stores_like_python(tmp_path, out, encoding, channels):
    store = webstore.write(tmp_path / "layered.raf", width=W, height=H, bins=BINS,
                           encoding=encoding, layers=3, channels=channels)
    entry = store.entry(time_step=0, view=0)
    assert entry.depth_layers == 3
    s = factors(BINS)
    methods = ["layers", "auto"] + (["consistent"] if channels else []) + ["layered"]
    prefix = "layered_%s" % encoding
    with serve(store.path) as url:
        report = run_scenario(url, method_steps(prefix, methods, s), out / prefix)
    assert not report["pageErrors"], report["pageErrors"]
    state = report["steps"][-1]["state"]
    assert not [m for m in state["messages"] if m["kind"] == "error"], state["messages"]
    cases = {"plain": (None, "auto")}
    cases.update({m: (s, m) for m in methods})
    got = check(out / prefix, prefix, entry, cases)
    # auto is layered on a layered store, and layered is not the single-layer baseline
    assert max_diff(got["auto"], got["layered"]) == 0
    assert max_diff(got["layered"], got["layers"]) > 3 * TOLERANCE
    assert "layered" in state["method"], state["method"]
