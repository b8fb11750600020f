"""Depth layers from the renderer, end to end: ``raf_generate.py --depth-layers L`` (the filter's
DepthLayers) on 1, 2, 3, 4 and 8 MPI processes against the serial store without layers.

The truth is the unlayered serial store of the same volume and view: the stored layers composed
front to back with the contract's operator must give it within 1e-6 (relative to values above 1),
the entry's own arrays too, and every layer on P processes must be the serial layer (the fine
slabs are fixed in space, so each process's samples of a slab are an interval of that slab's
samples, and the per-pixel intervals are chosen from exact integer optical depths).
For every encoding, the layered and unlayered stores are written again in that encoding
(``raf.encode``): the layered entry's arrays equal the unlayered entry's within 1e-6 (the
layered render computes the whole ray's RAF with the same operations, and the encoding sees the
same floats), and its stored layers compose to the unlayered store within the encoding's loss.
``auto`` then picks ``layered``. Runs in /usr/bin/python3 (pytest), starting pvbatch and mpiexec.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))
sys.path.insert(0, str(ROOT / "Testing"))
import raf  # noqa: E402
import volumes  # noqa: E402
from raf import depthlayers, modulation  # noqa: E402

VOLUME, RAW = volumes.analytic("blobs41")
GENERATE = ROOT / "Python" / "raf_generate.py"
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"), OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
LAYERS = 4
ARGS = [*RAW, "--bins", "6", "--size", "40", "32", "--azimuth", "35", "--elevation", "25",
        "--channels", "depth,tau", "--threads", "1"]
NAMES = ("attenuation", "transmittance", "depth_moment", "optical_depth")
ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log")


def generate(out, processes=1, extra=()):
    if "--encoding" not in map(str, extra):  # compared exactly: float32, not the default
        extra = (*extra, "--encoding", "float32")
    cmd = [PVBATCH, str(GENERATE), str(VOLUME), *ARGS, *extra, "-o", str(out)]
    if processes > 1:
        cmd = [MPIEXEC, "-np", str(processes), *cmd]
    p = subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (cmd, p.returncode, p.stdout, p.stderr))
    return raf.open(out).single()


def close(got, want, what, tol=1e-6):
    got, want = np.asarray(got, np.float64), np.asarray(want, np.float64)
    assert got.shape == want.shape, what
    err = np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want)))
    assert err <= tol, "%s: relative error %.3g > %g" % (what, err, tol)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    d = tmp_path_factory.mktemp("serial")
    plain = generate(d / "plain.raf")
    layered = generate(d / "layered.raf", extra=["--depth-layers", str(LAYERS)])
    return d, plain, layered


def test_serial_layers_compose_to_the_unlayered_store(serial):
    _, plain, layered = serial
    assert plain.depth_layers == 1 and layered.depth_layers == LAYERS
    assert tuple(layered.channels) == tuple(plain.channels) == ("depth_moment", "optical_depth")
    # the entry's own arrays are the unlayered RAF, bit for bit (the same operations)
    for n in NAMES:
        np.testing.assert_array_equal(getattr(layered, n), getattr(plain, n), err_msg=n)
    composed = depthlayers.compose(layered.layers)
    for n in NAMES:
        close(composed[n], getattr(plain, n), "composed " + n)
    # the rays do cross several slabs: the layers are not one interval and identities
    crossed = sum(bool((l.transmittance < 0.999).any()) for l in layered.layers)
    assert crossed >= 3
    # the boundaries are the fractions of accumulated opacity closing the per-pixel intervals
    # (docs/conventions.md item 16)
    np.testing.assert_allclose(layered.layer_boundaries, np.arange(LAYERS + 1) / LAYERS,
                               rtol=0, atol=1e-15)
    # auto picks the layered method, and it reproduces the unmodulated image
    assert modulation.check_method("auto", modulation.channels_of(layered)) == "layered"
    img = raf.reconstruct(layered, "viridis", opacity_scale=1.0)
    np.testing.assert_allclose(img, raf.reconstruct(plain, "viridis"), atol=1e-5)


@pytest.mark.parametrize("processes", [2, 3, 4, 8])
def test_layers_on_processes_equal_the_serial_layers(serial, processes, tmp_path):
    _, plain, slayered = serial
    got = generate(tmp_path / "p.raf", processes, ["--depth-layers", str(LAYERS)])
    assert got.meta["compositing"]["processes"] == processes
    assert got.depth_layers == LAYERS
    np.testing.assert_allclose(got.layer_boundaries, slayered.layer_boundaries, rtol=1e-12)
    for l, (g, s) in enumerate(zip(got.layers, slayered.layers)):
        for n in NAMES:
            close(getattr(g, n), getattr(s, n), "layer %d %s" % (l, n))
    composed = depthlayers.compose(got.layers)
    for n in NAMES:
        close(composed[n], getattr(plain, n), "composed " + n)
        close(getattr(got, n), getattr(plain, n), "entry " + n)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_every_encoding_keeps_the_layers(serial, encoding, tmp_path):
    d, _, _ = serial
    plain = raf.encode(raf.open(d / "plain.raf"), tmp_path / "plain.raf", encoding).single()
    layered = raf.encode(raf.open(d / "layered.raf"), tmp_path / "layered.raf", encoding).single()
    assert layered.depth_layers == LAYERS and layered.encoding == encoding
    for n in NAMES:
        close(getattr(layered, n), getattr(plain, n), "%s entry %s" % (encoding, n))
    composed = depthlayers.compose(layered.layers)
    # within the loss of the encoding: exact for float32, the quantum for png16, the model's
    # error (measured by the unlayered store's own loss against float32) otherwise
    f32 = raf.open(d / "plain.raf").single()
    for n in ("attenuation", "transmittance"):
        own = np.max(np.abs(np.asarray(getattr(plain, n), np.float64)
                            - np.asarray(getattr(f32, n), np.float64)))
        tol = 1e-6 if encoding == "float32" else max(2e-4, 4.0 * own)
        err = np.max(np.abs(composed[n] - np.asarray(getattr(f32, n), np.float64)))
        assert err <= tol, "%s composed %s: %.3g > %.3g" % (encoding, n, err, tol)
    assert modulation.check_method("auto", modulation.channels_of(layered)) == "layered"
    img = raf.reconstruct(layered, "viridis", opacity_scale=0.5)
    assert np.isfinite(img).all()


def test_bad_depth_layers_refused(tmp_path):
    for bad in ("0", "65"):
        p = subprocess.run([PVBATCH, str(GENERATE), str(VOLUME), *ARGS, "--depth-layers", bad,
                            "-o", str(tmp_path / "x.raf")], env=ENV, capture_output=True,
                           text=True, timeout=300)
        assert p.returncode == 2, p.stderr
        assert "--depth-layers must be an integer in 1..64, got %s" % bad in p.stderr
        assert not (tmp_path / "x.raf").exists()


MOMENTS = ("optical_depth", "optical_depth_moment1", "optical_depth_moment2")


@pytest.fixture(scope="module")
def moments(tmp_path_factory):
    """The same volume and view with the optical-depth moments: unlayered, and layered on 1 and
    2 processes."""
    d = tmp_path_factory.mktemp("moments")
    extra = ["--channels", "depth,tau,moments"]
    plain = generate(d / "plain.raf", extra=extra)
    layered = generate(d / "layered.raf", extra=extra + ["--depth-layers", str(LAYERS)])
    two = generate(d / "two.raf", 2, extra + ["--depth-layers", str(LAYERS)])
    return plain, layered, two


def test_moments_compose_over_layers_and_processes(moments, serial):
    """The layers' moments add up to the unlayered store's, the layers on 2 processes are the
    serial ones, the plain arrays do not change with the channel, and the moments are those of
    a distribution along the ray: M1 / Tau inside the box's view depths from the origin, and
    M2 / Tau >= (M1 / Tau)^2."""
    plain, layered, two = moments
    _, plain_no_moments, _ = serial
    assert plain.channels == ("depth_moment", "optical_depth", "optical_depth_moments")
    assert layered.moment_origin == plain.moment_origin == two.moment_origin
    for n in NAMES:
        np.testing.assert_array_equal(getattr(plain, n), getattr(plain_no_moments, n), err_msg=n)
    composed = depthlayers.compose(layered.layers)
    for n in MOMENTS:
        close(np.nan_to_num(composed[n], posinf=0.0),
              np.nan_to_num(np.asarray(getattr(plain, n), np.float64), posinf=0.0),
              "composed " + n)
        for l, (g, s) in enumerate(zip(two.layers, layered.layers)):
            close(np.nan_to_num(np.asarray(getattr(g, n), np.float64), posinf=0.0),
                  np.nan_to_num(np.asarray(getattr(s, n), np.float64), posinf=0.0),
                  "2 processes, layer %d %s" % (l, n))
    tau = np.asarray(plain.optical_depth, np.float64)
    lit = np.isfinite(tau) & (tau > 1e-6)
    mu = np.asarray(plain.optical_depth_moment1, np.float64)[lit] / tau[lit]
    m2 = np.asarray(plain.optical_depth_moment2, np.float64)[lit] / tau[lit]
    assert mu.min() >= 0.0 and lit.sum() > 100
    assert np.all(m2 >= mu * mu * (1 - 1e-5) - 1e-9)


def test_layered_with_moments_uses_the_spread_model(moments):
    _, layered, _ = moments
    channels = modulation.channels_of(layered)
    assert modulation.check_method("auto", channels) == "layered"
    assert modulation.uses_spread(channels)
    # s = 1 is the stored RAF (the model's ratio carried over with weight 1)
    parts = list(modulation.modulate(layered, np.ones(layered.bins), "layered"))
    Fp = np.concatenate([p[2] for p in parts])
    np.testing.assert_allclose(Fp, np.asarray(layered.attenuation, np.float64).reshape(
        -1, layered.bins), atol=2e-6)
    img = raf.reconstruct(layered, "viridis", opacity_scale=0.5)
    assert np.isfinite(img).all()
