"""preview.png, the picture data.csv lists for an entry without a ground-truth image
(docs/format.md, "data.csv"): the entry reconstructed with the default colour map over black,
box-reduced to at most 256 pixels a side. The truth here is raf.reconstruct of the stored
entry, reduced by explicit loops over the blocks."""

import math

import numpy as np
import pytest

from conftest import base_meta

import raf
from raf.writer import preview


def random_raf(height, width, bins, seed=0):
    """A RAF with sum_k F + T = 1: random light per bin, some pixels empty."""
    rng = np.random.default_rng(seed)
    F = rng.uniform(0.0, 1.0, (height, width, bins)) ** 3
    F *= rng.uniform(0.0, 1.0, (height, width, 1)) / F.sum(axis=2, keepdims=True)
    F[: height // 5] = 0.0
    T = 1.0 - F.sum(axis=2)
    return F, T


def reduced_truth(image, f):
    """The mean of each f x f block of ``image`` (smaller blocks at the far edges), by loops."""
    height, width = image.shape[:2]
    out = np.empty((math.ceil(height / f), math.ceil(width / f), 3))
    for j in range(out.shape[0]):
        for i in range(out.shape[1]):
            out[j, i] = image[j * f:(j + 1) * f, i * f:(i + 1) * f].reshape(-1, 3).mean(axis=0)
    return raf.to_uint8(out)


@pytest.mark.parametrize("size", [(7, 5), (256, 256), (601, 257), (300, 700)])
def test_preview_is_the_reduced_reconstruction(tmp_path, size):
    width, height = size
    F, T = random_raf(height, width, 6, seed=width)
    raf.write_store(tmp_path / "s.raf", [dict(time_step=0, time=0.0, view=0, attenuation=F,
                                              transmittance=T, meta=base_meta(0.0, 1.0))],
                    encoding="float32")
    entry = raf.open(tmp_path / "s.raf").single()
    got = raf.read_png(entry.path / "preview.png")
    f = max(1, math.ceil(max(width, height) / 256))
    assert got.shape == (math.ceil(height / f), math.ceil(width / f), 3)
    assert max(got.shape[:2]) <= 256
    want = reduced_truth(raf.reconstruct(entry, preview.COLORMAP, preview.BACKGROUND), f)
    assert np.abs(got.astype(int) - want.astype(int)).max() <= 1
    assert got.max() > 0  # the RAF is not all dark
    rows = (tmp_path / "s.raf" / "data.csv").read_text().splitlines()
    assert rows[1].split(",")[5] == "t000000_v000/preview.png"


def test_preview_of_a_compact_entry_within_its_encoding_error(tmp_path):
    F, T = random_raf(40, 50, 8, seed=3)
    raf.write_store(tmp_path / "s.raf", [dict(time_step=0, time=0.0, view=0, attenuation=F,
                                              transmittance=T, meta=base_meta(0.0, 1.0))],
                    encoding="png16-log")
    entry = raf.open(tmp_path / "s.raf").single()
    got = raf.read_png(entry.path / "preview.png")
    want = raf.to_uint8(raf.reconstruct(entry, preview.COLORMAP, preview.BACKGROUND))
    assert np.abs(got.astype(int) - want.astype(int)).max() <= 1


def test_entries_with_a_ground_truth_image_get_no_preview(tmp_path):
    F, T = random_raf(6, 7, 3)
    gt = {"rgb": np.einsum("yxk,kc->yxc", F, np.eye(3)), "transmittance": T,
          "color": [[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]], "opacity": [[0.0, 0.0], [1.0, 1.0]],
          "background": [0.0, 0.0, 0.0]}
    base = dict(time=0.0, view=0, attenuation=F, transmittance=T, meta=base_meta(0.0, 1.0))
    raf.write_store(tmp_path / "s.raf", [dict(base, time_step=0, ground_truth=gt),
                                         dict(base, time_step=1, ground_truth=dict(gt, png=False))])
    s = raf.open(tmp_path / "s.raf")
    assert not (s.entry(0, 0).path / "preview.png").exists()
    assert (s.entry(0, 0).path / "ground_truth.png").exists()
    assert (s.entry(1, 0).path / "preview.png").exists()  # a ground truth without an image
    rows = (tmp_path / "s.raf" / "data.csv").read_text().splitlines()[1:]
    assert [r.split(",")[5] for r in rows] == ["t000000_v000/ground_truth.png",
                                               "t000001_v000/preview.png"]


def test_preview_colours_are_the_colour_map_at_the_bin_centres():
    """One fully lit bin per pixel column: the preview shows that bin's colour of the map."""
    bins = 5
    F = np.zeros((4, bins, bins))
    for k in range(bins):
        F[:, k, k] = 1.0
    img = preview.preview_image(F, np.zeros((4, bins)))
    points = raf.tf.colormap(preview.COLORMAP)
    x = np.array([p[0] for p in points])
    for k in range(bins):
        want = [np.interp((k + 0.5) / bins, x, [p[c] for p in points]) for c in (1, 2, 3)]
        assert np.abs(img[0, k].astype(int) - raf.to_uint8(np.array(want)).astype(int)).max() == 0
