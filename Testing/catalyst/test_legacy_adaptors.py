"""The RAF Catalyst script under a legacy C++ adaptor (vtkCPProcessor with a Python pipeline,
started from another directory with a relative script path), on 1 to 4 ranks, for these
decompositions: image x-slabs overlapping their neighbours by one, two and three cells,
unstructured hexahedra (resampled by the filter at the grid's own points), two image blocks per
rank in a vtkMultiBlockDataSet, and two image partitions per rank, overlapping, in a
vtkPartitionedDataSet, and a rank (the last, or rank 0) without data; under the three loaders (vtkCPPythonScriptPipeline, the v1 script
protocol; vtkCPPythonScriptV2Pipeline; vtkCPPythonPipeline::CreateAndInitializePipeline, which
reads the script's version from its first line). Each in-situ store entry equals the offline
store (raf_generate.py) of the whole field the adaptor dumps. Bad inputs (a gap, an array
missing on one rank, two different errors on different ranks) print one line per distinct
error from rank 0 and write nothing."""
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


def run_adaptor(work, mode, n, loader="v1", steps=3):
    """The adaptor on n ranks, started elsewhere with a relative path to the script (the v1
    loader's __file__ is that); returns the store and the output."""
    run_dir = work / ("run_%s_%s" % (mode, loader))
    run_dir.mkdir(exist_ok=True)
    script = os.path.relpath(os.path.join(SOURCE, "Python", "catalyst", "raf_pipeline.py"), run_dir)
    store_path = work / ("%s_%s_%d.raf" % (mode, loader, n))
    env = dict(os.environ, RAF_CATALYST_OUTPUT=str(store_path), **SETTINGS)
    if mode == "unstructured":
        env["RAF_CATALYST_SAMPLING_DIMENSIONS"] = str(GRID)
    cmd = [MPIEXEC, "-np", str(n), "--oversubscribe", ADAPTOR, mode, script, str(steps),
           str(work / "whole.vtk"), loader]
    p = subprocess.run(cmd, cwd=run_dir, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "Traceback" not in p.stderr, p.stderr[-3000:]
    return raf.open(store_path), p.stdout + p.stderr


def assert_equals_offline(store, work, where):
    assert sorted(e.time_step for e in store.entries) == [0, 2], where
    got, want = entry(store, 2), entry(offline(work, work / "whole.vtk"), 0)
    assert want.attenuation.max() > 0.01
    assert np.abs(got.attenuation - want.attenuation).max() < 1e-5, where
    assert np.abs(got.transmittance - want.transmittance).max() < 1e-5, where
    for key in ("dims", "origin", "spacing", "bounds"):  # what the image data describe
        if key in got.meta["source"] and key in want.meta["source"]:
            assert got.meta["source"][key] == want.meta["source"][key], (where, key)


# image: slabs overlapping by one cell; image2, image3: by two and three cells (more than one
# cell of a neighbour's points inside a slab); partitioned: a vtkPartitionedDataSet of two
# image partitions per rank, overlapping each other and the right neighbour by one cell;
# empty-last, empty-first: one rank (the last, or rank 0, which writes the store) hands an
# empty image with no whole extent.
@pytest.mark.parametrize("mode,counts", [("image", (1, 2, 3, 4)), ("unstructured", (1, 2, 3, 4)),
                                         ("multiblock", (1, 2, 3, 4)),
                                         ("partitioned", (1, 2, 3, 4)),
                                         ("image2", (2, 3)), ("image3", (2, 3)),
                                         ("empty-last", (2, 3)), ("empty-first", (2, 3))])
def test_store_equals_offline_store_of_the_whole_field(mode, counts, work):
    for n in counts:
        store, _ = run_adaptor(work, mode, n)
        assert_equals_offline(store, work, (mode, n))


@pytest.mark.parametrize("loader,pipeline,counts", [
    ("detect", "vtkCPPythonScriptV2Pipeline", (1, 2)), ("v2", None, (2,))])
def test_other_loaders(loader, pipeline, counts, work):
    """vtkCPPythonPipeline::CreateAndInitializePipeline reads the script's first line
    ("# script-version: 2") and makes the v2 pipeline, as does vtkCPPythonScriptV2Pipeline
    itself: the stores equal the offline store of the whole field."""
    for n in counts:
        store, out = run_adaptor(work, "image", n, loader)
        if pipeline:
            assert "the script's first line made a %s" % pipeline in out, out[-3000:]
        assert_equals_offline(store, work, (loader, n))


@pytest.mark.parametrize("mode", ["gap", "misnamed", "apart"])
def test_errors_are_one_line_per_distinct_error_from_rank_0(mode, work):
    """A decomposition with a gap (every rank sees it), an array missing on one rank only, and
    two partitions per rank that are not adjacent (the compositor needs one box per rank):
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
    elif mode == "apart":
        assert ("not a box: the pieces of rank 0 own cells that do not form one box" in lines[0]
                and "each rank's pieces must be adjacent" in lines[0]), lines[0]
    else:
        assert ("rank 2 (extent [19..28, 0..22, 0..18]): channel 'input' has no point array 'f'"
                in lines[0]), lines[0]
    assert not (store_path / "raf.json").exists()


def test_two_different_errors_on_different_ranks(work):
    """On 4 ranks, rank 0 calls its array "g" and ranks 1 and 3 hand "f" as cell data: rank 0
    prints, for each rendered step, one line per distinct error naming the ranks that gave it
    and their extents; no traceback, the simulation goes on, and no store is written."""
    store_path = work / "two_errors.raf"
    env = dict(os.environ, RAF_CATALYST_OUTPUT=str(store_path), RAF_CATALYST_ARRAY="f",
               **SETTINGS)
    script = os.path.join(SOURCE, "Python", "catalyst", "raf_pipeline.py")
    cmd = [MPIEXEC, "-np", "4", "--oversubscribe", ADAPTOR, "two-errors", script, "3",
           str(work / "two_errors_whole.vtk")]
    p = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True, timeout=600)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    lines = [l for l in out.splitlines() if "error" in l.lower()]
    missing = ("rank 0 (extent [0..7, 0..22, 0..18]): channel 'input' has no point array 'f' "
               "(point arrays: g)")
    cells = ("ranks 1 (extent [7..14, 0..22, 0..18]), 3 (extent [21..28, 0..22, 0..18]): "
             "channel 'input': array 'f' is cell data; the RAF samples point data")
    assert len(lines) == 4, out[-4000:]  # two errors, steps 0 and 2
    for step, pair in zip((0, 2), (lines[:2], lines[2:])):
        prefix = "raf_pipeline: error: step %d: " % step
        assert all(l.startswith(prefix) for l in pair), pair
        texts = sorted(l[len(prefix):] for l in pair)
        assert texts[0].startswith(missing), texts
        assert texts[1].startswith(cells), texts
        assert "rank 2" not in " ".join(pair), pair
    for bad in ("Traceback", "vtkInformation", "returned failure", "ERROR: In"):
        assert bad not in out, out[-4000:]
    assert not (store_path / "raf.json").exists()
