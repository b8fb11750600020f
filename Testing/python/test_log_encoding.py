"""Encoding png16-log: planes quantised uniformly in ln(value), so that opacity modulation, which
divides small numbers by small numbers deep in a ray, sees every value to the same relative
precision; and depth codes that keep the order of the mean depths, which the modulation methods
sort by. The truth is the float32 data itself and the bounds the format states."""

import json

import numpy as np
import pytest

import raf
from raf.encodings import planes
from conftest import base_meta


def rays(rng, h=12, w=10, n=8, samples=30):
    """A RAF by the contract's formulas, deep rays included (T down to 1e-9)."""
    alpha = rng.uniform(0.0, 0.6, size=(h, w, samples))
    alpha[0, 0, 7] = 1.0  # an opaque sample: Tau = +inf, T = 0
    bins = rng.integers(0, n, size=(h, w, samples))
    F, D, Tau = (np.zeros((h, w, n)) for _ in range(3))
    T = np.ones((h, w))
    for y in range(h):
        for x in range(w):
            t = 1.0
            for m in range(samples):
                a, k = alpha[y, x, m], bins[y, x, m]
                F[y, x, k] += a * t
                D[y, x, k] += a * t * (2.0 + 0.5 * m)
                Tau[y, x, k] += np.inf if a >= 1 else -np.log1p(-a)
                t *= 1.0 - a
            T[y, x] = t
    return dict(attenuation=F, transmittance=T, depth_moment=D, optical_depth=Tau)


def write(tmp_path, arrays, name="s.raf", **params):
    return raf.write_store(tmp_path / name, dict(time_step=0, time=0.0, view=0, meta=base_meta(),
                                                 encoding="png16-log",
                                                 encoding_params=params or None,
                                                 **arrays)).single()


@pytest.mark.parametrize("step", [0.001, 0.004, 0.03])
def test_every_value_comes_back_within_half_a_step_in_ln(tmp_path, step):
    arrays = rays(np.random.default_rng(1))
    e = write(tmp_path, arrays, step=step)
    for name in ("attenuation", "transmittance", "optical_depth"):
        want = arrays[name].astype(np.float32).astype(np.float64)
        got = getattr(e, name).astype(np.float64)
        assert ((want == 0) == (got == 0)).all(), name  # zero exactly zero, and only zero
        assert (np.isposinf(want) == np.isposinf(got)).all(), name
        ok = (want > 0) & np.isfinite(want)
        ratio = np.abs(np.log(got[ok] / want[ok]))
        assert ratio.max() <= step / 2 * (1 + 1e-6) + 1e-7, (name, ratio.max())


def test_decoded_mean_depths_keep_their_order_through_near_ties(tmp_path):
    rng = np.random.default_rng(2)
    arrays = rays(rng)
    F, D = arrays["attenuation"], arrays["depth_moment"]
    # Near-ties far below the quantisation step: mean depths 1e-6 apart, in both bin orders.
    z = np.where(F > 0, D / np.where(F > 0, F, 1), 0)
    z[..., 3] = z[..., 2] * (1 + 1e-6)
    z[..., 5] = z[..., 6] * (1 + 2e-7)
    arrays["depth_moment"] = z * F
    e = write(tmp_path, arrays)
    Fw = F.astype(np.float32).astype(np.float64)
    Dw = arrays["depth_moment"].astype(np.float32).astype(np.float64)
    true_order = raf.layers.depth_order(Fw.reshape(-1, 8), Dw.reshape(-1, 8))
    got_order = raf.layers.depth_order(e.attenuation.astype(np.float64).reshape(-1, 8),
                                       e.depth_moment.astype(np.float64).reshape(-1, 8))
    np.testing.assert_array_equal(got_order, true_order)
    # and the mean depths themselves stay close (a few steps at most, in a run of ties)
    lit = Fw > 0
    zt = Dw[lit] / Fw[lit]
    zg = e.depth_moment.astype(np.float64)[lit] / e.attenuation.astype(np.float64)[lit]
    assert np.abs(np.log(zg[zt > 0] / zt[zt > 0])).max() < 0.05


@pytest.mark.parametrize("method", ["layers", "depth", "consistent"])
def test_modulated_images_stay_within_two_levels_of_float32(tmp_path, method):
    arrays = rays(np.random.default_rng(3), h=20, w=20)
    ref = raf.write_store(tmp_path / "f.raf", dict(time_step=0, time=0.0, view=0,
                                                    meta=base_meta(), **arrays)).single()
    e = write(tmp_path, arrays)
    for s in (0.2, 0.5, 2.0, np.linspace(0.2, 2.0, 8)):
        for bg in ((0, 0, 0), (1, 1, 1)):
            a = raf.to_uint8(np.clip(raf.reconstruct(ref, "viridis", bg, opacity_scale=s,
                                                     method=method), 0, 1)).astype(int)
            b = raf.to_uint8(np.clip(raf.reconstruct(e, "viridis", bg, opacity_scale=s,
                                                     method=method), 0, 1)).astype(int)
            assert np.abs(a - b).max() <= 2, (s, bg)


def test_record_says_log_and_readers_refuse_what_is_not(tmp_path):
    e = write(tmp_path, rays(np.random.default_rng(4), h=4, w=4))
    meta_path = e.path / "meta.json"
    doc = json.loads(meta_path.read_text())
    rec = doc["arrays"]["attenuation"]
    assert rec["encoding"] == "png16-log" and rec["transform"] == "log" and rec["bits"] == 16
    assert doc["encoding_params"] == {"level": 6, "step": 0.004}
    bad = json.loads(json.dumps(doc))
    del bad["arrays"]["transmittance"]["transform"]
    meta_path.write_text(json.dumps(bad))
    with pytest.raises(raf.RafError, match="transform"):
        raf.open(e.path)
    bad = json.loads(json.dumps(doc))
    bad["arrays"]["attenuation"]["encoding"] = "png16"
    meta_path.write_text(json.dumps(bad))
    with pytest.raises(raf.RafError, match="transform"):
        raf.open(e.path)
    bad = json.loads(json.dumps(doc))
    bad["arrays"]["attenuation"]["offset"][0] = 88.0  # codes then decode beyond float32
    meta_path.write_text(json.dumps(bad))
    with pytest.raises(raf.RafError, match="beyond float32"):
        raf.open(e.path).attenuation
    with pytest.raises(raf.RafError, match="step"):
        raf.EntryData(time_step=0, time=0.0, view=0, meta=base_meta(), encoding="png16-log",
                      encoding_params={"step": 0.5}, **rays(np.random.default_rng(0), 2, 2))


def test_quantize_log_by_hand():
    v = np.array([[0.0, 1.0, np.e, np.inf]])
    q, off, scale = planes.quantize_log(v, 16, 0.5, posinf=True)
    qf = planes.log_levels(16, True)
    assert q.tolist() == [[0, 1, 3, 65535]] and abs(off) < 1e-15 and scale == 0.5 * qf
    back = planes.dequantize_log(q, off, scale, 16, True)
    np.testing.assert_allclose(back, [[0.0, 1.0, np.e, np.inf]])
