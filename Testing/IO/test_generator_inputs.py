"""The generator's handling of awkward inputs, through real pvbatch (and mpiexec for --sym):
negative numbers as option values (pvbatch rewrites "-20" to "--20"), --bins 1 end to end,
pvbatch --sym refused, and one-line errors (exit status 2, no traceback, nothing written) for
inputs that used to raise: a source: input with --dims, a source property with the wrong number
of values, -o . inside a store, a corrupt .vti, a bad option value.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))

import raf  # noqa: E402

PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
GENERATE = str(ROOT / "Python" / "raf_generate.py")

pytestmark = pytest.mark.skipif(not os.environ.get("RAF_PLUGIN"),
                                reason="RAF_PLUGIN not set (CTest sets it to the built plugin)")


def generate(*args, cwd=None, mpi=None):
    args = [str(a) for a in args]
    if "--encoding" not in args:  # exact values and sizes: float32, not the compact default
        args += ["--encoding", "float32"]
    cmd = [PVBATCH] + (["--sym"] if mpi else []) + [GENERATE] + args
    if mpi:
        cmd = [MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-np", str(mpi)] + cmd
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=cwd)
    assert "Traceback" not in p.stderr, p.stderr
    return p


def one_error(p):
    """The script's error line; there must be exactly one (pvbatch's own WARN lines aside)."""
    lines = [ln for ln in p.stderr.splitlines() if "error:" in ln]
    assert len(lines) == 1, p.stderr
    return lines[0]


def test_negative_numbers_are_values(tmp_path):
    a = generate("source:Wavelet", "--bins", 4, "--size", 12, 10, "--range", -20, 300,
                 "--azimuth", -30, "--elevation", -10, "-o", tmp_path / "neg.raf")
    assert a.returncode == 0, a.stderr
    b = generate("source:Wavelet", "--bins", 4, "--size", 12, 10, "--range", "-2e1", "3e2",
                 "--azimuth", 330, "--elevation", "-1e1", "-o", tmp_path / "pos.raf")
    assert b.returncode == 0, b.stderr
    ea, eb = raf.open(tmp_path / "neg.raf"), raf.open(tmp_path / "pos.raf")
    assert ea.range == (-20.0, 300.0) == eb.range
    # -30 degrees of azimuth is +330: the same camera, so the same image.
    np.testing.assert_allclose(ea.meta["camera"]["position"], eb.meta["camera"]["position"],
                               atol=1e-9)
    np.testing.assert_allclose(ea.attenuation, eb.attenuation, atol=1e-6)


def test_one_bin_end_to_end(tmp_path):
    one = generate("source:Wavelet", "--bins", 1, "--size", 9, 7, "--range", 0, 400,
                   "--channels", "depth,tau", "-o", tmp_path / "one.raf")
    assert one.returncode == 0, one.stderr
    two = generate("source:Wavelet", "--bins", 2, "--size", 9, 7, "--range", 0, 400,
                   "-o", tmp_path / "two.raf")
    assert two.returncode == 0, two.stderr
    e1, e2 = raf.open(tmp_path / "one.raf"), raf.open(tmp_path / "two.raf")
    assert e1.attenuation.shape == (7, 9, 1) and e1.depth_moment.shape == (7, 9, 1)
    # Every sample lies in the one bin: F + T = 1, and F is the sum of two half-range bins.
    np.testing.assert_allclose(e1.attenuation[..., 0] + e1.transmittance, 1.0, atol=1e-5)
    np.testing.assert_allclose(e1.attenuation[..., 0], e2.attenuation.sum(axis=2), atol=1e-5)
    raf.reconstruct(e1, "viridis")


def test_symmetric_pvbatch_is_refused(tmp_path):
    p = generate("source:Wavelet", "--size", 8, 8, "-o", tmp_path / "sym.raf", mpi=2)
    assert p.returncode != 0
    assert "--sym is not supported" in one_error(p)
    assert not (tmp_path / "sym.raf").exists()


@pytest.mark.parametrize("args, words", [
    (["source:Wavelet", "--dims", 2, 2, 2, "--dtype", "uint8"], "raw files only"),
    (["source:Wavelet:WholeExtent=[1,2]"], "requires 6 values"),
    (["source:Wavelet", "--bins", "many"], "see raf_generate.py --help"),
    (["source:Wavelet", "--size", 8], "see raf_generate.py --help"),
])
def test_one_line_errors(tmp_path, args, words):
    p = generate(*args, "-o", tmp_path / "x.raf")
    assert p.returncode == 2 and words in one_error(p)
    assert not (tmp_path / "x.raf").exists()
    assert not list(tmp_path.glob(".*partial*"))


def test_output_dot_inside_a_store_is_refused(tmp_path):
    store = tmp_path / "s.raf"
    assert generate("source:Wavelet", "--size", 6, 5, "-o", store).returncode == 0
    before = sorted(p.name for p in store.rglob("*"))
    p = generate("source:Wavelet", "--size", 6, 5, "-o", ".", "--overwrite", cwd=store)
    assert p.returncode == 2 and "current directory" in one_error(p)
    assert sorted(p.name for p in store.rglob("*")) == before
    raf.open(store)


def test_corrupt_vti_is_reported_as_unreadable(tmp_path):
    good = tmp_path / "good.vti"
    good.write_text('<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian">\n'
                    '  <ImageData WholeExtent="0 1 0 1 0 1" Origin="0 0 0" Spacing="1 1 1">\n'
                    '    <Piece Extent="0 1 0 1 0 1">\n      <PointData Scalars="v">\n'
                    '        <DataArray type="Float32" Name="v" format="ascii">')
    p = generate(good, "--size", 6, 5, "-o", tmp_path / "v.raf")
    assert p.returncode == 2 and "cannot read it" in one_error(p)
    assert p.stderr.count("ERR|") == 0, p.stderr


def test_far_origin_is_accepted(tmp_path):
    raw = tmp_path / "v.raw"
    raw.write_bytes(bytes(range(8)))
    p = generate(raw, "--dims", 2, 2, 2, "--dtype", "uint8", "--origin", "1e20", 0, 0,
                 "--size", 6, 5, "-o", tmp_path / "far.raf")
    assert p.returncode == 0, p.stderr
    assert raf.open(tmp_path / "far.raf").meta["source"]["origin"][0] == 1e20


def test_work_is_bounded_before_rendering(tmp_path):
    import time
    start = time.monotonic()
    p = generate("source:Wavelet", "--size", 8, 8, "--sample-distance", "1e-300",
                 "-o", tmp_path / "slow.raf")
    assert p.returncode == 2 and "samples per ray" in one_error(p)
    assert time.monotonic() - start < 120  # it ran 240 s before it was killed, once
    # The limit is the diagonal (34.6 for the default Wavelet) over the sample distance.
    p = generate("source:Wavelet", "--size", 4, 4, "--sample-distance", 0.001,
                 "--max-samples-per-ray", 3.4e4, "-o", tmp_path / "a.raf")
    assert p.returncode == 2 and "34641 samples per ray" in one_error(p)
    p = generate("source:Wavelet", "--size", 4, 4, "--sample-distance", 0.001,
                 "--max-samples-per-ray", 3.5e4, "-o", tmp_path / "b.raf")
    assert p.returncode == 0, p.stderr
    assert raf.open(tmp_path / "b.raf").meta["sample_distance"] == 0.001
    # 3 views x 100 x 100 pixels x (16 bins + T) x 4 bytes = 2,040,000 bytes.
    p = generate("source:Wavelet", "--size", 100, 100, "--views", 3, "--max-store-size",
                 2039999, "-o", tmp_path / "c.raf")
    assert p.returncode == 2 and "--max-store-size 2039999" in one_error(p)
    assert "store of 1.95 MiB" in one_error(p)
    # Sizes with a unit; the compressed encodings are bounded by their 16-bit samples: per plane
    # n = 2 x 100 x (100 + 1) = 20,200 bytes of samples and filter bytes, zlib's deflateBound
    # n + n/8 + n/256 + n/512 + 10 = 22,852, PNG framing 128: 17 planes x 3 views x 22,980 =
    # 1,171,980 bytes = 1.12 MiB.
    p = generate("source:Wavelet", "--size", 100, 100, "--views", 3, "--max-store-size", "900K",
                 "--encoding", "png16-log", "-o", tmp_path / "c.raf")
    assert p.returncode == 2 and "up to 1.12 MiB" in one_error(p), p.stderr
    # png-depth without channels (the default) is checked by its typical size, float32's / 12:
    # 2,040,000 / 12 bytes = 166.02 KiB; its bound is that of png16-log (17 planes of 16-bit
    # samples), 1.12 MiB.
    p = generate("source:Wavelet", "--size", 100, 100, "--views", 3, "--max-store-size", "160K",
                 "--encoding", "png-depth", "-o", tmp_path / "c.raf")
    assert p.returncode == 2 and "about 166.02 KiB (at most 1.12 MiB)" in one_error(p), p.stderr
    p = generate("source:Wavelet", "--size", 4, 4, "--max-store-size", "lots",
                 "-o", tmp_path / "c.raf")
    assert p.returncode == 2 and "--max-store-size: expected a size" in one_error(p)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["b.raf"]
