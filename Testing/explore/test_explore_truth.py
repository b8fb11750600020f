"""Reconstruction from real RAF stores against the DVR ground truth rendered beside them.

Stores of two pairs of volumes are made by
``pvbatch raf_generate.py`` with ``--ground-truth`` (optionally per-bin colours, opacity factors,
or a different opacity function), and ``python -m raf error`` / :func:`raf.accuracy` measure
the reconstruction. The pairs: two analytic volumes (blobs 41^3, Marschner-Lobb 64^3, made by the
test, always run) and two real ones (nucleon 41^3, neghip 64^3 from ../shared/test-data: extra
cases, skipped with a message when that folder is not there). With bin-constant colours and no modulation the reconstruction *is* the
ground truth; otherwise the figures must stay under the bounds below, which were measured on
this project (2-core Debian 12, ParaView 5.11) and set with a margin of about 1.5x, so that a
regression in the methods or the sampler fails. Measured values are in each test's docstring.
"""

import json

import numpy as np
import pytest

import raf
from raf.accuracy import ground_truth_error
from explore_helpers import (TF, TF_NEW_OPACITY, VOLUME_SETS, generate, raf_cli, volume,
                             write_json)

IMAGE = ["--size", "128", "112", "--azimuth", "30", "--elevation", "20"]


@pytest.fixture(scope="module")
def tf(tmp_path_factory):
    d = tmp_path_factory.mktemp("tf")
    return write_json(d / "tf.json", TF), write_json(d / "tf_new.json", TF_NEW_OPACITY)


@pytest.fixture(scope="module", params=sorted(VOLUME_SETS))
def stores(request, tmp_path_factory, tf):
    """name -> store path for one pair of volumes (``"set"`` names the pair); every store has
    depth and tau channels."""
    small, rings = (volume(name) for name in VOLUME_SETS[request.param])
    d = tmp_path_factory.mktemp("stores")
    base, new = tf
    common = ["--bins", "16", *IMAGE, "--opacity", base, "--channels", "depth,tau"]
    out = {"set": request.param}
    out["per_bin"] = generate(small, d / "per_bin.raf", *common, "--ground-truth", base,
                              "--ground-truth-per-bin")
    out["per_sample"] = generate(small, d / "per_sample.raf", *common, "--ground-truth", base)
    out["half"] = generate(small, d / "half.raf", *common, "--ground-truth", base,
                           "--ground-truth-per-bin", "--ground-truth-opacity-scale", "0.5")
    out["double"] = generate(small, d / "double.raf", *common, "--ground-truth", base,
                             "--ground-truth-per-bin", "--ground-truth-opacity-scale", "2")
    factors = ",".join(["0.2"] * 6 + ["1"] * 4 + ["3"] * 6)
    out["per_bin_factors"] = generate(rings, d / "neghip_factors.raf", *common, "--ground-truth",
                                      base, "--ground-truth-per-bin",
                                      "--ground-truth-opacity-scale", factors)
    out["new_opacity"] = generate(rings, d / "neghip_new.raf", *common, "--ground-truth", new,
                                  "--ground-truth-per-bin")
    out["no_tau"] = generate(small, d / "no_tau.raf", "--bins", "16", *IMAGE, "--opacity",
                             base, "--channels", "depth", "--ground-truth", base,
                             "--ground-truth-per-bin", "--ground-truth-opacity-scale", "0.5")
    return out


def error_json(store, *args):
    p = raf_cli("error", store, "--json", *args)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def test_bin_constant_colours_equal_ground_truth(stores):
    """No modulation, colours of each sample's bin: the reconstruction is the DVR (contract
    section 8). Measured: mean 0, max 0 (float32 rounding stays below half an 8-bit step)."""
    doc = error_json(stores["per_bin"])
    (res,) = doc["results"]
    assert res["method"] is None
    assert res["max_abs"] <= 1 and res["mean_abs"] < 1e-3
    e = raf.open(stores["per_bin"]).single()
    img = raf.reconstruct(e, raf.accuracy.truth_colors(e), background=e.ground_truth.background)
    np.testing.assert_allclose(img, e.ground_truth.composite(), atol=2e-5)


def test_per_sample_colours_differ_by_the_binning_error_only(stores):
    """Colours evaluated at each sample's value versus at bin centres (16 bins): the binning
    error. Measured: real mean 0.177, max 7, PSNR 53.6 dB; analytic mean 0.243, max 5, PSNR
    52.5 dB."""
    mean_bound, max_bound = {"real": (0.27, 11), "analytic": (0.37, 8)}[stores["set"]]
    (res,) = error_json(stores["per_sample"])["results"]
    assert res["mean_abs"] < mean_bound and res["max_abs"] <= max_bound and res["psnr"] > 50


# set -> (store, method) -> (mean bound, max bound); measured values in the comment.
BOUNDS = {"real": {
    ("half", "layers"): (0.60, 24),                # measured 0.396 / 16
    ("half", "depth"): (0.56, 23),                 # 0.375 / 15
    ("half", "consistent"): (0.27, 17),            # 0.176 / 11
    ("double", "layers"): (0.36, 15),              # 0.242 / 10
    ("double", "depth"): (0.34, 12),               # 0.224 / 8
    ("double", "consistent"): (0.27, 12),          # 0.178 / 8
    ("per_bin_factors", "layers"): (0.60, 130),    # 0.393 / 86
    ("per_bin_factors", "depth"): (0.30, 81),      # 0.196 / 54
    ("per_bin_factors", "consistent"): (0.20, 83), # 0.133 / 55
    ("new_opacity", "layers"): (1.25, 77),         # 0.827 / 51 (includes the binning error
    ("new_opacity", "depth"): (0.60, 38),          # 0.406 / 25  of factors derived at bin
    ("new_opacity", "consistent"): (0.50, 36),     # 0.337 / 24  centres)
}, "analytic": {
    ("half", "layers"): (0.44, 20),                # measured 0.291 / 13
    ("half", "depth"): (0.29, 15),                 # 0.193 / 10
    ("half", "consistent"): (0.07, 6),             # 0.046 / 4
    ("double", "layers"): (0.63, 26),              # 0.418 / 17
    ("double", "depth"): (0.28, 20),               # 0.188 / 13
    ("double", "consistent"): (0.18, 14),          # 0.118 / 9
    ("per_bin_factors", "layers"): (0.70, 60),     # 0.468 / 40
    ("per_bin_factors", "depth"): (0.34, 27),      # 0.223 / 18
    ("per_bin_factors", "consistent"): (0.48, 27), # 0.320 / 18
    ("new_opacity", "layers"): (1.43, 36),         # 0.952 / 24
    ("new_opacity", "depth"): (0.98, 36),          # 0.653 / 24
    ("new_opacity", "consistent"): (1.08, 36),     # 0.723 / 24
}}
CASES = sorted(BOUNDS["real"])
assert CASES == sorted(BOUNDS["analytic"])


@pytest.mark.parametrize("store, method", CASES)
def test_modulated_reconstruction_stays_under_measured_bounds(stores, store, method):
    """The ground truth was rendered with the modulation (factors, or a new opacity function
    from which the factors are derived); ``python -m raf error`` reconstructs with the same
    modulation by default. Bounds and measured values in BOUNDS."""
    doc = error_json(stores[store], "--method", method)
    (res,) = doc["results"]
    mean_bound, max_bound = BOUNDS[stores["set"]][store, method]
    assert res["method"] == method
    assert res["mean_abs"] < mean_bound, res
    assert res["max_abs"] <= max_bound, res


#: Where ``consistent`` is the most accurate method (the reason ``auto`` picks it). It is on every
#: modulated store of the real pair; on the analytic Marschner-Lobb rings, per-bin factors and a
#: new opacity function favour ``depth`` (measured mean 0.223 vs 0.320, 0.653 vs 0.723).
CONSISTENT_BEST = {"real": ("half", "double", "per_bin_factors", "new_opacity"),
                   "analytic": ("half", "double")}


def test_consistent_is_the_best_method_on_every_modulated_store(stores):
    for store in CONSISTENT_BEST[stores["set"]]:
        e = raf.open(stores[store]).single()
        err = {m: ground_truth_error(e, method=m)["mean_abs"] for m in raf.modulation.SINGLE}
        assert err["consistent"] <= min(err.values()) + 1e-9, (store, err)


def test_method_all_lists_every_method_and_auto_picks_consistent(stores):
    doc = error_json(stores["half"], "--method", "all")
    assert [r["method"] for r in doc["results"]] == ["layers", "depth", "consistent"]
    assert doc["best_method"] == "consistent"
    (auto,) = error_json(stores["half"])["results"]
    assert auto["method"] == "consistent"


def test_factors_of_one_and_zero_on_a_rendered_store(stores):
    e = raf.open(stores["per_bin_factors"]).single()
    plain = raf.reconstruct(e, "viridis", background=(1, 1, 1))
    for m in raf.modulation.SINGLE:  # the methods of a store without depth layers
        np.testing.assert_array_equal(
            raf.reconstruct(e, "viridis", background=(1, 1, 1), opacity_scale=1.0, method=m),
            plain)
        np.testing.assert_array_equal(
            raf.reconstruct(e, "viridis", background=(1, 1, 1), opacity_scale=0.0, method=m),
            np.ones_like(plain))


def test_heatmap_and_reconstruction_written(stores, tmp_path):
    h, o = tmp_path / "h.png", tmp_path / "o.png"
    p = raf_cli("error", stores["half"], "--method", "depth", "--heatmap", h, "-o", o)
    assert p.returncode == 0, p.stderr
    assert "depth" in p.stdout and "mean_abs" in p.stdout
    assert raf.read_png(h).shape == (112, 128, 3) and raf.read_png(o).shape == (112, 128, 3)
    p = raf_cli("error", o, stores["half"])  # the PNG against the store's ground truth
    assert p.returncode == 0, p.stderr


@pytest.mark.parametrize("args, message", [
    (["--method", "consistent"], "needs the optical_depth channel.*--channels depth,tau.*"
                                 "methods that work with this entry: layers, depth"),
    (["--opacity-scale", "1,2,3"], "16 bins but 3 opacity factors"),
    (["--opacity-scale", "-1"], "must be >= 0"),
    (["--colormap", "nope"], "unknown colour map 'nope'"),
    (["--method", "all", "-o", "x.png"], "need one method"),
    (["--method", "magic"], "unknown method 'magic'"),
])
def test_bad_input_exits_2_with_a_message(stores, tmp_path, args, message):
    import re
    p = raf_cli("error", stores["no_tau"], *args)
    assert p.returncode == 2
    assert re.search(message, p.stderr), p.stderr
    assert not (tmp_path / "x.png").exists()


def test_store_without_ground_truth_needs_a_reference(tmp_path, tf):
    s = generate(volume("blobs41"), tmp_path / "plain.raf", "--bins", "8", "--size", "32", "32",
                 "--opacity", tf[0])
    p = raf_cli("error", s)
    assert p.returncode == 2 and "no ground truth" in p.stderr
