"""raf_generate.py applies presets as ParaView does and reports progress (issue 11, items 2, 4).

A preset written on [0, 1] is rescaled to the bin range by default: the store equals the one
made with the same preset rescaled by hand to that range (byte for byte in every payload).
``--tf-range preset`` keeps the preset's own values. The ground truth interpolates the preset's
colour space as VTK does, and the store's record of its colours reproduces it. Every finished
view prints one progress line with the count and the time left.
"""
import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_generate import RAW, VOLUME, run  # noqa: E402

import raf  # noqa: E402

NORMALISED = {"Name": "n", "ColorSpace": "Diverging",
              "RGBPoints": [0.0, 0.23, 0.299, 0.754, 0.5, 0.865, 0.865, 0.865,
                            1.0, 0.706, 0.016, 0.15],
              "Points": [0.0, 0.0, 0.5, 0.0, 0.3, 0.05, 0.5, 0.0, 1.0, 0.7, 0.5, 0.0]}


def by_hand(doc, s0, s1):
    out = dict(doc)
    for key in ("RGBPoints", "Points"):
        flat = list(doc[key])
        x0, x1 = flat[0], flat[-4]
        for i in range(0, len(flat), 4):
            flat[i] = s0 + (flat[i] - x0) * (s1 - s0) / (x1 - x0)
        out[key] = flat
    return out


def generate(tmp_path, name, doc, *extra):
    tfp = tmp_path / (name + ".json")
    tfp.write_text(json.dumps(doc))
    out = tmp_path / (name + ".raf")
    p = run([VOLUME, *RAW, "--bins", 8, "--size", 24, 20,
             "--opacity", tfp, "--ground-truth", tfp, "--views", 2, *extra, "-o", out])
    return raf.open(out), p


def test_normalised_preset_equals_its_copy_rescaled_by_hand(tmp_path):
    a, p = generate(tmp_path, "normalised", NORMALISED)
    s0, s1 = a.entries[0].range
    b, _ = generate(tmp_path, "by_hand", by_hand(NORMALISED, s0, s1), "--tf-range", "preset")
    for ea, eb in zip(a.entries, b.entries):
        assert np.array_equal(ea.attenuation, eb.attenuation)
        assert np.array_equal(ea.transmittance, eb.transmittance)
        assert np.array_equal(ea.ground_truth.rgb, eb.ground_truth.rgb)
        assert ea.meta["opacity"] == eb.meta["opacity"]
    assert a.entries[0].meta["opacity"][0][0] == pytest.approx(s0)
    assert a.entries[0].meta["opacity"][-1][0] == pytest.approx(s1)
    # Progress: one line per view, with the count and the time left.
    lines = [ln for ln in p.stderr.splitlines() if ln.startswith("raf_generate: [")]
    assert [ln.split("]")[0] for ln in lines] == ["raf_generate: [1/2", "raf_generate: [2/2"]
    assert all("left" in ln for ln in lines)


def test_preset_values_kept_with_tf_range_preset(tmp_path):
    store, _ = generate(tmp_path, "own", NORMALISED, "--tf-range", "preset")
    e = store.entries[0]
    # On 0..1 of data reaching ~255 every sample is at the last point: opacity 0.7 throughout.
    assert e.meta["opacity"][-1] == [1.0, 0.7]


def test_ground_truth_uses_the_colour_space_and_its_record_reproduces_it(tmp_path):
    store, _ = generate(tmp_path, "gt", NORMALISED)
    e = store.entries[0]
    s0, s1 = e.range
    want = raf.TransferFunction(name="n", color_space="Diverging",
                                rgb_points=[tuple(NORMALISED["RGBPoints"][i:i + 4])
                                            for i in range(0, 12, 4)]).rescaled((s0, s1))
    v = np.linspace(s0, s1, 301)
    recorded = raf.color_function(e.ground_truth.color)(v)
    assert np.abs(recorded - want.color(v)).max() <= 1 / 255
    # and it is not the RGB interpolation of the three points
    rgb = raf.color_function(want.rgb_points)(v)
    assert np.abs(recorded - rgb).max() > 0.05


def test_raf_encode_prints_a_progress_line_per_entry(tmp_path):
    import subprocess
    from test_generate import ENV, PY
    src = tmp_path / "three.raf"
    w = raf.StoreWriter(src)
    rng = np.random.default_rng(0)
    for t in range(3):
        F = (rng.random((6, 5, 4)) * 0.2).astype(np.float32)
        w.add(time_step=t, time=float(t), view=0, attenuation=F,
              transmittance=(1.0 - F.sum(axis=2)).astype(np.float32), meta={"range": [0.0, 1.0]})
    w.commit()
    p = subprocess.run([PY, "-m", "raf", "encode", src, "--encoding", "png16", "-o",
                        tmp_path / "out.raf"], env=ENV, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    lines = p.stderr.splitlines()
    assert [ln.split("]")[0] for ln in lines] == ["raf encode: [%d/3" % i for i in (1, 2, 3)]
    assert all("left" in ln and "\r" not in ln for ln in lines)


PVCC = """<?xml version="1.0"?>
<PVCameraConfiguration description="ParaView camera configuration" version="1.0">
  <Proxy group="views" type="RenderView" id="4" servers="21">
    <Property name="CameraPosition" number_of_elements="3"><Element index="0" value="20.5"/>
      <Element index="1" value="20"/><Element index="2" value="150"/></Property>
    <Property name="CameraFocalPoint" number_of_elements="3"><Element index="0" value="20"/>
      <Element index="1" value="20"/><Element index="2" value="20"/></Property>
    <Property name="CameraViewUp" number_of_elements="3"><Element index="0" value="0"/>
      <Element index="1" value="1"/><Element index="2" value="0"/></Property>
    <Property name="CameraViewAngle" number_of_elements="1"><Element index="0" value="25"/></Property>
  </Proxy>
</PVCameraConfiguration>
"""


def test_pvcc_camera_equals_the_same_json_camera_and_pvsm_is_refused(tmp_path):
    (tmp_path / "c.pvcc").write_text(PVCC)
    (tmp_path / "c.json").write_text(json.dumps({"position": [20.5, 20, 150],
                                                 "focal_point": [20, 20, 20],
                                                 "view_up": [0, 1, 0], "view_angle": 25}))
    stores = []
    for cam in ("c.pvcc", "c.json"):
        out = tmp_path / (cam + ".raf")
        run([VOLUME, *RAW, "--bins", 4, "--size", 16, 12, "--camera", tmp_path / cam, "-o", out])
        stores.append(raf.open(out).entries[0])
    assert np.array_equal(stores[0].attenuation, stores[1].attenuation)
    assert stores[0].meta["camera"] == stores[1].meta["camera"]
    state = tmp_path / "s.pvsm"
    state.write_text("<ParaView/>")
    p = run([state, "-o", tmp_path / "s.raf"], check=False)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "state file" in p.stderr
    assert not (tmp_path / "s.raf").exists()
