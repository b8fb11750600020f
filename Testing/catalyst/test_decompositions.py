"""The filter under the decompositions ParaView's own pipelines make, on 1, 2 and 4 processes:
image pieces, ResampleToImage upstream (which decomposes collectively: it crashed when the
filter asked every process for piece 0 of 1 with its own extent), an unstructured grid straight
into the filter (resampled inside), ghost layers marked in vtkGhostType, and a multiblock of
image sources (several image blocks per process). Each equals the 1-process result, and the
unstructured grid equals ResampleToImage followed by the filter."""
import os
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")


_CACHE = {}


def run(kind, np_, tmp_path):
    if (kind, np_) in _CACHE:
        return _CACHE[kind, np_]
    out = tmp_path / ("%s_%d.npy" % (kind, np_))
    cmd = [MPIEXEC, "-np", str(np_), "--oversubscribe", PVBATCH, "--sym",
           os.path.join(HERE, "pv_pipelines.py"), kind, str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, "%s on %d: %s\n%s" % (kind, np_, p.stdout[-3000:], p.stderr[-3000:])
    _CACHE[kind, np_] = np.load(out)
    return _CACHE[kind, np_]


# 4 processes for the two resampling paths (the crash), 2 for the others: the machine is small.
@pytest.mark.parametrize("kind,counts", [("resample", (2, 4)), ("unstructured", (2, 4)),
                                         ("wavelet", (2,)), ("ghosts", (2,)), ("group", (2,))])
def test_equal_to_one_process(kind, counts, tmp_path):
    one = run(kind, 1, tmp_path)
    assert one[..., :-1].max() > 0.01  # something was rendered
    for n in counts:
        got = run(kind, n, tmp_path)
        assert np.abs(got - one).max() < 1e-5, (kind, n, np.abs(got - one).max())


def test_unstructured_equals_resample_then_filter(tmp_path):
    a = run("unstructured", 2, tmp_path)
    b = run("resample", 2, tmp_path)
    assert np.abs(a - b).max() < 1e-6


def test_group_equals_the_single_source(tmp_path):
    a = run("group", 2, tmp_path)
    b = run("wavelet", 1, tmp_path)
    assert np.abs(a - b).max() < 1e-5
