"""The RAF Catalyst script under a legacy C++ adaptor (vtkCPPythonScriptPipeline, the v1 script
protocol, started from another directory with a relative script path), on 1 to 4 ranks, for
three decompositions: image x-slabs overlapping their neighbours by one cell, unstructured
hexahedra (resampled by the filter at the grid's own points), and two image blocks per rank.
Each in-situ store entry equals the offline store (raf_generate.py) of the whole field the
adaptor dumps."""
import os
import subprocess

import numpy as np
import pytest

import raf

ADAPTOR = os.environ.get("RAF_LEGACY_ADAPTOR")
SOURCE = os.environ.get("RAF_SOURCE", os.path.join(os.path.dirname(__file__), "..", ".."))
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
GRID = [29, 23, 19]  # the adaptor's grid
SETTINGS = dict(RAF_CATALYST_BINS="8", RAF_CATALYST_SIZE="[48,40]", RAF_CATALYST_FREQUENCY="2",
                RAF_CATALYST_OVERWRITE="true", RAF_CATALYST_AZIMUTH="25",
                RAF_CATALYST_ELEVATION="15",
                # exact values are compared: float32, not the compact default
                RAF_CATALYST_ENCODING="float32")

pytestmark = pytest.mark.skipif(not ADAPTOR, reason="RAF_LEGACY_ADAPTOR is not set (run by CTest)")


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("legacy")


def offline(work, whole):
    out = work / "offline.raf"
    if not out.exists():
        cmd = [PVBATCH, os.path.join(SOURCE, "Python", "raf_generate.py"), str(whole),
               "--array", "f", "--bins", "8", "--size", "48", "40", "--azimuth", "25",
               "--elevation", "15", "--encoding", "float32", "-o", str(out)]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    return raf.open(out)


def entry(store, step):
    for e in store.entries:
        if e.time_step == step:
            return e
    raise AssertionError("no entry for step %d in %s" % (step, [x.time_step for x in store.entries]))


@pytest.mark.parametrize("mode", ["image", "unstructured", "multiblock"])
def test_store_equals_offline_store_of_the_whole_field(mode, work):
    # Started elsewhere, with a relative path to the script: the v1 loader's __file__ is that.
    run_dir = work / ("run_" + mode)
    run_dir.mkdir(exist_ok=True)
    script = os.path.relpath(os.path.join(SOURCE, "Python", "catalyst", "raf_pipeline.py"), run_dir)
    for n in (1, 2, 3, 4):
        store_path = work / ("%s_%d.raf" % (mode, n))
        whole = work / "whole.vtk"
        env = dict(os.environ, RAF_CATALYST_OUTPUT=str(store_path), **SETTINGS)
        if mode == "unstructured":
            env["RAF_CATALYST_SAMPLING_DIMENSIONS"] = str(GRID)
        cmd = [MPIEXEC, "-np", str(n), "--oversubscribe", ADAPTOR, mode, script, "3", str(whole)]
        p = subprocess.run(cmd, cwd=run_dir, env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
        assert "Traceback" not in p.stderr, p.stderr[-3000:]
        store = raf.open(store_path)
        assert sorted(e.time_step for e in store.entries) == [0, 2]
        got, want = entry(store, 2), entry(offline(work, whole), 0)
        assert np.abs(got.attenuation - want.attenuation).max() < 1e-5, (mode, n)
        assert np.abs(got.transmittance - want.transmittance).max() < 1e-5, (mode, n)
        assert want.attenuation.max() > 0.01


@pytest.mark.parametrize("mode", ["gap", "misnamed"])
def test_errors_are_one_line_per_distinct_error_from_rank_0(mode, work):
    """A decomposition with a gap (every rank sees it) and an array missing on one rank only:
    on 3 ranks each rendered step prints one error line, from rank 0, naming the ranks and their
    extents; no traceback, no pipeline dump of the request, and the simulation goes on."""
    store_path = work / ("%s.raf" % mode)
    env = dict(os.environ, RAF_CATALYST_OUTPUT=str(store_path), RAF_CATALYST_ARRAY="f",
               **SETTINGS)
    script = os.path.join(SOURCE, "Python", "catalyst", "raf_pipeline.py")
    cmd = [MPIEXEC, "-np", "3", "--oversubscribe", ADAPTOR, mode, script, "3",
           str(work / ("%s_whole.vtk" % mode))]
    p = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=600)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    lines = [l for l in out.splitlines() if "error" in l.lower()]
    assert len(lines) == 2, out[-4000:]  # steps 0 and 2
    for step, line in zip((0, 2), lines):
        assert line.startswith("raf_pipeline: error: step %d: " % step), line
    for bad in ("Traceback", "vtkInformation", "returned failure", "ERROR: In"):
        assert bad not in out, out[-4000:]
    if mode == "gap":
        assert "gap" in lines[0] and "rank 1 [11..18, 0..22, 0..18]" in lines[0], lines[0]
    else:
        assert ("rank 2 (extent [19..28, 0..22, 0..18]): channel 'input' has no point array 'f'"
                in lines[0]), lines[0]
    assert not (store_path / "raf.json").exists()
