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

import sys

import numpy as np
import pytest

import webstore
from webtest import ROOT, hex_color, max_diff, output_dir, read_rgba, reference, run_scenario, serve

import raf  # noqa: E402  (the package webtest puts on the path)

sys.path.insert(0, str(ROOT / "Testing"))
from store_records import record_files  # noqa: E402

TOLERANCE = 1  # of 255
W, H, BINS = 48, 32, 12
ENCODINGS = ["float32", "png16", "png8", "png16-log", "gmm", "gmm-fixed", "kde", "png-light",
             "png-depth"]  # the last two with channels: png16-log planes throughout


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
                                               ("kde", True), ("gmm", True),
                                               ("gmm-fixed", False), ("png-light", False),
                                               ("png-depth", False)])
def test_layered_stores_like_python(tmp_path, out, encoding, channels):
    """Every encoding's layers in the page (the models gmm, gmm-fixed and kde too: each layer
    has its own fit, decoded by the page's workers from its own planes), with and without
    depth channels, against raf.reconstruct with the methods layers, auto, consistent and
    layered."""
    store = webstore.write(tmp_path / "layered.raf", width=W, height=H, bins=BINS,
                           encoding=encoding, layers=3, channels=channels)
    entry = store.entry(time_step=0, view=0)
    assert entry.depth_layers == 3
    layer_records = entry.meta["depth_layers"]["arrays"]
    # png-light and png-depth keep their own codes without depth channels, png16-log with them
    own = "png16-log" if channels and encoding in ("png-light", "png-depth") else encoding
    assert [r["attenuation"].get("encoding", "float32") for r in layer_records] == [own] * 3, \
        layer_records
    # the layers' planes are their own (layer_NN/...), not the entry's
    for l, r in enumerate(layer_records):
        assert all(f.startswith("layer_%02d/" % l) for f in record_files(r["attenuation"])), r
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


#: Opacity factor sets for the spread model: all bins halved and doubled, the graded set of the
#: other tests, the high bins faint, and four middle bins removed (what they hid shows).
def spread_factor_sets(bins):
    removed = np.ones(bins)
    removed[bins // 2 - 2:bins // 2 + 2] = 0.0
    high = np.where(np.arange(bins) >= bins // 2, 0.2, 1.0)
    return {"half": np.full(bins, 0.5), "double": np.full(bins, 2.0), "graded": factors(bins),
            "high_faint": high, "middle_removed": removed}


def spread_reference(entry, s, colors="Cool to Warm", background=(0.2, 0.4, 0.6)):
    """The layered image with the spread model in every depth interval, computed here from
    the stored layers: raf.spread.modulate on each interval's decoded F, T, Tau and moments,
    the modulated intervals composed front to back exactly (raf.depthlayers.modulate_blocks),
    then sum_k C_k F'_k + T' B with the bin colours raf.reconstruct uses."""
    from raf import spread
    n = entry.bins
    flat = lambda a: np.asarray(a, np.float64).reshape(-1, n)  # noqa: E731
    blocks = [(flat(l.attenuation), np.asarray(l.transmittance, np.float64).reshape(-1),
               flat(l.optical_depth), flat(l.optical_depth_moment1),
               flat(l.optical_depth_moment2)) for l in entry.layers]
    Fp, Tp = None, None
    for F, T, Tau, M1, M2 in blocks:
        f, t = spread.modulate(F, T, Tau, M1, M2, s)
        Fp, Tp = (f, t) if Fp is None else (Fp + Tp[:, None] * f, Tp * t)
    c = raf.sample_colors(colors, n, entry.range)
    img = Fp @ c + Tp[:, None] * np.asarray(background)
    return raf.to_uint8(img.reshape(H, W, 3))


@pytest.mark.parametrize("encoding", ["float32", "png16", "png8", "png16-log", "png-depth"])
def test_layered_spread_model_like_python(tmp_path, out, encoding):
    """Depth layers that carry optical depth and its two moments (the Python writer's store,
    with one opaque sample:
    float32 moments, or their mean / sd forms in the quantising encodings): method layered (and
    auto) modulates every interval with the spread model (raf.spread) and composes them; the
    page under several sets of factors against raf.reconstruct(method='layered'), and against
    the spread model composed here from the stored layers (so that a change of the Python
    dispatch is seen as such)."""
    store = webstore.write(tmp_path / "moments.raf", width=W, height=H, bins=BINS,
                           encoding=encoding, layers=3, channels=True, moments=True,
                           opaque=True)
    entry = store.entry(time_step=0, view=0)
    assert entry.depth_layers == 3
    # pixel (0, 0) has an opaque sample: the model keeps that interval's light as it is
    assert np.isposinf(entry.layers[1].optical_depth_moment2[0, 0]).any()
    assert all(getattr(entry.layers[0], n) is not None for n in webstore.MOMENTS)
    forms = [r.get("form") for r in (entry.meta["depth_layers"]["arrays"][0][n]
                                     for n in webstore.MOMENTS)]
    assert forms == ([None, None] if encoding == "float32" else ["mean", "sd"]), forms
    sets = spread_factor_sets(BINS)
    prefix = "spread_%s" % encoding.replace("-", "_")
    steps = [{"do": "wait"},
             {"do": "select", "sel": "#colormap", "value": "Cool to Warm"},
             {"do": "color", "sel": "#background", "value": hex_color((0.2, 0.4, 0.6))},
             {"do": "select", "sel": "#method", "value": "layered"}]
    for name, s in sets.items():
        steps += [{"do": "fill", "sel": "#factors", "value": ", ".join("%.6g" % v for v in s)},
                  {"do": "pixels", "name": "%s_%s" % (prefix, name)}]
    # auto picks layered on a layered store (the last factor set still applied)
    steps += [{"do": "select", "sel": "#method", "value": "auto"},
              {"do": "pixels", "name": "%s_auto" % prefix},
              {"do": "probe", "x": W // 2, "y": H // 2}, {"do": "state"}]
    with serve(store.path) as url:
        report = run_scenario(url, steps, out / prefix)
    assert not report["pageErrors"], report["pageErrors"]
    state = report["steps"][-1]["state"]
    assert not [m for m in state["messages"] if m["kind"] == "error"], state["messages"]
    assert "spread" in state["method"], state["method"]
    assert "3 depth layers with optical-depth moments" in state["status"], state["status"]
    apart = 0
    for name, s in sets.items():
        got = read_rgba(out / prefix, "%s_%s" % (prefix, name), W, H)
        want = spread_reference(entry, s)
        d = max_diff(got, want)
        print("%s %s: max difference %d/255 from the spread model" % (prefix, name, d))
        assert d <= TOLERANCE, "%s, %s: the page differs from the spread model by %d/255" \
            % (prefix, name, d)
        py = reference(entry, "Cool to Warm", (0.2, 0.4, 0.6), s, "layered")
        d = max_diff(got, py)
        print("%s %s: max difference %d/255 from raf.reconstruct" % (prefix, name, d))
        assert d <= TOLERANCE, "%s, %s: the page differs from raf.reconstruct by %d/255" \
            % (prefix, name, d)
        apart = max(apart, max_diff(got, raf.to_uint8(_layered_consistent(entry, s))))
    # the spread model is not what the layers give without their moments (the consistent
    # model in each interval): the comparisons tell the two apart
    assert apart > 3 * TOLERANCE, apart
    assert max_diff(read_rgba(out / prefix, "%s_auto" % prefix, W, H),
                    read_rgba(out / prefix, "%s_%s" % (prefix, list(sets)[-1]), W, H)) == 0


def _layered_consistent(entry, s, colors="Cool to Warm", background=(0.2, 0.4, 0.6)):
    """Method layered with the consistent model in every interval (what the layers give
    without their moments), as an image."""
    from raf import consistent, depthlayers
    n = entry.bins
    flat = lambda a: np.asarray(a, np.float64).reshape(-1, n)  # noqa: E731
    blocks = [(flat(l.attenuation), np.asarray(l.transmittance, np.float64).reshape(-1),
               flat(l.depth_moment), flat(l.optical_depth)) for l in entry.layers]
    Fp, Tp = depthlayers.modulate_blocks(blocks, np.asarray(s, np.float64), consistent.modulate)
    c = raf.sample_colors(colors, n, entry.range)
    return (Fp @ c + Tp[:, None] * np.asarray(background)).reshape(H, W, 3)
