"""Encoding png-depth (docs/format.md, "png-depth"): each bin's optical depth as a layer in bin
order, coded front to back; T is the light the decoded bins leave.

Checked against independent truth: F and T decoded from the store against the float32 arrays
of RAFs made by the contract's formulas (conftest.synthetic_raf), within the documented bound
(``step`` each); a pixel decoded by hand from its code planes with the record's formulas, written
out here as scalar loops; images under opacity factors 0.2..2 within ``step`` (x 255 levels) of
the float32 store's; empty bins exactly 0, empty pixels exactly T = 1, opaque bins; damaged and
hostile records refused with messages naming the file and the entry.
"""

import functools
import json
import math

import numpy as np
import pytest

from conftest import (float32_and_encoded, modulation_cases, synthetic_raf, write_entry,
                      write_two_layers, write_with_depth_channels)

import raf

STEP = 0.006
write = functools.partial(write_entry, encoding="png-depth")


def codes_of(e, k):
    img = raf.read_png(e.path / "attenuation" / ("bin_%03d.png" % k)).astype(np.int64)
    h = e.attenuation.shape[0]
    return img if img.shape[0] == h else img[:h] | (img[h:] << 8)


def phi_inverse(u):
    """The curve's inverse from docs/format.md, one value at a time."""
    p1 = 1 - math.exp(-1)
    p2 = p1 + math.log(10) / math.e
    if u <= p1:
        return -0.5 * math.log(1 - u)
    if u <= p2:
        return 0.5 * math.exp((u - p1) * math.e)
    return -5 * math.log(max(p2 + math.exp(-1) - u, 1e-300))


@pytest.mark.parametrize("seed,bins", [(1, 16), (4, 8), (9, 32)])
def test_decoded_f_and_t_within_a_step_of_float32(tmp_path, seed, bins):
    s = synthetic_raf(30, 40, bins, samples=3 * bins // 2, seed=seed)
    e = write(tmp_path, s["F"], s["T"])
    rec = e.meta["arrays"]
    assert rec["attenuation"]["encoding"] == rec["transmittance"]["encoding"] == "png-depth"
    assert rec["attenuation"]["step"] == STEP
    F, T = e.attenuation.astype(np.float64), e.transmittance.astype(np.float64)
    assert np.abs(F - s["F"]).max() <= STEP
    assert np.abs(T - s["T"]).max() <= STEP
    assert (F[s["F"] == 0] == 0).all() and F.min() >= 0
    # The decoded pixels are attenuation functions again: T is what the bins leave.
    assert np.abs(F.sum(axis=2) + T - 1).max() < 1e-5


def test_a_pixel_decodes_by_the_documented_formulas(tmp_path):
    s = synthetic_raf(5, 6, 8, samples=12, seed=3)
    e = write(tmp_path, s["F"], s["T"])
    q = np.stack([codes_of(e, k) for k in range(8)], axis=2)
    for y, x in ((0, 0), (2, 3), (4, 5)):
        light = 1.0
        for k in range(8):
            scale = light ** 0.2 / STEP
            top = math.ceil((2 - math.exp(-1) + math.log(10) / math.e) * scale)
            tau = math.inf if q[y, x, k] >= top else phi_inverse(q[y, x, k] / scale)
            f = light * (1 - math.exp(-tau))
            assert e.attenuation[y, x, k] == pytest.approx(f, abs=1e-6)
            light *= math.exp(-tau)
        assert e.transmittance[y, x] == pytest.approx(light, abs=1e-6)


def test_modulated_images_stay_within_a_step_of_float32(tmp_path):
    ref, got = float32_and_encoded(tmp_path, "png-depth")
    for bg, c in modulation_cases():
        for method in ("auto", "layers"):
            a = np.clip(raf.reconstruct(ref, "viridis", bg, opacity_scale=c, method=method), 0, 1)
            b = np.clip(raf.reconstruct(got, "viridis", bg, opacity_scale=c, method=method), 0, 1)
            assert np.abs(a - b).max() <= STEP, (bg, c, method)


def test_empty_opaque_and_untouched_pixels(tmp_path):
    s = synthetic_raf(4, 5, 3, seed=2)
    F, T = s["F"].copy(), s["T"].copy()
    F[0, 0], T[0, 0] = 0.0, 1.0            # a ray that met nothing
    F[1, 1], T[1, 1] = [0.25, 0.75, 0.0], 0.0  # bin 1 opaque: it takes all that is left
    e = write(tmp_path, F, T)
    assert (e.attenuation[0, 0] == 0).all() and e.transmittance[0, 0] == 1.0
    assert e.transmittance[1, 1] == 0.0 and e.attenuation[1, 1, 2] == 0.0
    assert e.attenuation[1, 1, 0] == pytest.approx(0.25, abs=STEP)
    assert e.attenuation[1, 1, 0] + e.attenuation[1, 1, 1] == pytest.approx(1.0, abs=1e-6)
    for k in range(3):
        img = raf.read_png(e.path / "attenuation" / ("bin_%03d.png" % k))
        assert img.dtype == np.uint8 and img.shape in ((4, 5), (8, 5))
    assert not (e.path / "transmittance.png").exists()
    assert e.payload_bytes()["transmittance"] == 0


def test_with_depth_channels_every_array_is_png16_log(tmp_path):
    s, e = write_with_depth_channels(tmp_path, "png-depth")
    assert e.encoding == "png-depth"
    assert {r["encoding"] for r in e.meta["arrays"].values()} == {"png16-log"}
    assert np.allclose(e.attenuation, s["F"], rtol=0.003, atol=0)
    assert np.allclose(e.optical_depth, s["Tau"], rtol=0.003, atol=0)


def test_not_an_attenuation_function_is_stored_as_light_codes(tmp_path):
    s = synthetic_raf(6, 7, 4, seed=3)
    F = s["F"] * 1.5  # T + sum F = 1.5 - T / 2, not 1
    e = write(tmp_path, F, s["T"])
    assert e.encoding == "png-depth"
    assert {r["encoding"] for r in e.meta["arrays"].values()} == {"png-light"}
    assert np.abs(e.attenuation - F).max() < 0.01


def test_layers_and_copies(tmp_path):
    s1, s2, e = write_two_layers(tmp_path, "png-depth")
    assert e.depth_layers == 2
    rec = e.meta["depth_layers"]["arrays"][1]["transmittance"]
    assert rec["files"][0] == "layer_01/attenuation/bin_000.png"
    assert np.abs(e.layers[1].attenuation - s2["F"]).max() <= STEP
    assert np.abs(e.layers[1].transmittance - s2["T"]).max() <= STEP
    raf.encode(tmp_path / "l.raf", tmp_path / "c.raf", "png-depth")  # a verbatim copy
    c = raf.open(tmp_path / "c.raf").single()
    np.testing.assert_array_equal(c.attenuation, e.attenuation)
    np.testing.assert_array_equal(c.layers[0].transmittance, e.layers[0].transmittance)
    # and re-encoded from float32
    raf.encode(tmp_path / "l.raf", tmp_path / "f.raf", "float32")
    raf.encode(tmp_path / "f.raf", tmp_path / "d.raf", "png-depth")
    d = raf.open(tmp_path / "d.raf").single()
    assert np.abs(d.layers[0].attenuation - s1["F"]).max() <= 2 * STEP


def _edit(e, change):
    meta = json.loads((e.path / "meta.json").read_text())
    change(meta["arrays"])
    (e.path / "meta.json").write_text(json.dumps(meta))


@pytest.mark.parametrize("change,message", [
    (lambda a: a["attenuation"].update(step=-1), r"arrays.attenuation: 'step' must be a number"),
    (lambda a: a["transmittance"].update(step="x"),
     r"arrays.transmittance: 'step' must be a number"),
    (lambda a: a["attenuation"].update(files=a["attenuation"]["files"][:2]),
     r"arrays.attenuation: 'files' must list 3 file names"),
    (lambda a: a["transmittance"].update(files=[]), r"arrays.transmittance: 'files' must list"),
    (lambda a: a["attenuation"].pop("step"), r"arrays.attenuation.*'step'"),
    (lambda a: a["attenuation"].update(files=["../../x.png"] * 3), r"files\[0\]"),
])
def test_hostile_records_are_refused(tmp_path, change, message):
    s = synthetic_raf(5, 6, 3, seed=7)
    e = write(tmp_path, s["F"], s["T"])
    _edit(e, change)
    with pytest.raises(raf.RafError, match=message) as info:
        x = raf.open(tmp_path / "s.raf").single()
        x.attenuation, x.transmittance
    assert "entry time step 0, view 0" in str(info.value)


def test_damaged_planes_are_refused_naming_file_and_entry(tmp_path):
    s = synthetic_raf(5, 6, 3, seed=8)
    e = write(tmp_path, s["F"], s["T"])
    target = e.path / "attenuation" / "bin_001.png"
    data = target.read_bytes()
    target.write_bytes(data[:len(data) // 2])
    for array in ("attenuation", "transmittance"):
        with pytest.raises(raf.RafError) as info:
            getattr(raf.open(tmp_path / "s.raf").single(), array)
        msg = str(info.value)
        assert "bin_001.png" in msg and "entry time step 0, view 0" in msg, msg
    target.write_bytes(raf.encode_png(np.zeros((4, 6), np.uint8)))  # wrong height
    with pytest.raises(raf.RafError, match=r"bin_001\.png must be an 8-bit gray PNG of 6x5"):
        raf.open(tmp_path / "s.raf").single().attenuation
    target.unlink()
    with pytest.raises(raf.RafError, match=r"bin_001\.png, which does not exist"):
        raf.open(tmp_path / "s.raf")


def test_parameters_are_checked(tmp_path):
    s = synthetic_raf(5, 6, 3, seed=7)
    with pytest.raises(raf.RafError, match="'step' must be a number in 0.0001..0.1"):
        write(tmp_path, s["F"], s["T"], name="b.raf", encoding_params={"step": 0.5})
    with pytest.raises(raf.RafError, match="takes no parameter 'bits'"):
        write(tmp_path, s["F"], s["T"], name="c.raf", encoding_params={"bits": 8})
    e = write(tmp_path, s["F"], s["T"], name="d.raf", encoding_params={"step": 0.002})
    assert e.meta["arrays"]["attenuation"]["step"] == 0.002
    assert np.abs(e.attenuation - s["F"]).max() <= 0.002
