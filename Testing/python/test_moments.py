"""The optical-depth moments channel (issue 14): the interval rule's Python mirror, the store's
``optical_depth_moment1/2`` arrays in every encoding, and ``layered`` with the spread model.

Truth comes from explicit sample sequences along rays, by the contract's formulas in loops: the
RAF of each interval's samples (T counted from its first sample), ``Tau = sum tau_i``,
``M1 = sum tau_i w_i``, ``M2 = sum tau_i w_i^2`` (``w_i`` the sample's view depth minus the
moment origin), and the DVR of the samples with every opacity modulated.
"""

import math

import numpy as np
import pytest

import raf
from raf import depthlayers, layout, modulation, spread

ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log", "png-light",
             "png-depth")


# --------------------------------------------------------------------------- the interval rule

def uniform_ray_slab_depths(total, K):
    """Fine-slab optical depths of a ray whose log(1 + C) grows linearly with the slab index:
    ``C_j = (1 + total)^((j + 1) / K) - 1``, so every interval of the rule holds K / L slabs."""
    C = np.array([(1.0 + total) ** ((j + 1) / K) - 1.0 for j in range(K)])
    return np.diff(np.concatenate([[0.0], C]))


@pytest.mark.parametrize("L", [2, 4, 16])
@pytest.mark.parametrize("total", [0.05, 3.0, 40.0])
def test_log_rule_gives_every_interval_its_share_of_log_optical_depth(L, total):
    K = depthlayers.fine_slab_count(L)
    assert K == 8 * L
    q = depthlayers.fixed_optical_depth(uniform_ray_slab_depths(total, K))
    got = depthlayers.assign_intervals(q, L)
    # Slab j's middle value of log(1 + C) is (j + 0.5) / K of the ray's: interval j // 8.
    assert got.tolist() == [j // (K // L) for j in range(K)]


@pytest.mark.parametrize("L", [2, 4, 16])
def test_log_rule_on_a_ray_of_constant_extinction(L):
    """Samples of equal optical depth tau in equal view-depth slabs: the interval of slab j is
    the l with ``(1 + c)^(l / L) <= 1 + c_mid < (1 + c)^((l + 1) / L)``, c_mid the optical depth
    at the slab's middle in log(1 + C), computed here in closed form, independently."""
    K = depthlayers.fine_slab_count(L)
    per_slab, tau = 5, 0.09  # 5 samples per slab: an opaque ray (total 0.09 * 5 * K)
    q = depthlayers.fixed_optical_depth(np.full(K * per_slab, tau)).reshape(K, per_slab).sum(1)
    got = depthlayers.assign_intervals(q, L)
    total = tau * per_slab * K
    want = []
    for j in range(K):
        g = 0.5 * (math.log1p(tau * per_slab * j) + math.log1p(tau * per_slab * (j + 1)))
        want.append(min(L - 1, int(math.floor(L * g / math.log1p(total)))))
    assert got.tolist() == want
    # The opacity rule (the previous one, 1 - exp(-C) in place of log(1 + C)) puts more of this
    # opaque ray's slabs into the last interval.
    by_opacity = [min(L - 1, int(math.floor(L * 0.5 * (-math.expm1(-tau * per_slab * j)
                                                       - math.expm1(-tau * per_slab * (j + 1)))
                                            / -math.expm1(-total)))) for j in range(K)]
    assert (got == L - 1).sum() < by_opacity.count(L - 1)
    assert np.all(np.diff(got) >= 0)


def test_interval_rule_edge_cases():
    assert depthlayers.assign_intervals(np.zeros(8, np.uint64), 4).tolist() == [0] * 8
    assert depthlayers.assign_intervals(np.arange(1, 9, dtype=np.uint64), 1).tolist() == [0] * 8
    # Fixed point: round to nearest of tau 2^24, capped at 64, NaN and negatives 0.
    q = depthlayers.fixed_optical_depth([0.5, 1e9, np.inf, np.nan, -1.0, 2.0 ** -25])
    assert q.tolist() == [1 << 23, 64 << 24, 64 << 24, 0, 0, 1]
    assert depthlayers.fine_slab_count(1) == 1 and depthlayers.fine_slab_count(64) == 256
    assert depthlayers.interval_fractions(4) == [0.0, 0.25, 0.5, 0.75, 1.0]


# --------------------------------------------------------------------------- rays and intervals

def ray_channels(alpha, bins, w, n_bins, keep):
    """F, T, D, Tau, M1, M2 (float64) of the samples where ``keep``, T from the first kept."""
    F, D, Tau, M1, M2 = (np.zeros(n_bins) for _ in range(5))
    t = 1.0
    for a, k, x, kept in zip(alpha, bins, w, keep):
        if not kept:
            continue
        F[k] += a * t
        D[k] += a * t * x
        tau = -math.log1p(-a) if a < 1 else math.inf
        Tau[k] += tau
        M1[k] += tau * x if tau < math.inf else math.inf
        M2[k] += tau * x * x if tau < math.inf else math.inf
        t *= 1.0 - a
    return F, t, D, Tau, M1, M2


def truth(alpha, bins, n_bins, s):
    """The DVR light per bin and T of a ray with every opacity modulated."""
    a = 1.0 - (1.0 - np.asarray(alpha)) ** s[bins]
    return ray_channels(a, bins, np.zeros(len(a)), n_bins, np.ones(len(a), bool))[:2]


def layered_rays(rays, n_bins, L, z_range):
    """Per ray: the fine slabs (view depth), their fixed-point optical depths, the intervals of
    the rule, and each interval's channels. Returns one list of dicts (H = rays, W = 1)."""
    K = depthlayers.fine_slab_count(L)
    z0, z1 = z_range
    per_layer = [{n: [] for n in depthlayers.ARRAYS} for _ in range(L)]
    for alpha, bins, z in rays:
        slab = np.clip(np.floor((z - z0) / (z1 - z0) * K), 0, K - 1).astype(int)
        with np.errstate(divide="ignore"):
            tau = -np.log1p(-alpha)
        q = np.zeros(K, np.uint64)
        for j, fixed in zip(slab, depthlayers.fixed_optical_depth(tau)):
            q[j] += fixed
        interval = depthlayers.assign_intervals(q, L)[slab]
        for l in range(L):
            got = ray_channels(alpha, bins, z - z0, n_bins, interval == l)
            for name, v in zip(depthlayers.ARRAYS, got):
                per_layer[l][name].append(v)
    return [{n: np.array(v)[:, None] for n, v in layer.items()} for layer in per_layer]


class Layered:
    """An object with the attributes of a layered entry with the moments, for raf.reconstruct."""

    def __init__(self, layers, channels=layout.CHANNELS):
        composed = depthlayers.compose(layers)
        for name, v in composed.items():
            setattr(self, name, v)
        self.layers = [type("L", (), dict(l)) for l in layers]
        self.channels = channels
        self.bins, self.range = self.attenuation.shape[-1], (0.0, 1.0)
        self.meta = {"opacity": [[0.0, 0.0], [1.0, 0.5]]}


def empty_interval(like):
    """The identity interval (F = D = Tau = M1 = M2 = 0, T = 1) of the shapes of ``like``."""
    return {n: (np.ones_like(v) if n == "transmittance" else np.zeros_like(v))
            for n, v in like.items()}


def modulated(r, s):
    """(F', T') of ``r`` with method auto, whole image as (P, N), (P,)."""
    parts = list(modulation.modulate(r, np.asarray(s, np.float64), "auto"))
    return (np.concatenate([p[2] for p in parts]), np.concatenate([p[3] for p in parts]))


def random_rays(rng, count=30, samples=48, n_bins=6):
    z = 4.0 + 0.25 * np.arange(samples)
    rays = []
    for _ in range(count):
        alpha = rng.uniform(0.0, 0.35, samples)
        alpha[rng.random(samples) < 0.3] = 0.0
        rays.append((alpha, rng.integers(0, n_bins, samples), z))
    return rays, (z[0] - 0.1, z[-1] + 0.1)


# --------------------------------------------------------------------------- layered + spread

def test_auto_is_layered_with_the_spread_model_when_the_layers_have_the_moments():
    r = Layered(layered_rays(*random_rays(np.random.default_rng(0))[:1], 6, 4,
                             random_rays(np.random.default_rng(0))[1]))
    assert modulation.best_method(modulation.channels_of(r)) == "layered"
    assert modulation.uses_spread(modulation.channels_of(r))
    assert not modulation.uses_spread(("depth_moment", "optical_depth", modulation.LAYERS))


@pytest.mark.parametrize("L", [2, 4])
def test_layered_at_s_1_gives_the_stored_raf(L):
    rays, zr = random_rays(np.random.default_rng(L))
    r = Layered(layered_rays(rays, 6, L, zr))
    Fp, Tp = modulated(r, np.ones(6))
    np.testing.assert_allclose(Fp, r.attenuation.reshape(-1, 6), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(Tp, r.transmittance.reshape(-1), rtol=1e-9, atol=1e-12)


def shell_rays(rng, count=20):
    """Rays through a shell: bin 1 (the shell's front), bin 4 (its core), bin 1 again (the
    back), each a run of constant opacity, the shell thin and the core thicker in optical depth
    so that at L = 2 the rule splits the ray inside the core."""
    rays = []
    for _ in range(count):
        n_shell, n_core = rng.integers(4, 9), rng.integers(10, 20)
        a_shell = 0.3 / n_shell / 1.2   # the shell's optical depth about 0.3 on each side
        a_core = 1.2 / n_core
        alpha = np.concatenate([np.full(n_shell, a_shell), np.full(n_core, a_core),
                                np.full(n_shell, a_shell)])
        bins = np.concatenate([np.full(n_shell, 1), np.full(n_core, 4), np.full(n_shell, 1)])
        z = 10.0 + 0.5 * np.arange(alpha.size) + rng.uniform(0, 0.5)
        rays.append((alpha, bins, z))
    return rays, (9.9, 10.0 + 0.5 * 50)


@pytest.mark.parametrize("s1,s4", [(0.5, 0.5), (2.0, 2.0), (0.2, 3.0), (0.0, 1.0), (3.0, 0.0)])
def test_layered_spread_is_exact_on_a_two_shell_ray(s1, s4):
    """At L = 2 each interval holds one shell side and part of the core, disjoint runs of
    constant opacity, where the spread model is exact: so is the composition. At L = 1 the
    shell's two sides are one bin spread over the core, and the model is not exact."""
    rng = np.random.default_rng(5)
    rays, zr = shell_rays(rng)
    s = np.ones(6)
    s[1], s[4] = s1, s4
    want = np.array([truth(a, b, 6, s)[0] for a, b, _ in rays])
    want_T = np.array([truth(a, b, 6, s)[1] for a, b, _ in rays])
    layers = layered_rays(rays, 6, 2, zr)
    for l in layers:  # the split lies inside the core: each interval holds a side and core
        assert np.all(l["optical_depth"][:, 0, 1] > 0) and np.all(l["optical_depth"][:, 0, 4] > 0)
    r = Layered(layers)
    Fp, Tp = modulated(r, s)
    np.testing.assert_allclose(Fp, want, atol=1e-10)
    np.testing.assert_allclose(Tp, want_T, atol=1e-12)
    if s1 != s4 and s1 > 0 and s4 > 0:  # with a bin removed, one interval is exact too
        whole = layered_rays(rays, 6, 1, zr)[0]
        F1, _ = modulated(Layered([whole, empty_interval(whole)]), s)
        assert np.abs(F1 - want).max() > 1e-3


def test_layered_composed_to_one_interval_is_the_spread_model_of_the_raf():
    """A layered entry whose layers are the RAF and an empty interval gives what the spread
    model gives on the unlayered RAF."""
    rays, zr = random_rays(np.random.default_rng(9))
    whole = layered_rays(rays, 6, 1, zr)[0]
    r = Layered([whole, empty_interval(whole)])
    s = np.array([0.5, 2.0, 0.0, 1.0, 3.0, 0.2])
    Fp, Tp = modulated(r, s)
    F, T, _, Tau, M1, M2 = (whole[n].reshape(len(rays), -1) if whole[n].ndim == 3
                            else whole[n].reshape(-1) for n in depthlayers.ARRAYS)
    Fs, Ts = spread.modulate(F, T, Tau, M1, M2, s)
    np.testing.assert_allclose(Fp, Fs, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(Tp, Ts, rtol=1e-12, atol=1e-15)


def test_layered_without_the_moments_is_unchanged():
    """Layers with D and Tau only: each interval with ``consistent``, as before the moments."""
    rays, zr = random_rays(np.random.default_rng(11))
    layers = layered_rays(rays, 6, 4, zr)
    plain = [{n: v for n, v in l.items() if n in ("attenuation", "transmittance",
                                                   "depth_moment", "optical_depth")}
             for l in layers]
    r = Layered(plain, channels=("depth_moment", "optical_depth"))
    s = np.array([0.5, 2.0, 0.0, 1.0, 3.0, 0.2])
    Fp, Tp = modulated(r, s)
    blocks = [(l["attenuation"][:, 0], l["transmittance"][:, 0], l["depth_moment"][:, 0],
               l["optical_depth"][:, 0]) for l in plain]
    from raf import consistent
    want = depthlayers.modulate_blocks(blocks, s, consistent.modulate)
    np.testing.assert_array_equal(Fp, want[0])
    np.testing.assert_array_equal(Tp, want[1])


# --------------------------------------------------------------------------- the store

def store_fields(rng, H=6, W=5, N=4, L=3):
    """A layered entry with every channel, from random rays (one per pixel)."""
    rays, zr = random_rays(rng, count=H * W, n_bins=N)
    rays[3][0][7] = 1.0  # an opaque sample: Tau and the moments +inf behind it in its bin
    layers = layered_rays(rays, N, L, zr)
    layers = [{n: v.reshape((H, W) + v.shape[2:]).astype(np.float32) for n, v in l.items()}
              for l in layers]
    composed = depthlayers.compose(layers)
    entry = {n: composed[n].astype(np.float32) for n in depthlayers.ARRAYS}
    return dict(time_step=0, time=0.0, view=0, meta={"range": [0.0, 1.0],
                                                      "moment_origin": float(zr[0])},
                layers=layers, layer_boundaries=depthlayers.interval_fractions(L), **entry)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_store_round_trip_of_the_moments(tmp_path, encoding):
    fields = store_fields(np.random.default_rng(2))
    raf.write_store(tmp_path / "s.raf", [fields], encoding=encoding)
    e = raf.open(tmp_path / "s.raf").single()
    assert e.channels == ("depth_moment", "optical_depth", "optical_depth_moments")
    assert e.moment_origin == fields["meta"]["moment_origin"]
    # Stored the way the encoding stores depth_moment (docs/format.md), in a quantising
    # encoding as the mean position and spread of each bin's optical depth.
    for name, form in (("optical_depth_moment1", "mean"), ("optical_depth_moment2", "sd")):
        rec = e.meta["arrays"][name]
        want = raf.encodings.array_encoding(encoding, "depth_moment", ("x",))
        assert rec.get("encoding", "float32") == want, name
        assert rec.get("form") == (None if encoding == "float32" else form)
    # Relative bound of a quantised value: png16-log within exp(step / 2), linear planes within
    # half a quantum of the plane's range.
    rel = {"float32": 0.0, "png16": 0.0, "png8": 0.0}.get(encoding, 0.0021)
    quanta = {"float32": 0.0, "png8": 0.5 / 253}.get(encoding, 0.5 / 65533 if rel == 0 else 0.0)
    for source, given in [(e, fields)] + list(zip(e.layers, fields["layers"])):
        tau, tau_h = (np.asarray(x, np.float64) for x in (given["optical_depth"],
                                                          source.optical_depth))
        for name in ("optical_depth_moment1", "optical_depth_moment2"):
            got = np.asarray(getattr(source, name))
            assert np.array_equal(np.isposinf(got), np.isposinf(given[name])), name
        lit = np.isfinite(tau) & (tau > 0)
        assert np.all(np.asarray(source.optical_depth_moment1)[tau == 0] == 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mu = given["optical_depth_moment1"] / tau
            sd = np.sqrt(np.maximum(given["optical_depth_moment2"] / tau - mu * mu, 0))
            mu_h = source.optical_depth_moment1 / tau_h
            sd_h = np.sqrt(np.maximum(source.optical_depth_moment2 / tau_h - mu_h * mu_h, 0))
        # float32 M1, M2 give the spread back to sqrt(float32 epsilon) of the mean position
        # (the reader's float32 arrays, whatever the encoding)
        for what, true, back, floor in (("mean", mu, mu_h, 1e-6), ("sd", sd, sd_h, 5e-4)):
            t, b = true[lit], back[lit]
            bound = rel * t + 2 * quanta * t.max() + floor * mu[lit]
            assert np.all(np.abs(b - t) <= bound), (encoding, what, np.abs(b - t).max())
    # The layers compose to the entry's moments (float32 store: to float rounding).
    if encoding == "float32":
        composed = depthlayers.compose(e.layers)
        for name in ("optical_depth_moment1", "optical_depth_moment2"):
            a, b = composed[name], np.asarray(getattr(e, name), np.float64)
            fin = np.isfinite(b)
            assert np.array_equal(np.isposinf(a), np.isposinf(b))
            np.testing.assert_allclose(a[fin], b[fin], rtol=1e-6)
        assert modulation.best_method(modulation.channels_of(e)) == "layered"
        assert modulation.uses_spread(modulation.channels_of(e))


def test_writer_refuses_incomplete_moments(tmp_path):
    fields = store_fields(np.random.default_rng(3))
    base = {k: v for k, v in fields.items() if k not in ("layers", "layer_boundaries")}
    with pytest.raises(raf.RafError, match="moment_origin"):
        raf.write_store(tmp_path / "a", [dict(base, meta={"range": [0.0, 1.0]})])
    with pytest.raises(raf.RafError, match="optical_depth_moment2"):
        raf.write_store(tmp_path / "b", [dict(base, optical_depth_moment2=None)])
    with pytest.raises(raf.RafError, match="optical_depth too"):
        raf.write_store(tmp_path / "c", [dict(base, optical_depth=None)])
    assert not any(tmp_path.iterdir())


def test_reader_refuses_moments_without_origin(tmp_path):
    import json
    fields = store_fields(np.random.default_rng(4))
    raf.write_store(tmp_path / "s.raf", [fields])
    meta_path = tmp_path / "s.raf" / "t000000_v000" / "meta.json"
    meta = json.loads(meta_path.read_text())
    del meta["moment_origin"]
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(raf.RafError, match="moment_origin"):
        raf.open(tmp_path / "s.raf")


def test_reader_refuses_a_wrong_moment_form(tmp_path):
    import json
    fields = store_fields(np.random.default_rng(6))
    base = {k: v for k, v in fields.items() if k not in ("layers", "layer_boundaries")}
    raf.write_store(tmp_path / "s.raf", [base], encoding="png16")
    meta_path = tmp_path / "s.raf" / "t000000_v000" / "meta.json"
    meta = json.loads(meta_path.read_text())
    meta["arrays"]["optical_depth_moment2"]["form"] = "mean"
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(raf.RafError, match="optical_depth_moment2.form must be 'sd'"):
        raf.open(tmp_path / "s.raf")
