"""Real RAFs: the shared test vectors (an independent numpy implementation of the contract)
go through the writer and the reader unchanged, and reconstruct consistently.

The vectors are part of the project (Testing/data/test-vectors); the tests fail, not skip, when
they are missing.
Also checks, when ``pvpython`` is installed, that the package imports and works inside it.
"""

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import raf
from conftest import PYTHON_DIR

#: The test vectors, copied into the project (Testing/data/test-vectors, see its README).
VECTORS = PYTHON_DIR.parent / "Testing" / "data" / "test-vectors"
CASES = sorted(p.stem for p in VECTORS.glob("*.json"))


def _load(case):
    doc = json.loads((VECTORS / (case + ".json")).read_text())
    arrays = {name: np.fromfile(VECTORS / ("%s.%s.f32" % (case, name)), "<f4").reshape(shape)
              for name, shape in doc["arrays"].items()}
    return doc, arrays


def test_the_three_vectors_are_there():
    assert CASES == ["parallel_5bins_narrow_range", "persp_8bins", "persp_inside_16bins_channels"]


@pytest.mark.parametrize("case", CASES)
def test_vector_round_trip(tmp_path, case):
    doc, a = _load(case)
    meta = {key: doc[key] for key in ("camera", "range", "opacity", "sample_distance",
                                      "unit_distance")}
    meta.update(array="field", component=0, range_mode="custom",
                source={"input": doc["volume"]["file"], "dims": doc["volume"]["dims"],
                        "origin": doc["volume"]["origin"], "spacing": doc["volume"]["spacing"]},
                timings={"samples": doc["samples"]})
    raf.append_entry(tmp_path / "v.raf", time_step=0, time=0.0, view=0,
                         attenuation=a["F"], transmittance=a["T"], depth_moment=a["D"],
                         optical_depth=a["Tau"], meta=meta)
    e = raf.open(tmp_path / "v.raf").single()
    assert e.size == tuple(doc["size"]) and e.bins == doc["bins"]
    assert e.range == tuple(doc["range"]) and e.meta["camera"] == doc["camera"]
    for name, attr in (("F", "attenuation"), ("T", "transmittance"), ("D", "depth_moment"),
                       ("Tau", "optical_depth")):
        assert getattr(e, attr).tobytes() == a[name].tobytes()  # bit-exact through the store
    # The contract's invariant sum_k F(k) + T = 1 makes a uniform colour reconstruct to itself.
    np.testing.assert_allclose(e.attenuation.sum(axis=2) + e.transmittance, 1.0, atol=1e-5)
    grey = np.full((e.bins, 3), 0.5)
    np.testing.assert_allclose(raf.reconstruct(e, grey, (0.5, 0.5, 0.5)), 0.5, atol=1e-5)
    image = raf.reconstruct(e, "Cool to Warm", (1, 1, 1))
    assert image.shape == (doc["size"][1], doc["size"][0], 3)
    assert image.min() >= -1e-6 and image.max() <= 1 + 1e-6


@pytest.mark.skipif(shutil.which("pvpython") is None, reason="pvpython not installed")
def test_works_inside_pvpython(tmp_path):
    script = (
        "import numpy as np, raf\n"
        "F = np.full((2, 3, 4), 0.1, np.float32); T = np.full((2, 3), 0.6, np.float32)\n"
        "raf.append_entry(%r, time_step=0, time=0.0, view=0, attenuation=F, transmittance=T,\n"
        "                 meta={'range': [0.0, 1.0]})\n"
        "img = raf.reconstruct(raf.open(%r), 'viridis', (1, 1, 1))\n"
        "raf.write_png(%r, img)\n"
        "print(raf.read_png(%r).shape)\n"
    ) % ((str(tmp_path / "s.raf"),) * 2 + (str(tmp_path / "o.png"),) * 2)
    env = dict(os.environ, PYTHONPATH=str(PYTHON_DIR))
    result = subprocess.run(["pvpython", "--force-offscreen-rendering", "-c", script],
                            env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "(2, 3, 3)" in result.stdout
