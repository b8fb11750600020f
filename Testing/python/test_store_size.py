"""The store-size estimate the generator prints and checks before rendering
(raf.encodings.sizes): exact for float32, an upper bound for every compressed encoding, held
against the bytes the writer really writes, including for incompressible (random) data."""

import numpy as np
import pytest

import raf
from raf import encodings
from raf.encodings import sizes


def entry(rng, height, width, bins, channels):
    f = rng.random((height, width, bins)).astype(np.float32) / bins
    arrays = dict(attenuation=f, transmittance=1 - f.sum(axis=2))
    if channels:
        arrays.update(depth_moment=f * rng.random(f.shape).astype(np.float32),
                      optical_depth=rng.random(f.shape).astype(np.float32))
    return arrays


def written_and_bound(tmp_path, encoding, seed, height, width, bins, channels):
    """The payload bytes of a random entry written in ``encoding``, and the size module's bound
    for it."""
    arrays = entry(np.random.default_rng(seed), height, width, bins, channels)
    store = raf.write_store(tmp_path / "s.raf", dict(time_step=0, time=0.0, view=0,
                                                     meta={"range": [0, 1]}, **arrays),
                            encoding=encoding)
    written = sum(store.single().payload_bytes().values())
    params = encodings.check_params(encoding, None, bins, "test")
    return written, sizes.entry_bound(encoding, params, width, height, bins, 2 if channels else 0)


@pytest.mark.parametrize("encoding", encodings.ENCODINGS)
@pytest.mark.parametrize("channels", [False, True])
def test_estimate_bounds_the_written_payloads(tmp_path, encoding, channels):
    height, width, bins = 23, 37, 5
    written, bound = written_and_bound(tmp_path, encoding, 3, height, width, bins, channels)
    if encoding == "float32":
        assert bound == written == 4 * height * width * (bins * (3 if channels else 1) + 1)
    else:
        assert written <= bound
        # ... and not a loose bound on data that does not compress: within 2x of it. png-depth
        # and png-light without channels: their codes mostly fit one byte (W x H planes; png-depth
        # has no T plane, and its bins behind others get coarser steps as light runs out), while
        # the bound counts two bytes a code (W x 2H planes, when codes pass 255): within 3x.
        slack = 3 if encoding in ("png-depth", "png-light") and not channels else 2
        assert bound < slack * written or encoding in ("gmm", "gmm-fixed", "kde")


def test_ground_truth_bound(tmp_path):
    rng = np.random.default_rng(4)
    h, w = 19, 31
    arrays = entry(rng, h, w, 3, False)
    gt = {"rgb": rng.random((h, w, 3)), "transmittance": rng.random((h, w)),
          "color": [[0, 0, 0, 0], [1, 1, 1, 1]], "opacity": [[0, 0], [1, 1]],
          "background": [0, 0, 0]}
    e = raf.write_store(tmp_path / "s.raf", dict(time_step=0, time=0.0, view=0,
                                                 meta={"range": [0, 1]}, ground_truth=gt,
                                                 **arrays)).single()
    files = [p for p in e.path.iterdir() if p.name.startswith("ground_truth")]
    written = sum(p.stat().st_size for p in files)
    assert 4 * h * w * 4 < written <= sizes.ground_truth_bytes(w, h)


@pytest.mark.parametrize("encoding", ["png8", "png16", "png-light", "png-depth"])
def test_bound_holds_for_incompressible_planes_at_full_size(tmp_path, encoding):
    """Random codes do not compress, so deflate's growth over the raw samples shows: at 512^2
    it exceeded a bound of 5 bytes a 16 KiB block; zlib's own bound holds. (F random, each bin
    below 1/bins, so F + T = 1 and png-depth codes it, not its png-light fallback.)"""
    written, bound = written_and_bound(tmp_path, encoding, 5, 512, 512, 2, False)
    assert written <= bound
