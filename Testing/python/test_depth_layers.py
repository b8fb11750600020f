"""Depth-layered RAFs (``raf.depthlayers``, the ``layered`` method, the store's layers).

The truth is computed from explicit sample sequences along each ray, by the contract's formulas
in loops: the RAF of the whole ray, the interval RAF of the samples of each depth slab (T_i
counted from the slab's first sample, depths absolute), and, for modulation, the RAF of the same
samples with every opacity modulated. Distributed runs are modelled the same way: every "rank"
holds a run of consecutive samples of each ray (its block's interval), renders its own slabs,
and the ranks' slabs are composited per slab in visibility order.
"""

import numpy as np
import pytest

import raf
from raf import depthlayers, modulation
from conftest import base_meta

ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log", "png-depth")


def interval_raf(alpha, bins, depth, n_bins, keep):
    """F, T, D, Tau (float64) of the samples of each ray where ``keep`` (P, S) is true, with
    T_i counted from the first kept sample; ``depth`` (S,) are the samples' depths."""
    P, S = alpha.shape
    F, D, Tau = (np.zeros((P, n_bins)) for _ in range(3))
    T = np.ones(P)
    for p in range(P):
        t = 1.0
        for m in range(S):
            if not keep[p, m]:
                continue
            a, k = alpha[p, m], bins[p, m]
            F[p, k] += a * t
            D[p, k] += a * t * depth[m]
            Tau[p, k] += -np.log1p(-a) if a < 1 else np.inf
            t *= 1.0 - a
        T[p] = t
    return F, T, D, Tau


def as_dict(F, T, D, Tau):
    return {"attenuation": F, "transmittance": T, "depth_moment": D, "optical_depth": Tau}


def slabs(alpha, bins, depth, n_bins, boundaries, keep=None):
    """The interval RAF of every depth slab (list, front first)."""
    keep = np.ones(alpha.shape, bool) if keep is None else keep
    layer = depthlayers.layer_of_depth(depth, boundaries)
    return [as_dict(*interval_raf(alpha, bins, depth, n_bins, keep & (layer == l)[None, :]))
            for l in range(len(boundaries) - 1)]


def random_rays(rng, rays=40, samples=32, n_bins=6):
    alpha = rng.uniform(0.0, 0.3, size=(rays, samples))
    alpha[::7, 9] = 1.0  # opaque samples: infinite optical depth, T = 0 behind
    bins = rng.integers(0, n_bins, size=(rays, samples))
    depth = 3.0 + 0.5 * np.arange(samples)
    return alpha, bins, depth


@pytest.mark.parametrize("count", [1, 2, 3, 4, 8])
def test_composed_slabs_are_the_raf_of_the_whole_ray(count):
    rng = np.random.default_rng(count)
    alpha, bins, depth = random_rays(rng)
    bounds = [3.0 + (depth[-1] + 0.5 - 3.0) * l / count for l in range(count + 1)]
    whole = as_dict(*interval_raf(alpha, bins, depth, 6, np.ones(alpha.shape, bool)))
    composed = depthlayers.compose(slabs(alpha, bins, depth, 6, bounds))
    for name, value in whole.items():
        np.testing.assert_allclose(composed[name], value, rtol=1e-12, atol=1e-14, err_msg=name)


@pytest.mark.parametrize("ranks", range(1, 9))
def test_slabs_composited_over_ranks_equal_the_serial_slabs(ranks):
    """Each rank renders the slabs of its own samples; compositing each slab over the ranks in
    visibility order gives the serial slab exactly (and so the serial RAF)."""
    rng = np.random.default_rng(100 + ranks)
    alpha, bins, depth = random_rays(rng, samples=40)
    bounds = [3.0, 6.0, 9.0, 13.0, 23.5]  # slabs of unequal thickness are fine too
    serial = slabs(alpha, bins, depth, 6, bounds)
    # Rank r owns samples [cut_r, cut_r+1) of every ray (a block boundary crossing the ray).
    cuts = np.concatenate([[0], np.sort(rng.choice(np.arange(1, 40), ranks - 1, replace=False)),
                           [40]])
    per_rank = []
    for r in range(ranks):
        keep = np.zeros(alpha.shape, bool)
        keep[:, cuts[r]:cuts[r + 1]] = True
        per_rank.append(slabs(alpha, bins, depth, 6, bounds, keep))
    for l, truth in enumerate(serial):
        got = depthlayers.compose([per_rank[r][l] for r in range(ranks)])
        for name in truth:
            np.testing.assert_allclose(got[name], truth[name], rtol=1e-12, atol=1e-14,
                                       err_msg="slab %d %s" % (l, name))


def test_slab_boundaries_span_the_box_along_the_view():
    cam = {"position": [0.0, 0.0, 10.0], "focal_point": [0.0, 0.0, 0.0]}
    b = depthlayers.slab_boundaries(cam, (-1, -1, -1), (1, 1, 1), 4)
    np.testing.assert_allclose(b, [9.0, 9.5, 10.0, 10.5, 11.0])
    # An eye inside the box: slabs start at the eye.
    b = depthlayers.slab_boundaries({"position": [0, 0, 0.5], "focal_point": [0, 0, -1]},
                                    (-1, -1, -1), (1, 1, 1), 3)
    np.testing.assert_allclose(b, [0.0, 0.5, 1.0, 1.5])
    assert depthlayers.layer_of_depth([9.0, 9.49, 9.5, 11.0, 12.0, 0.0], [9, 9.5, 10, 10.5, 11]
                                      ).tolist() == [0, 0, 1, 3, 3, 0]


def shell_rays(rng, rays=50, samples=40, n_bins=8, count=4):
    """Rays whose bins are single runs inside every slab, in a random order per slab, and met
    again in other slabs (a shell's front and back): one model per slab, none for the ray."""
    alpha = rng.uniform(0.0, 0.25, size=(rays, samples))
    bins = np.zeros((rays, samples), int)
    per = samples // count
    for p in range(rays):
        for l in range(count):
            ks = rng.choice(n_bins, 3, replace=False)
            cuts = np.sort(rng.choice(np.arange(1, per), 2, replace=False))
            for k, run in zip(ks, np.split(np.arange(l * per, (l + 1) * per), cuts)):
                bins[p, run] = k
    depth = 0.5 * np.arange(samples)
    bounds = [0.5 * per * l for l in range(count + 1)]
    return alpha, bins, depth, bounds


class Layered:
    """An object with the attributes of a layered store entry, for raf.reconstruct."""

    def __init__(self, layers):
        # Rays as a one-column image, as raf.reconstruct wants (H, W, N).
        layers = [{k: None if v is None else v[:, None] for k, v in l.items()} for l in layers]
        composed = depthlayers.compose(layers)
        self.attenuation = composed["attenuation"]
        self.transmittance = composed["transmittance"]
        self.depth_moment = composed["depth_moment"]
        self.optical_depth = composed["optical_depth"]
        self.layers = [type("L", (), dict(l)) for l in layers]
        self.bins, self.range = self.attenuation.shape[-1], (0.0, 1.0)
        self.meta = {"opacity": [[0.0, 0.0], [1.0, 0.5]]}


@pytest.mark.parametrize("kind", ["half", "double", "random", "one_off"])
def test_layered_is_exact_where_every_slab_satisfies_the_model(kind):
    rng = np.random.default_rng(7)
    alpha, bins, depth, bounds = shell_rays(rng)
    n = 8
    s = {"half": np.full(n, 0.5), "double": np.full(n, 2.0), "random": rng.uniform(0, 2.5, n),
         "one_off": np.where(np.arange(n) == 3, 0.0, 1.0)}[kind]
    truth_F, truth_T, _, _ = interval_raf(1.0 - (1.0 - alpha) ** s[bins], bins, depth, n,
                                          np.ones(alpha.shape, bool))
    r = Layered(slabs(alpha, bins, depth, n, bounds))
    colors = np.random.default_rng(1).uniform(0, 1, (n, 3))
    truth = (truth_F @ colors)[:, None]
    got = raf.reconstruct(r, colors, opacity_scale=s, method="layered")
    np.testing.assert_allclose(got, truth, atol=1e-10)
    assert modulation.check_method("auto", modulation.channels_of(r)) == "layered"
    if kind != "one_off":  # the single-interval methods cannot know the slabs' order
        worst = np.abs(raf.reconstruct(r, colors, opacity_scale=s, method="consistent")
                       - truth).max()
        assert worst > 1e-3


def test_layered_with_factors_one_is_the_plain_image():
    rng = np.random.default_rng(3)
    alpha, bins, depth, bounds = shell_rays(rng)
    r = Layered(slabs(alpha, bins, depth, 8, bounds))
    colors = rng.uniform(0, 1, (8, 3))
    np.testing.assert_allclose(raf.reconstruct(r, colors, opacity_scale=1.0001,
                                               method="layered"),
                               raf.reconstruct(r, colors), atol=1e-3)
    assert np.abs(raf.reconstruct(r, colors, opacity_scale=0.0, method="layered")).max() == 0


def test_layered_needs_layers():
    F = np.full((2, 2, 3), 0.1)
    r = type("R", (), {"attenuation": F, "transmittance": np.full((2, 2), 0.7), "bins": 3,
                       "range": (0.0, 1.0), "channels": (), "meta": {}})()
    with pytest.raises(raf.RafError, match="depth layers.*--depth-layers"):
        raf.reconstruct(r, "viridis", opacity_scale=0.5, method="layered")


def layered_store_data(seed=5, h=6, w=7, n=5, count=3):
    rng = np.random.default_rng(seed)
    alpha = rng.uniform(0.0, 0.3, size=(h * w, 30))
    bins = rng.integers(0, n, size=(h * w, 30))
    depth = 2.0 + 0.5 * np.arange(30)
    bounds = [2.0 + 15.0 * l / count for l in range(count + 1)]
    layers = slabs(alpha, bins, depth, n, bounds)
    shaped = [{k: v.reshape((h, w) + v.shape[1:]).astype(np.float32) for k, v in l.items()}
              for l in layers]
    whole = as_dict(*interval_raf(alpha, bins, depth, n, np.ones(alpha.shape, bool)))
    whole = {k: v.reshape((h, w) + v.shape[1:]).astype(np.float32) for k, v in whole.items()}
    return shaped, bounds, whole


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_a_layered_store_composes_to_the_unlayered_store(tmp_path, encoding):
    layers, bounds, whole = layered_store_data()
    meta = base_meta()
    plain = raf.write_store(tmp_path / "plain.raf", dict(time_step=0, time=0.0, view=0,
                                                          meta=meta, encoding=encoding, **whole))
    st = raf.write_store(tmp_path / "layered.raf",
                         dict(time_step=0, time=0.0, view=0, meta=meta, encoding=encoding,
                              layers=layers, layer_boundaries=bounds))
    e, p = st.single(), plain.single()
    assert e.depth_layers == 3 and p.depth_layers == 1 and p.layers == []
    assert [l.depth for l in e.layers] == list(zip(bounds, bounds[1:]))
    # The entry's own arrays are the composed RAF, what every reader sees.
    for name in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
        np.testing.assert_allclose(getattr(e, name), getattr(p, name), atol=1e-6, rtol=1e-6,
                                   err_msg=name)
    # Composing the stored layers gives the same RAF: exactly for float32, within the
    # quantisation (or model) of the layers otherwise.
    composed = depthlayers.compose(e.layers)
    tol = {"float32": 1e-6, "png16": 1e-4}.get(encoding)
    for name in ("attenuation", "transmittance"):
        if tol is not None or name == "transmittance":
            np.testing.assert_allclose(composed[name], getattr(p, name),
                                       atol=tol or 0.01, err_msg=name)
    if encoding == "float32":
        for name in ("depth_moment", "optical_depth"):
            np.testing.assert_allclose(composed[name], whole[name], rtol=1e-6, atol=1e-6)
    # Copying the store (verbatim and re-encoded) keeps the layers.
    copy = raf.encode(st, tmp_path / "copy.raf", encoding).single()
    assert copy.depth_layers == 3
    np.testing.assert_array_equal(copy.layers[1].attenuation, e.layers[1].attenuation)
    again = raf.encode(st, tmp_path / "f32.raf", "float32").single()
    assert again.depth_layers == 3
    # raf.reconstruct picks the layered method and it runs on the store.
    img = raf.reconstruct(e, "viridis", opacity_scale=0.5)
    assert np.isfinite(img).all() and img.shape == (6, 7, 3)


def test_layered_entry_bad_input(tmp_path):
    layers, bounds, whole = layered_store_data()
    base = dict(time_step=0, time=0.0, view=0, meta=base_meta())
    with pytest.raises(raf.RafError, match="layer_boundaries"):
        raf.EntryData(**base, layers=layers)
    with pytest.raises(raf.RafError, match="boundaries"):
        raf.EntryData(**base, layers=layers, layer_boundaries=[0, 1])
    with pytest.raises(raf.RafError, match="must not decrease"):
        raf.EntryData(**base, layers=layers, layer_boundaries=[0, 2, 1, 3])
    bad = [dict(l) for l in layers]
    bad[1]["attenuation"] = bad[1]["attenuation"][:, :3]
    with pytest.raises(raf.RafError, match=r"layers\[1\].*shape"):
        raf.EntryData(**base, layers=bad, layer_boundaries=bounds)
    nan = [dict(l) for l in layers]
    nan[2]["transmittance"] = nan[2]["transmittance"].copy()
    nan[2]["transmittance"][0, 0] = np.nan
    with pytest.raises(raf.RafError, match=r"layers\[2\].*NaN"):
        raf.EntryData(**base, layers=nan, layer_boundaries=bounds)
    assert not any(tmp_path.iterdir())


def test_a_reader_refuses_a_damaged_layer_record(tmp_path):
    import json
    layers, bounds, _ = layered_store_data()
    st = raf.write_store(tmp_path / "s.raf", dict(time_step=0, time=0.0, view=0,
                                                  meta=base_meta(), layers=layers,
                                                  layer_boundaries=bounds))
    meta_path = st.single().path / "meta.json"
    doc = json.loads(meta_path.read_text())
    doc["depth_layers"]["arrays"].pop()
    meta_path.write_text(json.dumps(doc))
    with pytest.raises(raf.RafError, match="depth_layers.*3 objects"):
        raf.open(tmp_path / "s.raf")
