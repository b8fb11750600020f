"""Depth layers from the renderer, end to end: ``raf_generate.py --depth-layers L`` (the filter's
DepthLayers) on 1, 2, 3, 4, 5, 6 and 8 MPI processes against the serial store without layers
(5 and 6: 2-3 swap with a 2-group and a 3-group, non-powers of two other than 3).

The truth is the unlayered serial store of the same volume and view: the stored layers composed
front to back with the contract's operator must give it within 1e-6 (relative to values above 1),
the entry's own arrays too, and every layer on P processes must be the serial layer (the fine
slabs are fixed in space, so each process's samples of a slab are an interval of that slab's
samples, and the per-pixel intervals are chosen from exact integer optical depths).
For every encoding (all nine, the default png-depth included), the layered and unlayered stores
are written again in that encoding (``raf.encode``): the layered entry's arrays equal the
unlayered entry's within 1e-6 (the layered render computes the whole ray's RAF with the same
operations, and the encoding sees the same floats), every stored layer is within the bound its
encoding documents of the float32 store's layer, and the layers compose to the float32 layers
composed within that bound carried through the compositing operator (layer_bounds.py: float32
is the one held to 1e-6). With depth channels png-light and png-depth store every array in
png16-log; without them (a second pair of stores) F and T of every layer are png-light's and
png-depth's own codes in the layer's own planes, which is checked as well.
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
sys.path.insert(0, str(Path(__file__).resolve().parent))
import layer_bounds  # noqa: E402
from store_records import record_files  # noqa: E402
import raf  # noqa: E402
import volumes  # noqa: E402
from raf import depthlayers, modulation  # noqa: E402
from raf.encodings import ENCODINGS as ALL_ENCODINGS  # noqa: E402

VOLUME, RAW = volumes.analytic("blobs41")
GENERATE = ROOT / "Python" / "raf_generate.py"
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"), OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
LAYERS = 4
VIEW = [*RAW, "--bins", "6", "--size", "40", "32", "--azimuth", "35", "--elevation", "25",
        "--threads", "1"]
ARGS = [*VIEW, "--channels", "depth,tau"]
NAMES = ("attenuation", "transmittance", "depth_moment", "optical_depth")
ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log", "png-light",
             "png-depth")
#: the encodings that code F and T themselves when the entry has no depth channels
LIGHT_AND_DEPTH = ("png-light", "png-depth")


def test_every_encoding_is_tested():
    assert sorted(ENCODINGS) == sorted(ALL_ENCODINGS)


def generate(out, processes=1, extra=(), args=ARGS):
    if "--encoding" not in map(str, extra):  # compared exactly: float32, not the default
        extra = (*extra, "--encoding", "float32")
    cmd = [PVBATCH, str(GENERATE), str(VOLUME), *args, *extra, "-o", str(out)]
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
    # the boundaries are the fractions 0, 1/L, ..., 1 of the pixel's log(1 + accumulated
    # optical depth) at which the per-pixel intervals close (docs/conventions.md item 16)
    np.testing.assert_allclose(layered.layer_boundaries, np.arange(LAYERS + 1) / LAYERS,
                               rtol=0, atol=1e-15)
    # auto picks the layered method, and it reproduces the unmodulated image
    assert modulation.check_method("auto", modulation.channels_of(layered)) == "layered"
    img = raf.reconstruct(layered, "viridis", opacity_scale=1.0)
    np.testing.assert_allclose(img, raf.reconstruct(plain, "viridis"), atol=1e-5)


@pytest.mark.parametrize("processes", [2, 3, 4, 5, 6, 8])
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


def entry_and_layer_records(entry):
    """The array records of the entry and of each of its layers."""
    return [entry.meta["arrays"]] + list(entry.meta["depth_layers"]["arrays"])


def check_lossy_layers(layered, f32_layered, encoding):
    """The layers of a lossy store within their encoding's bound of the float32 store's
    layers, composed within the composed bound of the float32 layers composed (the float32
    store is the truth, not the lossy store's own unlayered entry); the check saw the loss."""
    worst = layer_bounds.check_layers(layered, f32_layered, encoding)
    assert max(worst.values()) > 0, "%s: no loss at all, the check compared a store to itself" \
        % encoding


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_every_encoding_keeps_the_layers(serial, encoding, tmp_path):
    d, f32_plain, f32_layered = serial
    plain = raf.encode(raf.open(d / "plain.raf"), tmp_path / "plain.raf", encoding).single()
    layered = raf.encode(raf.open(d / "layered.raf"), tmp_path / "layered.raf", encoding).single()
    assert layered.depth_layers == LAYERS and layered.encoding == encoding
    # what the store holds: with depth channels png-light and png-depth (the default) store
    # every array, F and T included, in png16-log (docs/format.md), in the entry and in every
    # layer, each layer in its own planes
    held = "png16-log" if encoding in LIGHT_AND_DEPTH else encoding
    for l, records in enumerate(entry_and_layer_records(layered)):
        assert layer_bounds.record_encoding(records["attenuation"]) == held, (l, records)
        if encoding in LIGHT_AND_DEPTH:
            assert {layer_bounds.record_encoding(r) for r in records.values()} == {held}
        if l > 0:
            assert all(f.startswith("layer_%02d/" % (l - 1)) for n in NAMES
                       for f in record_files(records[n])), records
    for n in NAMES:
        close(getattr(layered, n), getattr(plain, n), "%s entry %s" % (encoding, n))
    if encoding == "float32":
        # lossless: the layers compose to the unlayered store within 1e-6
        composed = depthlayers.compose(layered.layers)
        for n in NAMES:
            close(composed[n], getattr(f32_plain, n), "float32 composed " + n)
    else:
        check_lossy_layers(layered, f32_layered, encoding)
    assert modulation.check_method("auto", modulation.channels_of(layered)) == "layered"
    img = raf.reconstruct(layered, "viridis", opacity_scale=0.5)
    assert np.isfinite(img).all()


@pytest.fixture(scope="module")
def without_channels(tmp_path_factory):
    """The same volume and view without depth channels (the generator's default channels):
    unlayered and layered, float32."""
    d = tmp_path_factory.mktemp("nochannels")
    plain = generate(d / "plain.raf", args=VIEW)
    layered = generate(d / "layered.raf", extra=["--depth-layers", str(LAYERS)], args=VIEW)
    return d, plain, layered


@pytest.mark.parametrize("encoding", LIGHT_AND_DEPTH)
def test_light_and_depth_codes_in_every_layer(without_channels, encoding, tmp_path):
    """Without depth channels png-light and png-depth code F and T themselves: every layer is an
    attenuation function (its T counted from its first sample, T + sum F = 1), so png-depth's
    optical-depth codes apply to every layer as to the entry, each layer in its own planes
    (png-depth's T record lists the layer's own F planes, png-light's F record names the layer's
    own T plane); the layers decode within the encoding's bound of the float32 layers and
    compose within the carried bound of the float32 layers composed, which compose to the
    unlayered store within 1e-6."""
    d, f32_plain, f32_layered = without_channels
    assert tuple(f32_layered.channels) == () and f32_layered.depth_layers == LAYERS
    composed = depthlayers.compose(f32_layered.layers)
    for n in ("attenuation", "transmittance"):
        close(composed[n], getattr(f32_plain, n), "float32 composed " + n)
    plain = raf.encode(raf.open(d / "plain.raf"), tmp_path / "plain.raf", encoding).single()
    layered = raf.encode(raf.open(d / "layered.raf"), tmp_path / "layered.raf", encoding).single()
    assert layered.depth_layers == LAYERS and layered.encoding == encoding
    for l, records in enumerate(entry_and_layer_records(layered)):
        assert sorted(records) == ["attenuation", "transmittance"], records
        rf, rt = records["attenuation"], records["transmittance"]
        assert layer_bounds.record_encoding(rf) == layer_bounds.record_encoding(rt) == encoding, \
            (l, records)
        if encoding == "png-depth":
            assert rt["files"] == rf["files"], rt  # T has no plane: the layer's F planes
        else:
            assert rf["transmittance"] == rt["files"][0], rf
        if l > 0:
            assert all(f.startswith("layer_%02d/" % (l - 1)) for f in record_files(rf)), rf
        assert all((layered.path / f).is_file() for f in record_files(rf)), rf
    for n in ("attenuation", "transmittance"):
        close(getattr(layered, n), getattr(plain, n), "%s entry %s" % (encoding, n))
    check_lossy_layers(layered, f32_layered, encoding)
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
