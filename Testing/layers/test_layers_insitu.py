"""Depth layers in situ (issue 14, item 1): ``depth_layers`` 4 on the native path on 1, 2 and 4
ranks, and on the Catalyst path, against the offline store of the field the simulation dumped.

The truth is the offline generator (``raf_generate.py --depth-layers 4``, pvbatch, one process)
on the raw field the example simulation writes at the triggered steps: every in-situ layer must
equal the offline layer within 1e-5 (relative to values above 1; the compositing order of more
ranks changes the last bits), the entry's own arrays the offline ones, the boundaries the
offline ones, and the stored layers composed front to back (contract section 7) the offline
store made without layers. Runs in /usr/bin/python3 (pytest), starting mpiexec, the example
simulation and pvbatch.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))
import raf  # noqa: E402
from raf import depthlayers  # noqa: E402

GENERATE = ROOT / "Python" / "raf_generate.py"
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
GRAY_SCOTT = os.environ.get("RAF_GRAY_SCOTT", str(ROOT / "build" / "bin" / "gray_scott"))
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"), OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
pytestmark = pytest.mark.skipif(not os.path.exists(GRAY_SCOTT),
                                reason="the example simulation is not built")

LAYERS = 4
GRID = ("24", "20", "16")
STEP = 4
NAMES = ("attenuation", "transmittance", "depth_moment", "optical_depth")
OPACITY_PRESET = [{"Name": "layers in situ", "ColorSpace": "RGB",
                   "Points": [0.0, 0.0, 0.5, 0.0, 0.1, 0.0, 0.5, 0.0, 0.25, 0.35, 0.5, 0.0,
                              0.45, 0.7, 0.5, 0.0],
                   "RGBPoints": [0.0, 0.0, 0.0, 1.0, 0.45, 1.0, 0.0, 0.0]}]


def run(cmd, timeout=600):
    p = subprocess.run([str(c) for c in cmd], env=ENV, capture_output=True, text=True,
                       timeout=timeout)
    if p.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (" ".join(map(str, cmd)), p.returncode,
                                                          p.stdout[-4000:], p.stderr[-4000:]))
    return p


def simulate(tmp, ranks, config, raw=False):
    tmp.mkdir(parents=True, exist_ok=True)
    config = dict({"encoding": "float32"}, **config)  # compared exactly unless it names one
    cfg = tmp / "config.json"
    cfg.write_text(json.dumps(config))
    cmd = [MPIEXEC, "-np", ranks, GRAY_SCOTT, "--size", *GRID, "--steps", STEP, "--every", STEP,
           "--config", cfg]
    if raw:
        (tmp / "raw").mkdir(exist_ok=True)
        cmd += ["--raw", tmp / "raw"]
    run(cmd)
    return {(e.time_step, e.view): e for e in raf.open(config["output"])}


def close(got, want, what, tol=1e-5):
    got, want = np.asarray(got, np.float64), np.asarray(want, np.float64)
    assert got.shape == want.shape, what
    finite = np.isfinite(want)
    assert np.array_equal(np.isfinite(got), finite), what
    err = np.max(np.abs(got[finite] - want[finite]) / np.maximum(1.0, np.abs(want[finite])))
    assert err <= tol, "%s: relative error %.3g > %g" % (what, err, tol)


@pytest.fixture(scope="module")
def offline(tmp_path_factory):
    """The dumped field of the triggered step (one rank), and its offline stores with and
    without layers."""
    tmp = tmp_path_factory.mktemp("offline")
    tf = tmp / "tf.json"
    tf.write_text(json.dumps(OPACITY_PRESET))
    config = dict(mode="native", array="v", bins=8, size=[36, 28], views=2, elevation=25.0,
                  channels=["depth_moment", "optical_depth"], opacity=str(tf),
                  depth_layers=LAYERS, overwrite=True, report=False,
                  output=str(tmp / "np1.raf"))
    simulate(tmp / "np1", 1, config, raw=True)
    raw = tmp / "np1" / "raw" / ("v_%06d.raw" % STEP)
    args = [raw, "--dims", *GRID, "--dtype", "float64", "--array", "v", "--bins", 8,
            "--size", 36, 28, "--views", 2, "--elevation", 25, "--channels", "depth,tau",
            "--opacity", tf, "--tf-range", "preset"]
    stores = {}
    for layers in (1, LAYERS):
        out = tmp / ("offline_L%d.raf" % layers)
        run([PVBATCH, GENERATE, *args, "--depth-layers", layers, "--encoding", "float32",
             "-o", out])
        stores[layers] = raf.open(out)
    return dict(config=config, stores=stores)


def check_against_offline(got, offline, where):
    assert sorted(got) == [(STEP, 0), (STEP, 1)], where
    for view in (0, 1):
        e = got[(STEP, view)]
        ref = offline["stores"][LAYERS].entry(time_step=0, view=view)
        plain = offline["stores"][1].entry(time_step=0, view=view)
        w = "%s view %d" % (where, view)
        assert e.depth_layers == ref.depth_layers == LAYERS, w
        assert tuple(e.channels) == ("depth_moment", "optical_depth"), w
        np.testing.assert_allclose(e.layer_boundaries, ref.layer_boundaries, rtol=1e-12,
                                   err_msg=w)
        for l, (a, b) in enumerate(zip(e.layers, ref.layers)):
            for n in NAMES:
                close(getattr(a, n), getattr(b, n), "%s layer %d %s" % (w, l, n))
        composed = depthlayers.compose(e.layers)
        for n in NAMES:
            close(getattr(e, n), getattr(plain, n), "%s entry %s" % (w, n))
            close(composed[n], getattr(plain, n), "%s composed %s" % (w, n))
        # the rays do cross several slabs: the layers are not one interval and identities
        assert sum(bool((l.transmittance < 0.999).any()) for l in e.layers) >= 2, w


@pytest.mark.parametrize("ranks", [1, 2, 4])
def test_native_layers_equal_the_offline_layers(offline, tmp_path, ranks):
    config = dict(offline["config"], output=str(tmp_path / "insitu.raf"))
    got = simulate(tmp_path, ranks, config)
    check_against_offline(got, offline, "native np %d" % ranks)
    for e in got.values():
        assert e.meta["compositing"]["processes"] == ranks


@pytest.mark.parametrize("encoding", ["png16", "png16-log"])
def test_native_layers_in_a_compact_encoding(offline, tmp_path, encoding):
    """The layers are stored in the entry's encoding and compose to the unlayered store within
    that encoding's loss (what raf.encode makes of the offline layered store)."""
    config = dict(offline["config"], output=str(tmp_path / "insitu.raf"), encoding=encoding)
    got = simulate(tmp_path, 2, config)
    ref = raf.encode(offline["stores"][LAYERS], tmp_path / "ref.raf", encoding)
    for view in (0, 1):
        e, r = got[(STEP, view)], ref.entry(time_step=0, view=view)
        assert e.encoding == encoding and e.depth_layers == LAYERS
        for l, (a, b) in enumerate(zip(e.layers, r.layers)):
            for n in ("attenuation", "transmittance"):
                np.testing.assert_allclose(getattr(a, n), getattr(b, n), atol=2e-4, rtol=0.02,
                                           err_msg="%s layer %d %s" % (encoding, l, n))


def test_catalyst_layers_equal_the_offline_layers(offline, tmp_path):
    config = dict(offline["config"], mode="catalyst", output=str(tmp_path / "catalyst.raf"))
    got = simulate(tmp_path, 2, config)
    check_against_offline(got, offline, "catalyst np 2")
    for e in got.values():
        assert e.meta["insitu"]["path"] == "catalyst"


MOMENTS = ("optical_depth_moment1", "optical_depth_moment2")


def test_moments_in_situ_equal_the_offline_moments(tmp_path):
    """The optical-depth moments channel with 4 layers, native on 1 and 3 ranks and Catalyst on
    2, against the offline generator on the field the simulation dumped: the same moment
    origin, and every layer's and the entry's F, T, D, Tau, M1 and M2 within 1e-5."""
    tf = tmp_path / "tf.json"
    tf.write_text(json.dumps(OPACITY_PRESET))
    config = dict(mode="native", array="v", bins=8, size=[36, 28], views=1, elevation=25.0,
                  channels=["depth_moment", "moments"], opacity=str(tf), depth_layers=LAYERS,
                  overwrite=True, report=False)
    got = {}
    for mode, ranks in (("native", 1), ("native", 3), ("catalyst", 2)):
        where = "%s np %d" % (mode, ranks)
        store = simulate(tmp_path / ("%s%d" % (mode, ranks)), ranks,
                         dict(config, mode=mode, output=str(tmp_path / ("%s%d.raf" % (mode, ranks)))),
                         raw=(mode, ranks) == ("native", 1))
        assert sorted(store) == [(STEP, 0)], where
        got[where] = store[(STEP, 0)]
    raw = tmp_path / "native1" / "raw" / ("v_%06d.raw" % STEP)
    out = tmp_path / "offline.raf"
    run([PVBATCH, GENERATE, raw, "--dims", *GRID, "--dtype", "float64", "--array", "v",
         "--bins", 8, "--size", 36, 28, "--views", 1, "--elevation", 25,
         "--channels", "depth,tau,moments", "--opacity", tf, "--tf-range", "preset",
         "--depth-layers", LAYERS, "--encoding", "float32", "-o", out])
    ref = raf.open(out).single()
    names = NAMES + MOMENTS
    assert ref.moment_origin is not None and np.any(ref.optical_depth_moment1 > 0)
    for where, e in got.items():
        assert tuple(e.channels) == tuple(ref.channels), where
        assert e.moment_origin == pytest.approx(ref.moment_origin, rel=1e-12), where
        assert e.depth_layers == LAYERS, where
        for n in names:
            close(getattr(e, n), getattr(ref, n), "%s entry %s" % (where, n))
            for l, (a, b) in enumerate(zip(e.layers, ref.layers)):
                close(getattr(a, n), getattr(b, n), "%s layer %d %s" % (where, l, n))


def test_pipeline_script_under_the_wavelet_miniapp_writes_layers(tmp_path):
    """The Catalyst script under ParaView's own driver (no C adaptor: the script gathers the
    rows, layers included, and writes the entries itself) on 2 processes, against the offline
    store of the same source with --depth-layers."""
    import math
    config = tmp_path / "raf_pipeline.json"
    out = tmp_path / "wavelet.raf"
    config.write_text(json.dumps({"output": str(out), "frequency": 2, "size": [30, 24],
                                  "bins": 6, "channels": ["depth_moment"],
                                  "depth_layers": 3, "encoding": "float32"}))
    env = dict(ENV, RAF_CATALYST_CONFIG=str(config))
    p = subprocess.run([str(c) for c in [
        MPIEXEC, "-np", 2, PVBATCH, "--sym", "-m", "paraview.demos.wavelet_miniapp", "-t", 3,
        "--size", 17, "-s", ROOT / "Python" / "catalyst" / "raf_pipeline.py",
        "--script-version", 2]], env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    got = raf.open(out).entry(time_step=2, view=0)
    assert got.meta["compositing"]["processes"] == 2 and got.depth_layers == 3
    maximum = 255 + 200 * math.sin(2)
    ref_out = tmp_path / "offline.raf"
    run([PVBATCH, GENERATE, "source:Wavelet:WholeExtent=[-8,8,-8,8,-8,8]:Maximum=%r" % maximum,
         "--size", 30, 24, "--bins", 6, "--channels", "depth", "--depth-layers", 3,
         "--encoding", "float32", "-o", ref_out])
    ref = raf.open(ref_out).single()
    np.testing.assert_allclose(got.layer_boundaries, ref.layer_boundaries, rtol=1e-12)
    for l, (a, b) in enumerate(zip(got.layers, ref.layers)):
        for n in ("attenuation", "transmittance", "depth_moment"):
            close(getattr(a, n), getattr(b, n), "miniapp layer %d %s" % (l, n))
    composed = depthlayers.compose(got.layers)
    for n in ("attenuation", "transmittance", "depth_moment"):
        close(composed[n], getattr(ref, n), "miniapp composed %s" % n)
