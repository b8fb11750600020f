"""The C++ store library (Library/Store) and the Python package read and write the same stores.

Run by Debian's Python with ``RAF_STORE_TOOL`` naming the ``rafStoreTool`` driver (CTest sets
it): stores written by :func:`raf.write_store` in every encoding are decoded by the C++ reader
and must equal :func:`raf.open`'s arrays; stores written by the C++ writer are read by
:func:`raf.open` and must equal what :func:`raf.encode` makes of the same data (exactly for the
lossless and quantising encodings, whose metadata and file contents are even byte-identical, and
within a few quanta for the model fits); appends from both languages build one store.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import raf
from raf import depthlayers

TOOL = os.environ.get("RAF_STORE_TOOL")
pytestmark = pytest.mark.skipif(not TOOL, reason="RAF_STORE_TOOL (rafStoreTool) not given")
ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log", "png-light",
             "png-depth")
PAYLOADS = ("attenuation", "transmittance", "depth_moment", "optical_depth")


def tool(*args, expect_ok=True):
    """Run rafStoreTool; a failure shows its message."""
    done = subprocess.run([TOOL, *map(str, args)], capture_output=True, text=True, timeout=120)
    if expect_ok:
        assert done.returncode == 0, done.stderr
    return done


def composite(rng, height, width, bins, samples, opaque_sample, max_alpha, moments=False):
    """The RAF of random samples by the contract's formulas: at each pixel the samples of
    indices ``samples``, sample i at depth 0.5 i, with an opacity drawn in [0, max_alpha) and a
    bin; pixel (0, 0)'s sample ``opaque_sample`` (None: none) has opacity 1 (Tau = +inf). With
    ``moments`` also the optical-depth moments M1 = sum tau w and M2 = sum tau w^2, w = 0.5 i +
    0.25 the sample's depth from the moment origin."""
    F = np.zeros((height, width, bins))
    D, Tau, M1, M2 = (np.zeros_like(F) for _ in range(4))
    T = np.ones((height, width))
    for y in range(height):
        for x in range(width):
            t = 1.0
            for i in samples:
                a = 1.0 if (y == x == 0 and i == opaque_sample) else rng.uniform(0.0, max_alpha)
                k = rng.integers(bins)
                tau = np.inf if a >= 1.0 else -np.log1p(-a)
                w = 0.5 * i + 0.25
                F[y, x, k] += a * t
                D[y, x, k] += a * t * 0.5 * i
                Tau[y, x, k] += tau
                M1[y, x, k] += tau * w
                M2[y, x, k] += tau * w * w
                t *= 1.0 - a
            T[y, x] = t
    arrays = {"attenuation": F, "transmittance": T, "depth_moment": D, "optical_depth": Tau}
    if moments:
        arrays.update(optical_depth_moment1=M1, optical_depth_moment2=M2)
    return arrays


def entry(time_step, view, height=5, width=7, bins=6, seed=0, opaque=True, ground_truth=True):
    """Keyword fields of a synthetic entry of 6 samples a ray, composited by the contract's
    formulas; with ``opaque`` one sample of opacity 1 (Tau = +inf). Metadata keys are in the
    order the C++ writer writes them, so that both writers produce the same meta.json text."""
    rng = np.random.default_rng(seed)
    arrays = composite(rng, height, width, bins, range(6), 5 if opaque else None, 0.4)
    F, T = arrays["attenuation"], arrays["transmittance"]
    meta = {
        "array": "density", "component": 0, "range": [0.0, 2.5], "range_mode": "custom",
        "camera": {"position": [0.0, 0.0, 5.0], "focal_point": [0.0, 0.0, 0.0],
                   "view_up": [0.0, 1.0, 0.0], "view_angle": 30.0,
                   "parallel_projection": False, "parallel_scale": 1.0},
        "opacity": [[0.0, 0.0], [2.5, 0.5]],
        "sample_distance": 0.5, "unit_distance": 1.0,
        "timings": {"total_s": 0.125, "samples": 1234, "threads": 2},
        "source": {"input": "synthetic", "dims": [8, 8, 8]},
        "compositing": {"strategy": "2-3 swap", "bytes_sent_rank0": 0},
        "generator": "cross-language test",
    }
    fields = dict(time_step=time_step, view=view, time=time_step / 10.0, **arrays, meta=meta)
    if ground_truth:
        k = np.arange(bins) / max(bins - 1, 1)
        colors = np.stack([k, 1.0 - k, 0.5 + 0.25 * k], axis=1)
        fields["ground_truth"] = {
            "rgb": np.einsum("yxk,kc->yxc", F, colors), "transmittance": T,
            "color": [[0.0, 0.0, 0.0, 0.0], [2.5, 1.0, 0.5, 0.25]],
            "opacity": [[0.0, 0.0], [2.5, 0.5]], "background": [1.0, 1.0, 1.0]}
    return fields


def entries():
    return [entry(0, 0, seed=1), entry(1, 0, seed=2, ground_truth=False),
            entry(0, 1, seed=3, opaque=False)]


def dumped(out, records):
    """{name: array} of the float32 files the C++ reader dumped into ``out``."""
    return {name: np.fromfile(Path(out) / rec["file"], "<f4").reshape(rec["shape"])
            for name, rec in records.items()}


def cpp_arrays(store, out):
    """{(time_step, view): {name: array}} decoded by the C++ reader."""
    tool("dump", store, out)
    summary = json.loads((Path(out) / "summary.json").read_text())
    result = {(e["time_step"], e["view"]): dumped(out, e["arrays"]) for e in summary["entries"]}
    return summary, result


def encode_both(tmp_path, entries, encoding):
    """Write ``entries`` to a float32 store and encode it in ``encoding`` with the C++ writer
    and with raf.encode; return the source, the C++ and the Python stores."""
    source = tmp_path / "source.raf"
    raf.write_store(source, entries)
    cpp, py = tmp_path / "cpp.raf", tmp_path / "py.raf"
    tool("encode", source, cpp, encoding)
    raf.encode(source, py, encoding)
    return source, cpp, py


def python_arrays(store):
    """The same, decoded by raf.open."""
    result = {}
    for e in raf.open(store):
        arrays = {name: getattr(e, name) for name in PAYLOADS if getattr(e, name) is not None}
        if e.ground_truth is not None:
            arrays["ground_truth_rgb"] = e.ground_truth.rgb
            arrays["ground_truth_transmittance"] = e.ground_truth.transmittance
        result[(e.time_step, e.view)] = arrays
    return result


def assert_same(got, want, encoding, atol=0.0, rtol=0.0):
    assert got.keys() == want.keys()
    for key in want:
        assert got[key].keys() == want[key].keys(), key
        for name in want[key]:
            a, b = got[key][name], want[key][name]
            assert a.shape == b.shape and a.dtype == b.dtype == np.float32, (key, name)
            if atol == 0.0 and rtol == 0.0:
                np.testing.assert_array_equal(a, b, err_msg="%s %s %s" % (encoding, key, name))
            else:
                np.testing.assert_allclose(a, b, rtol=rtol, atol=atol,
                                           err_msg="%s %s %s" % (encoding, key, name))


def model_tolerance(encoding):
    """How far two decoders may differ on the same files: 0 where decoding is elementwise;
    float32 rounding of differently ordered sums for the mixtures and kernel estimates."""
    return 0.0 if encoding in ("float32", "png16", "png8") else 2e-7  # png-light: pow's last bit


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_cpp_reads_python_stores(tmp_path, encoding):
    store = tmp_path / "py.raf"
    raf.write_store(store, entries(), encoding=encoding)
    summary, got = cpp_arrays(store, tmp_path / "dump")
    assert summary["is_store"] is True
    assert [e["encoding"] for e in summary["entries"]] == [encoding] * 3
    assert_same(got, python_arrays(store), encoding, model_tolerance(encoding))
    # The descriptive metadata comes through the C++ reader too.
    described = summary["entries"][0]["describe"]
    assert described["range"] == [0.0, 2.5] and described["has_camera"] is True
    assert described["extra"] == {"compositing": {"strategy": "2-3 swap", "bytes_sent_rank0": 0}}


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_python_reads_cpp_stores(tmp_path, encoding):
    _, cpp, py = encode_both(tmp_path, entries(), encoding)
    read_cpp = python_arrays(cpp)
    # The same data and the same algorithm: exactly the same values for the quantising encodings;
    # the fits may differ by a quantum where differently ordered sums round a code the other way.
    # png16-log: C's log and numpy's may round a code differently (one step, 0.4 %), and the
    # depth codes follow the attenuation's.
    # png-light: C's pow and numpy's likewise (one code: at most 0.0015 in light).
    assert_same(read_cpp, python_arrays(py), encoding,
                0.0 if encoding in ("float32", "png16", "png8", "png16-log")
                else 0.002 if encoding in ("png-light", "png-depth") else 1e-4,
                0.02 if encoding == "png16-log" else 0.0)
    # And both readers agree on the files the C++ writer made.
    _, got = cpp_arrays(cpp, tmp_path / "dump")
    assert_same(got, read_cpp, encoding, model_tolerance(encoding))
    for e in raf.open(cpp):
        assert e.encoding == encoding and e.meta["generator"] == "cross-language test"


def assert_same_files(cpp, py):
    """Both stores hold the same files, with the same bytes, except PNGs: the same samples
    (the compressed bytes are zlib's choice). Returns the files (relative paths, sorted)."""
    files = sorted(p.relative_to(py) for p in py.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(cpp) for p in cpp.rglob("*") if p.is_file())
    for rel in files:
        a, b = (cpp / rel), (py / rel)
        if rel.suffix == ".png":
            np.testing.assert_array_equal(raf.read_png(a), raf.read_png(b), err_msg=str(rel))
        else:
            assert a.read_bytes() == b.read_bytes(), rel
    return files


@pytest.mark.parametrize("encoding", ("float32", "png16", "png8"))
def test_cpp_writes_the_files_python_writes(tmp_path, encoding):
    """For the lossless and quantising encodings the two writers make the same store: the same
    raf.json, data.csv and meta.json text, the same float32 bytes, the same PNG samples (the
    compressed bytes are zlib's choice)."""
    _, cpp, py = encode_both(tmp_path, entries(), encoding)
    assert_same_files(cpp, py)


def test_appends_from_both_languages_make_one_store(tmp_path):
    store = tmp_path / "mixed.raf"
    raf.append_entry(store, **entry(0, 0, seed=4))
    one = tmp_path / "one.raf"
    raf.write_store(one, [entry(1, 0, seed=5)])
    tool("encode", one, store, "png16", "--append")
    raf.append_entry(store, **entry(2, 0, seed=6), encoding="kde")
    two = tmp_path / "two.raf"
    raf.write_store(two, [entry(3, 0, seed=7, ground_truth=False)])
    tool("encode", two, store, "gmm", '{"components": 2}', "--append")
    s = raf.open(store)
    assert [(e.time_step, e.encoding) for e in s] == [(0, "float32"), (1, "png16"), (2, "kde"),
                                                       (3, "gmm")]
    lines = (store / "data.csv").read_text().splitlines()
    assert lines[0] == "time,time_step,view,phi,theta,FILE,FILE_meta"
    assert lines[1:] == ["0.0,0,0,0.0,0.0,t000000_v000/ground_truth.png,t000000_v000/meta.json",
                         "0.1,1,0,0.0,0.0,t000001_v000/ground_truth.png,t000001_v000/meta.json",
                         "0.2,2,0,0.0,0.0,t000002_v000/ground_truth.png,t000002_v000/meta.json",
                         "0.3,3,0,0.0,0.0,t000003_v000/preview.png,t000003_v000/meta.json"]
    _, got = cpp_arrays(store, tmp_path / "dump")
    assert set(got) == {(0, 0), (1, 0), (2, 0), (3, 0)}
    # The C++ appender refuses what the store already holds, as Python's does.
    done = tool("encode", one, store, "float32", "--append", expect_ok=False)
    assert done.returncode == 2 and "already holds time step 1, view 0" in done.stderr


def test_cpp_reader_refuses_damage_like_python(tmp_path):
    store = tmp_path / "bad.raf"
    raf.write_store(store, entries(), encoding="png16")
    png = store / "t000001_v000" / "attenuation" / "bin_003.png"
    png.write_bytes(png.read_bytes()[:-30])
    with pytest.raises(raf.RafError, match="bin_003.png"):
        raf.open(store).entry(1, 0).attenuation
    done = tool("dump", store, tmp_path / "dump", expect_ok=False)
    assert done.returncode == 2
    assert "t000001_v000/meta.json (entry time step 1, view 0)" in done.stderr
    assert "bin_003.png" in done.stderr and "truncated" in done.stderr


# ---------------------------------------------------------------- depth layers (docs/format.md)

LAYERS = 3


def layered_entry(time_step, view, height=5, width=7, bins=6, seed=0, ground_truth=True,
                  moments=False):
    """Keyword fields of a synthetic entry with LAYERS depth layers: each ray's 9 samples, at
    depths 0.5 i, fall into layers of 3 consecutive samples, and each layer is the interval
    RAF of its samples by the contract's formulas (T counted from the layer's first sample,
    depths from the ray origin; with ``moments`` the moments too); the writer composes the
    entry's arrays from them. One sample of opacity 1 (Tau = +inf) in the back layer of pixel
    (0, 0)."""
    rng = np.random.default_rng(seed)
    base = entry(time_step, view, height, width, bins, seed, opaque=False,
                 ground_truth=ground_truth)
    for name in PAYLOADS:
        del base[name]
    base["layers"] = [composite(rng, height, width, bins, range(3 * l, 3 * l + 3), 8, 0.35,
                                moments) for l in range(LAYERS)]
    base["layer_boundaries"] = [0.0, 1.5, 3.0, 4.5]
    return base


def layered_entries():
    return [layered_entry(0, 0, seed=11), layered_entry(1, 0, seed=12, ground_truth=False)]


def python_layers(store):
    """{(time_step, view): [{name: array} per layer]} decoded by raf.open."""
    return {(e.time_step, e.view): [{n: getattr(l, n) for n in PAYLOADS} for l in e.layers]
            for e in raf.open(store)}


def cpp_layers(store, out):
    """The same decoded by the C++ reader, and its summary."""
    summary, _ = cpp_arrays(store, out)
    result = {}
    for e in summary["entries"]:
        result[(e["time_step"], e["view"])] = [dumped(out, layer) for layer in e["layers"]]
    return summary, result


def assert_same_layers(got, want, encoding, atol=0.0, rtol=0.0):
    assert got.keys() == want.keys()
    for key in want:
        assert len(got[key]) == len(want[key]) == LAYERS, key
        assert_same({(key, l): g for l, g in enumerate(got[key])},
                    {(key, l): w for l, w in enumerate(want[key])}, encoding, atol, rtol)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_cpp_reads_python_layered_stores(tmp_path, encoding):
    store = tmp_path / "py.raf"
    raf.write_store(store, layered_entries(), encoding=encoding)
    summary, got = cpp_layers(store, tmp_path / "dump")
    for e in summary["entries"]:
        assert e["depth_layers"] == LAYERS and e["layer_boundaries"] == [0.0, 1.5, 3.0, 4.5]
    assert_same_layers(got, python_layers(store), encoding, model_tolerance(encoding))
    # the entry's own arrays (the composed RAF) too
    assert_same(cpp_arrays(store, tmp_path / "dump2")[1], python_arrays(store), encoding,
                model_tolerance(encoding))


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_python_reads_cpp_layered_stores(tmp_path, encoding):
    """The C++ writer writes layered entries in every encoding as the Python writer does: the
    same decoded layers (exactly where the encoding is elementwise, within a quantum for the
    fits, as for plain entries), and the layers of the float32 store compose to its RAF."""
    source, cpp, py = encode_both(tmp_path, layered_entries(), encoding)
    atol = 0.0 if encoding in ("float32", "png16", "png8", "png16-log") else 1e-4
    rtol = 0.02 if encoding == "png16-log" else 0.0
    assert_same_layers(python_layers(cpp), python_layers(py), encoding, atol, rtol)
    assert_same(python_arrays(cpp), python_arrays(py), encoding, atol, rtol)
    for e, s in zip(raf.open(cpp), raf.open(source)):
        assert e.encoding == encoding and e.depth_layers == LAYERS
        assert e.layer_boundaries == s.layer_boundaries == [0.0, 1.5, 3.0, 4.5]
        if encoding == "float32":
            composed = depthlayers.compose(e.layers)
            for n in PAYLOADS:
                want = np.asarray(getattr(s, n), np.float64)
                finite = np.isfinite(want)
                assert np.array_equal(np.isfinite(composed[n]), finite), n
                err = np.abs(composed[n][finite] - want[finite]) / np.maximum(1.0, np.abs(want[finite]))
                assert err.max() <= 1e-6, (n, err.max())
    # And the C++ reader agrees with raf.open on the files the C++ writer made.
    _, got = cpp_layers(cpp, tmp_path / "dump")
    assert_same_layers(got, python_layers(cpp), encoding, model_tolerance(encoding))


@pytest.mark.parametrize("encoding", ("float32", "png16", "png8"))
def test_cpp_writes_the_layer_files_python_writes(tmp_path, encoding):
    """Layered entries: the same files, meta.json text (depth_layers record and all) and
    payloads from both writers."""
    _, cpp, py = encode_both(tmp_path, layered_entries(), encoding)
    files = assert_same_files(cpp, py)
    assert any(str(f).startswith("t000000_v000/layer_02/") for f in files)


def test_cpp_reader_refuses_bad_layers_like_python(tmp_path):
    """The C++ reader takes Python's decision on damaged depth_layers records."""
    source = tmp_path / "source.raf"
    raf.write_store(source, [layered_entry(0, 0, seed=13)])
    meta_path = source / "t000000_v000" / "meta.json"
    good = json.loads(meta_path.read_text())
    damage = {
        "count": lambda d: d.update(count=65),
        "depth": lambda d: d.update(depth="world"),
        "boundaries": lambda d: d.update(boundaries=[0.0, 2.0, 1.0, 3.0]),
        "short": lambda d: d["arrays"].pop(),
        "extra array": lambda d: d["arrays"][1].update(rgb=d["arrays"][1]["attenuation"]),
        "missing array": lambda d: d["arrays"][2].pop("optical_depth"),
        "outside": lambda d: d["arrays"][0]["attenuation"].update(file="../x.f32"),
        "wrong shape": lambda d: d["arrays"][0]["transmittance"].update(shape=[5, 6]),
    }
    for what, hurt in damage.items():
        doc = json.loads(json.dumps(good))
        hurt(doc["depth_layers"])
        meta_path.write_text(json.dumps(doc))
        with pytest.raises(raf.RafError):
            raf.open(source)
        done = tool("check", source, expect_ok=False)
        assert done.returncode == 2 and "depth_layers" in done.stderr, (what, done.stderr)
    # a truncated layer file: both refuse when decoding, naming it
    meta_path.write_text(json.dumps(good))
    f = source / "t000000_v000" / "layer_01" / "attenuation.f32"
    f.write_bytes(f.read_bytes()[:-4])
    with pytest.raises(raf.RafError, match="layer_01/attenuation.f32"):
        raf.open(source)
    done = tool("check", source, expect_ok=False)
    assert done.returncode == 2 and "layer_01/attenuation.f32" in done.stderr

@pytest.mark.parametrize("size", [(7, 5), (601, 257)])
def test_cpp_preview_is_the_reduced_reconstruction(tmp_path, size):
    """The C++ writer's preview.png (an entry without a ground-truth image, docs/format.md
    "data.csv") is raf.reconstruct of the entry with the default colour map over black, each
    block of f x f pixels averaged (f = ceil(max side / 256)), within 1/255: the colour table
    the C++ library is built with agrees with Python/raf/colormaps.json."""
    width, height = size
    rng = np.random.default_rng(width)
    F = rng.uniform(0.0, 1.0, (height, width, 5)) ** 3
    F *= rng.uniform(0.0, 1.0, (height, width, 1)) / F.sum(axis=2, keepdims=True)
    T = 1.0 - F.sum(axis=2)
    fields = entry(0, 0, ground_truth=False)
    fields.update(attenuation=F, transmittance=T, depth_moment=None, optical_depth=None)
    source, cpp = tmp_path / "source.raf", tmp_path / "cpp.raf"
    raf.write_store(source, [fields])
    tool("encode", source, cpp, "float32")
    e = raf.open(cpp).single()
    got = raf.read_png(e.path / "preview.png")
    image = raf.reconstruct(e, "viridis", (0.0, 0.0, 0.0))
    f = max(1, -(-max(width, height) // 256))
    want = np.empty((-(-height // f), -(-width // f), 3))
    for j in range(want.shape[0]):
        for i in range(want.shape[1]):
            want[j, i] = image[j * f:(j + 1) * f, i * f:(i + 1) * f].reshape(-1, 3).mean(axis=0)
    assert got.shape == want.shape
    assert np.abs(got.astype(int) - raf.to_uint8(want).astype(int)).max() <= 1
    assert (cpp / "data.csv").read_text().splitlines()[1].split(",")[5] == \
        "t000000_v000/preview.png"
    py = raf.read_png(source / "t000000_v000" / "preview.png")
    assert np.abs(py.astype(int) - got.astype(int)).max() <= 1


def without_channels(fields):
    """An entry's (or a layered entry's) fields with F and T only: the generator's default
    store, where png-light and png-depth code F and T themselves."""
    out = {k: v for k, v in fields.items() if k not in ("depth_moment", "optical_depth")}
    if "layers" in out:
        out["layers"] = [{n: layer[n] for n in ("attenuation", "transmittance")}
                         for layer in out["layers"]]
    return out


def plain_arrays(store):
    """{(time_step, view, layer or -1): {"attenuation", "transmittance"}} by raf.open."""
    out = {}
    for e in raf.open(store):
        for i, part in [(-1, e)] + list(enumerate(e.layers or [])):
            out[(e.time_step, e.view, i)] = {n: getattr(part, n)
                                             for n in ("attenuation", "transmittance")}
    return out


def plain_cpp_arrays(store, out):
    """The same decoded by the C++ reader."""
    summary, arrays = cpp_arrays(store, out)
    result = {}
    for e in summary["entries"]:
        key = (e["time_step"], e["view"])
        result[key + (-1,)] = {n: arrays[key][n] for n in ("attenuation", "transmittance")}
        for i, layer in enumerate(e.get("layers") or []):
            result[key + (i,)] = dumped(out, layer)
    return result


@pytest.mark.parametrize("encoding", ["png-light", "png-depth"])
def test_light_and_depth_codes_across_languages(tmp_path, encoding):
    """F and T without channels (plain and layered entries, an opaque pixel among them): each
    language reads the other's files to the same values (the same codes decoded: up to libm's and
    numpy's last bits), both writers make the same codes up to one where their exp, log and pow
    round a tie the other way, and the decoded arrays are within the encoding's bound of the
    float32 original (png-depth: F and T within its step, docs/format.md)."""
    layered = [dict(without_channels(e), view=2) for e in layered_entries()]
    source, cpp, py = encode_both(tmp_path, [without_channels(e) for e in entries()] + layered,
                                  encoding)
    truth = plain_arrays(source)
    for store in (py, cpp):
        for e in raf.open(store):
            assert e.encoding == encoding
            assert {r["encoding"] for r in e.meta["arrays"].values()} == {encoding}
        got = plain_arrays(store)
        assert got.keys() == truth.keys() and len(got) == 3 + 2 + 2 * LAYERS
        assert_same(plain_cpp_arrays(store, tmp_path / ("dump-" + store.name)), got, encoding,
                    2e-7)
        for key in truth:
            for n in ("attenuation", "transmittance"):
                err = np.abs(got[key][n].astype(np.float64) - truth[key][n])
                assert err.max() <= (0.006 if encoding == "png-depth" else 0.01), (key, n)
    assert_same(plain_arrays(cpp), plain_arrays(py), encoding, 0.002)


def test_png_depth_of_what_is_not_an_attenuation_function_is_light_codes(tmp_path):
    """Both writers store F and T of an entry whose pixels do not sum to 1 as png-light."""
    fields = without_channels(entry(0, 0, seed=5))
    fields["attenuation"] = fields["attenuation"] * 1.5
    _, cpp, py = encode_both(tmp_path, [fields], "png-depth")
    for store in (py, cpp):
        e = raf.open(store).single()
        assert e.encoding == "png-depth"
        assert {r["encoding"] for r in e.meta["arrays"].values()} == {"png-light"}
        assert np.abs(e.attenuation - fields["attenuation"]).max() < 0.01
    assert_same(plain_arrays(cpp), plain_arrays(py), "png-depth", 0.002)


# --- the optical-depth moments (docs/format.md, "Optical-depth moments")
MOMENT_PAYLOADS = PAYLOADS + ("optical_depth_moment1", "optical_depth_moment2")


def moment_entry(time_step, view, height=5, width=7, bins=6, seed=0, ground_truth=True):
    """A layered entry (as layered_entry) that also carries the moments: per layer and bin
    M1 = sum tau w and M2 = sum tau w^2 of its samples, w = 0.5 i + 0.25 their depth from the
    moment origin; +inf where Tau is (the opaque sample of pixel (0, 0)). moment_origin sits
    after unit_distance, where the C++ writer puts it."""
    base = layered_entry(time_step, view, height, width, bins, seed, ground_truth, moments=True)
    meta = {}
    for key, value in base["meta"].items():
        meta[key] = value
        if key == "unit_distance":
            meta["moment_origin"] = 3.25
    base["meta"] = meta
    base["layer_boundaries"] = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]
    return base


def moment_entries():
    return [moment_entry(0, 0, seed=21), moment_entry(1, 0, seed=22, ground_truth=False)]


def moment_arrays(store):
    """{(time_step, view, layer or None): {name: array}} of the moments and Tau by raf.open."""
    out = {}
    for e in raf.open(store):
        assert e.moment_origin == 3.25
        out[(e.time_step, e.view, None)] = {n: getattr(e, n) for n in MOMENT_PAYLOADS}
        for l, layer in enumerate(e.layers):
            out[(e.time_step, e.view, l)] = {n: getattr(layer, n) for n in MOMENT_PAYLOADS}
    return out


def cpp_moment_arrays(store, out):
    summary, plain = cpp_arrays(store, out)
    _, layers = cpp_layers(store, out)
    result = {}
    for e in summary["entries"]:
        assert e["moment_origin"] == 3.25
        assert e["channels"] == ["depth_moment", "optical_depth", "optical_depth_moments"]
        key = (e["time_step"], e["view"])
        result[key + (None,)] = {n: plain[key][n] for n in MOMENT_PAYLOADS}
        for l, arrays in enumerate(layers[key]):
            result[key + (l,)] = arrays
    return result


@pytest.mark.parametrize("encoding", ("float32", "png16", "png8"))
def test_cpp_writes_the_moment_files_python_writes(tmp_path, encoding):
    """Entries and layers with the moments: the same files, meta.json text (moment_origin, the
    records' forms) and payloads from both writers."""
    _, cpp, py = encode_both(tmp_path, moment_entries(), encoding)
    files = assert_same_files(cpp, py)
    assert any("optical_depth_moment2" in str(f) for f in files)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_cpp_reads_python_moment_stores(tmp_path, encoding):
    """The C++ reader decodes the moments (entry and layers, forms multiplied back by Tau) as
    raf.open does, in every encoding."""
    store = tmp_path / "py.raf"
    raf.write_store(store, moment_entries(), encoding=encoding)
    got, want = cpp_moment_arrays(store, tmp_path / "dump"), moment_arrays(store)
    assert got.keys() == want.keys()
    for key in want:
        for n in MOMENT_PAYLOADS:
            a, b = got[key][n], want[key][n]
            assert a.dtype == b.dtype == np.float32, (key, n)
            np.testing.assert_array_equal(a, b, err_msg="%s %s %s" % (encoding, key, n))


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_python_reads_cpp_moment_stores(tmp_path, encoding):
    """raf.open reads the moments the C++ writer wrote in every encoding as those the Python
    writer wrote (exactly where the encoding is elementwise; png16-log and the encodings that
    use it for channels within its step: the two writers' log offsets may differ in the last
    bit, as for the other arrays)."""
    _, cpp, py = encode_both(tmp_path, moment_entries(), encoding)
    got, want = moment_arrays(cpp), moment_arrays(py)
    exact = encoding in ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde")
    assert got.keys() == want.keys()
    for key in want:
        for n in MOMENT_PAYLOADS:
            if n == "attenuation" and encoding in ("gmm", "gmm-fixed", "kde"):
                np.testing.assert_allclose(got[key][n], want[key][n], atol=1e-4)
            elif exact:
                np.testing.assert_array_equal(got[key][n], want[key][n],
                                              err_msg="%s %s %s" % (encoding, key, n))
            else:
                np.testing.assert_allclose(got[key][n], want[key][n], rtol=0.005, atol=1e-6,
                                           err_msg="%s %s %s" % (encoding, key, n))
