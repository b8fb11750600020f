"""Every input ParaView can resample (issue 12), straight into the RayAttenuation filter under
pvbatch: rectilinear and structured grids, a polydata point cloud, an AMR dataset and a
multiblock of grids, each made piece by piece by the processes. On 1, 2 and 4 processes the RAF
equals the 1-process one, and it equals the offline store (raf_generate) of the same field
resampled without the filter: ParaView's Resample To Image for the grids and the AMR, an
independent numpy evaluation of the documented Gaussian kernel for the point cloud."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SOURCE, "Python"))
import raf  # noqa: E402

PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
KINDS = ["rectilinear", "structured", "points", "amr", "multiblock"]
_CACHE = {}


def run(kind, np_, tmp_path, reference=False):
    key = (kind, np_)
    if key in _CACHE:
        return _CACHE[key]
    out = str(tmp_path / ("%s_%d.npy" % (kind, np_)))
    cmd = [MPIEXEC, "-np", str(np_), "--oversubscribe", PVBATCH, "--sym",
           os.path.join(HERE, "pv_resample_inputs.py"), kind, out]
    if reference:
        cmd.append(str(tmp_path / ("%s_reference.vti" % kind)))
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, "%s on %d: %s\n%s" % (kind, np_, p.stdout[-3000:], p.stderr[-3000:])
    with open(out + ".json") as fh:
        _CACHE[key] = (np.load(out), json.load(fh))
    return _CACHE[key]


def offline_store(kind, meta, tmp_path):
    """raf_generate on the reference image, with the settings the filter had."""
    opacity = tmp_path / ("%s_opacity.json" % kind)
    opacity.write_text(json.dumps([{"Name": "test opacity", "RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1],
                                    "Points": [v for x, a in meta["opacity"]
                                               for v in (x, a, 0.5, 0.0)]}]))
    s = meta["settings"]
    store = tmp_path / ("%s_offline.raf" % kind)
    cmd = [PVBATCH, os.path.join(SOURCE, "Python", "raf_generate.py"),
           str(tmp_path / ("%s_reference.vti" % kind)), "-o", str(store),
           "--array", meta["array"], "--bins", str(s["bins"]),
           "--size", str(s["size"][0]), str(s["size"][1]),
           "--azimuth", str(s["azimuth"]), "--elevation", str(s["elevation"]),
           "--range", str(meta["range"][0]), str(meta["range"][1]),
           "--opacity", str(opacity), "--tf-range", "preset",
           "--unit-distance", str(meta["unit_distance"]), "--encoding", "float32"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, "raf_generate: %s\n%s" % (p.stdout[-2000:], p.stderr[-2000:])
    entry = raf.open(str(store)).entry(0, 0)
    return np.concatenate([entry.attenuation, entry.transmittance[..., None]], axis=2)


@pytest.mark.parametrize("kind", KINDS)
def test_equal_to_one_process_and_to_the_offline_store(kind, tmp_path):
    one, meta = run(kind, 1, tmp_path, reference=True)
    att = one[..., :-1]
    assert att.sum(axis=2).max() > 0.05, "%s: nothing was rendered" % kind
    assert one[..., -1].min() < 0.95
    offline = offline_store(kind, meta, tmp_path)
    assert offline.shape == one.shape
    diff = float(np.abs(offline - one).max())
    assert diff < 1e-5, "%s: the filter differs from the offline store by %g" % (kind, diff)
    for n in (2, 4):
        got, _ = run(kind, n, tmp_path)
        d = float(np.abs(got - one).max())
        assert d < 1e-5, "%s on %d processes differs from 1 process by %g" % (kind, n, d)
