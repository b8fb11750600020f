"""Encoding png-light (docs/format.md, "png-light"): F and T as codes of a curve of the light.

Checked against independent truth: the round trip of every value within half a step of the
curve (the curve's inverse evaluated here from its definition), zero light decoded as exactly
zero, and images under opacity factors 0.2..2 within 2/255 of the float32 store's on RAFs made
by the contract's formulas (conftest.synthetic_raf); the layout of the 8-bit planes.
"""

import functools

import numpy as np
import pytest

from conftest import (float32_and_encoded, modulation_cases, synthetic_raf, write_entry,
                      write_two_layers, write_with_depth_channels)

import raf
from raf.encodings import light

write = functools.partial(write_entry, encoding="png-light")


def G(x):
    a, k = 0.2, 0.1 ** 1.25
    x = np.asarray(x, np.float64)
    return np.where(x <= k, x ** a, k ** a + a * k ** (a - 1) * (x - k))


def test_round_trip_within_half_a_step_of_the_curve(tmp_path):
    s = synthetic_raf(30, 40, 8, samples=12, seed=4)
    F, T = s["F"], s["T"]
    e = write(tmp_path, F, T)
    rec = e.meta["arrays"]
    assert rec["attenuation"]["encoding"] == rec["transmittance"]["encoding"] == "png-light"
    w = rec["attenuation"]["step"]
    assert w == pytest.approx(0.003)
    Th, Fh = e.transmittance.astype(np.float64), e.attenuation.astype(np.float64)
    # T within half a step of G, F_k + T^ within half a step of G against G(T^)'s grid
    assert np.abs(G(Th) - G(T)).max() <= w / 2 * (1 + 1e-6) + 1e-7
    err = np.abs(G(Fh + Th[..., None]) - G(F + Th[..., None]))
    assert err[F > 0].max() <= w / 2 * (1 + 1e-6) + 1e-7
    assert (Fh[F == 0] == 0).all()
    assert Fh.min() >= 0


def test_modulated_images_stay_within_2_of_float32(tmp_path):
    ref, got = float32_and_encoded(tmp_path, "png-light")
    for bg, c in modulation_cases():
        a = raf.to_uint8(np.clip(raf.reconstruct(ref, "viridis", bg, opacity_scale=c), 0, 1))
        b = raf.to_uint8(np.clip(raf.reconstruct(got, "viridis", bg, opacity_scale=c), 0, 1))
        assert np.abs(a.astype(int) - b.astype(int)).max() <= 2, (bg, c)


def test_planes_are_8_bit_images_of_one_or_two_byte_rows(tmp_path):
    s = synthetic_raf(6, 9, 4, seed=2)
    F = s["F"].copy()
    F[..., 3] = 0.0  # an empty bin: every code 0, one row of bytes
    e = write(tmp_path, F, s["T"])
    for k in range(4):
        img = raf.read_png(e.path / "attenuation" / ("bin_%03d.png" % k))
        assert img.dtype == np.uint8 and img.shape in ((6, 9), (12, 9))
    assert raf.read_png(e.path / "attenuation" / "bin_003.png").max() == 0
    assert raf.read_png(e.path / "attenuation" / "bin_003.png").shape == (6, 9)
    assert raf.read_png(e.path / "transmittance.png").shape == (12, 9)  # T near 1: codes > 255


def test_with_depth_channels_every_array_is_png16_log(tmp_path):
    s, e = write_with_depth_channels(tmp_path, "png-light")
    assert e.encoding == "png-light"
    assert {r["encoding"] for r in e.meta["arrays"].values()} == {"png16-log"}
    assert np.allclose(e.attenuation, s["F"], rtol=0.003, atol=0)


def test_layers_and_copies(tmp_path):
    s1, s2, e = write_two_layers(tmp_path, "png-light")
    assert e.depth_layers == 2
    rec = e.meta["depth_layers"]["arrays"][1]["attenuation"]
    assert rec["transmittance"] == "layer_01/transmittance.png"
    assert np.abs(e.layers[1].attenuation - s2["F"]).max() < 0.01
    raf.encode(tmp_path / "l.raf", tmp_path / "c.raf", "png-light")  # a verbatim copy
    c = raf.open(tmp_path / "c.raf").single()
    np.testing.assert_array_equal(c.attenuation, e.attenuation)
    np.testing.assert_array_equal(c.layers[0].transmittance, e.layers[0].transmittance)


def test_bad_records_are_refused(tmp_path):
    s = synthetic_raf(5, 6, 3, seed=7)
    e = write(tmp_path, s["F"], s["T"])
    import json
    meta = json.loads((e.path / "meta.json").read_text())
    meta["arrays"]["attenuation"]["step"] = -1
    (e.path / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(raf.RafError, match="'step' must be a number"):
        raf.open(tmp_path / "s.raf").single().attenuation
    with pytest.raises(raf.RafError, match="'step' must be a number in"):
        write(tmp_path, s["F"], s["T"], name="b.raf", encoding_params={"step": 0.5})


def test_codes_never_overflow(tmp_path):
    """Light far above 1 (not a RAF a renderer makes, but a valid array) takes a coarser step
    instead of wrapping its codes."""
    F = np.full((3, 4, 2), 50.0)
    T = np.full((3, 4), 0.5)
    e = write(tmp_path, F, T, encoding_params={"step": 1e-4})
    assert e.meta["arrays"]["attenuation"]["step"] > 1e-4
    assert np.allclose(e.attenuation, F, rtol=0.01)
    q, qT, w = light.quantize(F, T, 1e-4)
    assert int(q.max()) + int(qT.max()) <= 65535
