"""Opacity modulation from the RAF alone (contract section 9), against exact composites.

The truth here is computed from explicit sample sequences along each ray, by the contract's
formulas in plain loops: the RAF (F, T, D, Tau) of the samples, and the RAF of the same samples
with every opacity modulated, ``alpha' = 1 - (1 - alpha)^s_k``. A method is exact on rays that
satisfy its model, and these tests check exactly that: ``layers`` on stacks of slabs met in
ascending scalar order, ``depth`` and ``consistent`` also on slabs in any order; plus the
properties every method has (s = 1 is the identity, s = 0 is the background, the exact
transmittance of the Tau-aware methods, monotonicity of a single layer) and the bad inputs.
"""

import json
import warnings

import numpy as np
import pytest

import raf
from raf import modulation
from conftest import base_meta, bin_colors

METHODS = ("layers", "depth", "consistent")
ORDER_FREE = ("depth", "consistent")  # exact for single-run bins in any order


def raf_of_samples(alpha, bins, n_bins, dt=0.5):
    """F, T, D, Tau (float64) of rays given as sample sequences ``alpha``, ``bins`` (P, S),
    sample m at depth m * dt, by the contract's section 6, one sample at a time."""
    P, S = alpha.shape
    F, D, Tau = (np.zeros((P, n_bins)) for _ in range(3))
    T = np.ones(P)
    for p in range(P):
        t = 1.0
        for m in range(S):
            a, k = alpha[p, m], bins[p, m]
            F[p, k] += a * t
            D[p, k] += a * t * m * dt
            Tau[p, k] += -np.log1p(-a) if a < 1 else np.inf
            t *= 1.0 - a
        T[p] = t
    return F, T, D, Tau


def exact_modulated(alpha, bins, n_bins, s):
    """F', T' of the same samples with opacities ``1 - (1 - alpha)^s[bin]``."""
    F, T, _, _ = raf_of_samples(1.0 - (1.0 - alpha) ** s[bins], bins, n_bins)
    return F, T


def slab_rays(rng, rays, samples, n_bins, order="ascending", layers=5, amax=0.2):
    """Rays through a stack of slabs: each ray meets ``layers`` distinct bins, each bin in one
    contiguous run of samples; bins in ascending order or in a random order."""
    alpha = rng.uniform(0.0, amax, size=(rays, samples))
    bins = np.zeros((rays, samples), dtype=int)
    for p in range(rays):
        ks = rng.choice(n_bins, layers, replace=False)
        if order == "ascending":
            ks = np.sort(ks)
        cuts = np.sort(rng.choice(np.arange(1, samples), layers - 1, replace=False))
        for k, run in zip(ks, np.split(np.arange(samples), cuts)):
            bins[p, run] = k
    return alpha, bins


def blob_rays(rng, rays, samples, n_bins):
    """Rays through a blob: bins rise to a peak and fall again, so every bin below the peak is
    met twice (no method is exact here)."""
    alpha = rng.uniform(0.0, 0.15, size=(rays, samples))
    x = np.linspace(-1.0, 1.0, samples)
    peak = rng.integers(2, n_bins, size=rays)
    shift = rng.uniform(-0.3, 0.3, size=rays)
    v = peak[:, None] * (1.0 - np.abs(x[None, :] + shift[:, None]))
    return alpha, np.clip(v.astype(int), 0, n_bins - 1)


def factors(kind, n_bins, rng):
    return {"half": np.full(n_bins, 0.5), "double": np.full(n_bins, 2.0),
            "random": rng.uniform(0.0, 2.5, n_bins),
            "one_off": np.where(np.arange(n_bins) == n_bins // 2, 0.0, 1.0),
            "one_up": np.where(np.arange(n_bins) == 1, 4.0, 1.0)}[kind]


def run(method, F, T, D, Tau, s):
    return modulation.modulate_arrays(F, T, s, method, D=D, Tau=Tau)


class Ray:
    """An object with the attributes of a store entry, for raf.reconstruct."""

    def __init__(self, F, T, D=None, Tau=None, s0=0.0, s1=1.0):
        self.attenuation, self.transmittance = F, T
        self.depth_moment, self.optical_depth = D, Tau
        self.bins, self.range = F.shape[-1], (s0, s1)
        self.meta = {"opacity": [[s0, 0.0], [s1, 0.5]]}


# ------------------------------------------------------------------ exactness on their models

# Every method is exact on rays whose slabs come in scalar order; the depth-aware ones also
# when the slabs come in any order.
EXACT_CASES = [(m, "ascending", 11) for m in METHODS] + [(m, "random", 12) for m in ORDER_FREE]


@pytest.mark.parametrize("kind", ["half", "double", "random", "one_off", "one_up"])
@pytest.mark.parametrize("method,order,seed", EXACT_CASES)
def test_methods_exact_on_slab_rays_they_model(method, order, seed, kind):
    rng = np.random.default_rng(seed)
    alpha, bins = slab_rays(rng, 40, 30, 8, order)
    F, T, D, Tau = raf_of_samples(alpha, bins, 8)
    s = factors(kind, 8, rng)
    Fe, Te = exact_modulated(alpha, bins, 8, s)
    Fp, Tp = run(method, F, T, D, Tau, s)
    np.testing.assert_allclose(Fp, Fe, rtol=0, atol=1e-12)
    np.testing.assert_allclose(Tp, Te, rtol=0, atol=1e-12)


def test_depth_without_tau_is_exact_on_slabs_out_of_order_too():
    """The depth order alone (no optical-depth channel) already fixes the slab order."""
    rng = np.random.default_rng(13)
    alpha, bins = slab_rays(rng, 30, 24, 6, "random")
    F, T, D, _ = raf_of_samples(alpha, bins, 6)
    s = factors("random", 6, rng)
    Fe, Te = exact_modulated(alpha, bins, 6, s)
    Fp, Tp = run("depth", F, T, D, None, s)
    np.testing.assert_allclose(Fp, Fe, atol=1e-12)
    np.testing.assert_allclose(Tp, Te, atol=1e-12)


def test_scalar_order_baseline_is_wrong_out_of_order():
    """The baseline's model is the scalar order; slabs met in another order break it (this is
    why the depth-aware methods exist), by a margin far above rounding."""
    rng = np.random.default_rng(14)
    alpha, bins = slab_rays(rng, 40, 30, 8, "random")
    F, T, D, Tau = raf_of_samples(alpha, bins, 8)
    s = factors("random", 8, rng)
    Fe, _ = exact_modulated(alpha, bins, 8, s)
    Fp, _ = run("layers", F, T, D, Tau, s)
    assert np.abs(Fp - Fe).max() > 0.05


def test_consistent_beats_the_layer_methods_on_blobs():
    """Bins met twice (a blob): no method is exact; measured here on 300 rays, 10 bins, the
    mean |F' - F'_exact| over bins and rays is about 0.009 (layers), 0.007 (depth) and 0.002
    (consistent) for s = 0.3 and 0.01 / 0.008 / 0.007 for s = 2. Bounds with some margin."""
    rng = np.random.default_rng(15)
    alpha, bins = blob_rays(rng, 300, 40, 10)
    F, T, D, Tau = raf_of_samples(alpha, bins, 10)
    err = {}
    for sv in (0.3, 2.0):
        s = np.full(10, sv)
        Fe, _ = exact_modulated(alpha, bins, 10, s)
        for m in METHODS:
            err[m, sv] = np.abs(run(m, F, T, D, Tau, s)[0] - Fe).mean()
    assert err["consistent", 0.3] < 0.5 * err["depth", 0.3]
    assert err["consistent", 0.3] < 0.5 * err["layers", 0.3]
    assert err["consistent", 2.0] <= err["depth", 2.0] <= err["layers", 2.0]
    assert max(err.values()) < 0.03


@pytest.mark.parametrize("method", ("depth", "consistent"))
def test_tau_gives_exact_transmittance_in_any_order(method):
    """``T' = exp(-sum s_k Tau_k)`` does not depend on the order of the samples."""
    rng = np.random.default_rng(16)
    alpha = rng.uniform(0, 0.3, size=(50, 25))
    bins = rng.integers(0, 7, size=(50, 25))
    F, T, D, Tau = raf_of_samples(alpha, bins, 7)
    s = rng.uniform(0, 3, 7)
    _, Te = exact_modulated(alpha, bins, 7, s)
    np.testing.assert_allclose(run(method, F, T, D, Tau, s)[1], Te, rtol=1e-12, atol=1e-15)


# ------------------------------------------------------------------ properties of every method

def _random_entry(rng, rays=60, samples=20, n_bins=6):
    alpha = rng.uniform(0, 0.35, size=(rays, samples))
    alpha[:, 5] = 1.0  # some opaque samples: infinite optical depth must not break anything
    alpha[::2, 5] = 0.0
    bins = rng.integers(0, n_bins, size=(rays, samples))
    F, T, D, Tau = (a.astype(np.float32) for a in raf_of_samples(alpha, bins, n_bins))
    return Ray(F.reshape(6, 10, n_bins), T.reshape(6, 10), D.reshape(6, 10, n_bins),
               Tau.reshape(6, 10, n_bins))


@pytest.mark.parametrize("method", METHODS + ("auto",))
def test_factors_of_one_leave_the_image_unchanged_exactly(method):
    r = _random_entry(np.random.default_rng(20))
    colors = bin_colors(6)
    plain = raf.reconstruct(r, colors, background=(0.2, 0.3, 0.4))
    for s in (1, 1.0, np.ones(6), [1] * 6):
        got = raf.reconstruct(r, colors, background=(0.2, 0.3, 0.4), opacity_scale=s,
                              method=method)
        np.testing.assert_array_equal(got, plain)


@pytest.mark.parametrize("method", METHODS)
def test_factors_of_zero_give_the_background_exactly(method):
    r = _random_entry(np.random.default_rng(21))
    b = (0.25, 0.5, 0.75)
    got = raf.reconstruct(r, bin_colors(6), background=b, opacity_scale=0, method=method)
    np.testing.assert_array_equal(got, np.broadcast_to(b, got.shape))


@pytest.mark.parametrize("method", METHODS)
def test_results_are_finite_and_nonnegative(method):
    """With opaque samples (Tau = inf) and random factors nothing is NaN and every F' >= 0.
    ``layers`` conserves light exactly (sum F' + T' = 1); ``depth`` pairs layer F' with the
    exact T' (so behind an opaque sample whose bin is made transparent the light is off by up
    to 0.68 here: layers the RAF never saw stay dark while T' says light got through), and
    ``consistent`` adds the model's residual (off by 0.062 at most here)."""
    rng = np.random.default_rng(22)
    r = _random_entry(rng)
    for _ in range(5):
        s = rng.uniform(0, 3, 6)
        s[rng.integers(0, 6)] = 0.0
        Fp, Tp = modulation.modulate_arrays(r.attenuation, r.transmittance, s, method,
                                            D=r.depth_moment, Tau=r.optical_depth)
        assert np.all(np.isfinite(Fp)) and np.all(np.isfinite(Tp))
        assert Fp.min() >= 0 and Tp.min() >= 0
        total = Fp.sum(-1) + Tp
        if method == "layers":
            np.testing.assert_allclose(total, 1.0, atol=1e-5)
        elif method == "consistent":
            assert np.abs(total - 1).max() < 0.1


@pytest.mark.parametrize("method", METHODS)
def test_raising_one_bins_opacity_never_lowers_its_contribution_single_layer(method):
    """One bin on the ray (single layer, in front of nothing): its contribution
    ``1 - (1 - A)^s`` must grow with s, and it does for every method."""
    rng = np.random.default_rng(23)
    alpha = rng.uniform(0, 0.2, size=(20, 12))
    bins = np.full((20, 12), 3)
    F, T, D, Tau = raf_of_samples(alpha, bins, 5)
    previous = None
    for sv in np.linspace(0, 4, 41):
        s = np.ones(5)
        s[3] = sv
        Fp, _ = run(method, F, T, D, Tau, s)
        Fe, _ = exact_modulated(alpha, bins, 5, s)
        np.testing.assert_allclose(Fp, Fe, atol=1e-12)
        if previous is not None:
            assert np.all(Fp[:, 3] >= previous - 1e-15)
        previous = Fp[:, 3]


def test_blocked_modulation_equals_one_block(tmp_path, monkeypatch):
    rng = np.random.default_rng(24)
    alpha, bins = blob_rays(rng, 48, 20, 5)
    F, T, D, Tau = (a.astype(np.float32) for a in raf_of_samples(alpha, bins, 5))
    path = tmp_path / "b.raf"
    raf.write_store(path, [dict(time_step=0, view=0, time=0.0, meta=base_meta(),
                                attenuation=F.reshape(6, 8, 5), transmittance=T.reshape(6, 8),
                                depth_moment=D.reshape(6, 8, 5), optical_depth=Tau.reshape(6, 8, 5))])
    e = raf.open(path).single()
    s = rng.uniform(0, 2, 5)
    whole = {m: raf.reconstruct(e, "viridis", opacity_scale=s, method=m) for m in METHODS}
    monkeypatch.setattr(modulation, "block_pixels", lambda bins: 7)
    for m in METHODS:
        np.testing.assert_array_equal(raf.reconstruct(e, "viridis", opacity_scale=s, method=m),
                                      whole[m])


def test_auto_picks_the_best_method_the_entry_holds():
    assert modulation.best_method(("depth_moment", "optical_depth")) == "consistent"
    assert modulation.best_method(("depth_moment",)) == "depth"
    assert modulation.best_method(("optical_depth",)) == "layers"
    assert modulation.best_method(()) == "layers"


# ------------------------------------------------------------------ factors from a new opacity

def test_factors_from_new_opacity_are_optical_depth_ratios_at_bin_centres():
    old = [(0.0, 0.1), (1.0, 0.5)]
    new = [(0.0, 0.3), (1.0, 0.2)]
    s, unseen = modulation.opacity_scale_from_opacity(old, new, 4, (0.0, 1.0))
    c = (np.arange(4) + 0.5) / 4
    a_old, a_new = 0.1 + 0.4 * c, 0.3 - 0.1 * c
    np.testing.assert_allclose(s, np.log1p(-a_new) / np.log1p(-a_old), rtol=1e-12)
    assert unseen == []


def test_a_power_of_the_old_opacity_gives_that_power_as_factor():
    """``a_new = 1 - (1 - a_old)^c`` is exactly the modulation by c, in every bin."""
    v = np.linspace(0, 10, 21)
    a_old = 0.05 + 0.04 * v
    a_new = 1.0 - (1.0 - a_old) ** 1.7
    s, _ = modulation.opacity_scale_from_opacity(np.c_[v, a_old], np.c_[v, a_new], 8, (0, 10))
    np.testing.assert_allclose(s, 1.7, rtol=1e-3)  # between control points a_new is linear


def test_bins_without_old_opacity_use_bin_means_or_stay_unseen():
    old = [(0.0, 0.0), (0.5, 0.0), (1.0, 0.8)]     # zero below 0.5
    new = [(0.0, 0.4), (1.0, 0.4)]
    s, unseen = modulation.opacity_scale_from_opacity(old, new, 4, (0.0, 1.0))
    assert unseen == [0, 1]          # bins [0, .25), [.25, .5): the RAF holds nothing of them
    assert s[0] == s[1] == 1.0
    assert np.all(s[2:] > 0) and np.all(np.isfinite(s))
    old2 = [(0.0, 0.0), (0.3, 0.0), (1.0, 0.7)]     # bin 1's centre 0.375 > 0.3: ratio defined
    s2, unseen2 = modulation.opacity_scale_from_opacity(old2, new, 2, (0.0, 1.0))
    assert unseen2 == [] and np.all(np.isfinite(s2))
    s3, unseen3 = modulation.opacity_scale_from_opacity([(0, 0), (0.4, 0), (0.6, 1)], new, 2,
                                                        (0.0, 1.0))
    # bin 0 = [0, .5): zero at its centre .25 but not near .5: the bin-mean ratio is used
    assert unseen3 == [] and 0 < s3[0] < np.inf


def test_reconstruct_with_an_opacity_preset(tmp_path):
    rng = np.random.default_rng(30)
    r = _random_entry(rng)
    preset = tmp_path / "op.json"
    # the entry's opacity is 0 -> 0.5 on [0, 1]; this one doubles its optical depth per bin
    v = np.linspace(0, 1, 65)
    a = 1 - (1 - 0.5 * v) ** 2
    preset.write_text(json.dumps([{"Name": "x", "Points": [x for p in zip(v, a, [0.5] * 65,
                                                                          [0.0] * 65)
                                                              for x in p]}]))
    got = raf.reconstruct(r, bin_colors(6), opacity_scale=str(preset), method="consistent")
    s = modulation.opacity_scale(str(preset), r)
    np.testing.assert_allclose(s[1:], 2.0, rtol=2e-3)  # bin 0's centre ratio is the steepest
    want = raf.reconstruct(r, bin_colors(6), opacity_scale=s, method="consistent")
    np.testing.assert_array_equal(got, want)


def test_new_opacity_where_the_raf_saw_none_warns():
    r = _random_entry(np.random.default_rng(31))
    r.meta = {"opacity": [[0.0, 0.0], [0.6, 0.0], [1.0, 0.5]]}
    tf = raf.TransferFunction(name="t", color_space="RGB", opacity_points=[(0.0, 0.3), (1, 0.3)])
    with pytest.warns(UserWarning, match="stay invisible"):
        modulation.opacity_scale(tf, r)


# ------------------------------------------------------------------ bad input

@pytest.fixture
def entry(tmp_path):
    rng = np.random.default_rng(40)
    alpha, bins = blob_rays(rng, 12, 10, 3)
    F, T, D, Tau = (a.astype(np.float32) for a in raf_of_samples(alpha, bins, 3))
    path = tmp_path / "e.raf"
    raf.write_store(path, [dict(time_step=0, view=0, time=0.0, meta=base_meta(),
                                attenuation=F.reshape(3, 4, 3), transmittance=T.reshape(3, 4),
                                depth_moment=D.reshape(3, 4, 3))])
    return raf.open(path).single()   # depth_moment only: no optical_depth


@pytest.mark.parametrize("scale, message", [
    ([1.0, 2.0], "has 3 bins but 2 opacity factors"),
    ([1.0, -0.5, 1.0], "must be >= 0"),
    ([1.0, float("nan"), 1.0], "finite"),
    ([[1.0, 1.0, 1.0]], "shape"),
    ("abc", "no such file|not a RAF|cannot read|not found"),
    (object(), "opacity_scale must be"),
])
def test_bad_factors(entry, scale, message):
    with pytest.raises(raf.RafError, match=message):
        raf.reconstruct(entry, "viridis", opacity_scale=scale)


def test_unknown_method(entry):
    with pytest.raises(raf.RafError, match="unknown method 'magic'.*layers, depth, consistent"):
        raf.reconstruct(entry, "viridis", opacity_scale=0.5, method="magic")


def test_missing_channel_names_the_channel_and_the_methods_that_work(entry):
    with pytest.raises(raf.RafError) as info:
        raf.reconstruct(entry, "viridis", opacity_scale=0.5, method="consistent")
    msg = str(info.value)
    assert "optical_depth" in msg and "--channels depth,tau" in msg
    assert "methods that work with this entry: layers, depth" in msg


def test_unknown_colormap_and_wrong_colour_count_with_modulation(entry):
    with pytest.raises(raf.RafError, match="unknown colour map 'nope'"):
        raf.reconstruct(entry, "nope", opacity_scale=0.5)
    with pytest.raises(raf.RafError, match="3 bins but 2 colours"):
        raf.reconstruct(entry, [[0, 0, 0], [1, 1, 1]], opacity_scale=0.5)


def test_opacity_preset_without_points(entry, tmp_path):
    p = tmp_path / "c.json"
    p.write_text(json.dumps([{"Name": "c", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}]))
    with pytest.raises(raf.RafError, match="no opacity 'Points'"):
        raf.reconstruct(entry, "viridis", opacity_scale=str(p))


def test_entry_without_opacity_metadata_cannot_derive_factors():
    r = _random_entry(np.random.default_rng(41))
    r.meta = {}
    tf = raf.TransferFunction(name="t", color_space="RGB", opacity_points=[(0.0, 0.3), (1, 0.3)])
    with pytest.raises(raf.RafError, match="no 'opacity'"):
        raf.reconstruct(r, "viridis", opacity_scale=tf)


def test_no_warning_for_plain_factors(entry):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        raf.reconstruct(entry, "viridis", opacity_scale=[0.5, 1, 2], method="depth")
