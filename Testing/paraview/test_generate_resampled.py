"""raf_generate on files that are not image data (issue 12): unstructured grids (.vtu, a
two-piece .pvtu, legacy .vtk, Exodus when VTK can write it), a grid with only a cell array (averaged to its points first), a
rectilinear grid (.vtr, legacy .vtk), a structured grid (.vts), a point cloud (.vtp) and a
multiblock (.vtm) and AMR (.vthb), all made from analytic fields by pv_write_inputs.py. Each file, read by
ParaView's reader (its own pieces on each process) and resampled inside the filter at
--sampling-dimensions, must give the store of its independent truth (the file read back by VTK's
reader and resampled by VTK's vtkResampleToImage at the same dimensions, or interpolated by
VTK's vtkPointInterpolator with the documented Gaussian kernel for the cloud) within 1e-5, on 1
and 2 processes (4 for the parallel file and the cloud). Files the generator cannot use end in
one line naming the file, exit status 2 and no store, on 1 and 2 processes."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "Python"))
import raf  # noqa: E402

GENERATE = ROOT / "Python" / "raf_generate.py"
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
PVPYTHON = os.environ.get("RAF_PVPYTHON", str(Path(PVBATCH).with_name("pvpython")))
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"))
COMMON = ["--bins", "8", "--size", "40", "32", "--azimuth", "30", "--elevation", "20",
          "--encoding", "float32"]
#: The opacity per unit length: the blobs fields span 2 units, the wavelet 12.
UNIT = {"RTData": "8", "blobs": "0.1", "cell_blobs": "0.1", "Gaussian-Pulse": "0.05"}
FILES = ["tets.vtu", "tets.pvtu", "tets_legacy.vtk", "tets.exo", "cells.vtu", "rect.vtr",
         "rect_legacy.vtk", "sgrid.vts", "points.vtp", "blocks.vtm", "pulse.vthb"]
#: Processes besides 1 for each file (4 where the readers' pieces and the kernel sums matter).
PROCESSES = {"tets.pvtu": (2, 4), "points.vtp": (2, 4)}


def run(cmd, np_=1):
    cmd = [str(c) for c in cmd]
    if np_ > 1:
        cmd = [MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-np", str(np_)] + cmd
    return subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("inputs")
    p = run([PVPYTHON, HERE / "pv_write_inputs.py", folder])
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    return folder, json.loads((folder / "inputs.json").read_text())


def preset(folder):
    """An opacity preset in its own units (0..1), stretched by raf_generate over the bin range."""
    path = folder / "opacity.json"
    path.write_text(json.dumps([{"Name": "ramp", "RGBPoints": [0, 1, 1, 1, 1, 1, 1, 1],
                                 "Points": [0.0, 0.0, 0.5, 0.0, 0.3, 0.02, 0.5, 0.0,
                                            1.0, 0.5, 0.5, 0.0]}]))
    return path


def store(path, *args, np_=1, out):
    p = run([PVBATCH, GENERATE, path, "-o", out, *COMMON, *args], np_)
    assert p.returncode == 0, "%s on %d: %s\n%s" % (path, np_, p.stdout[-2000:], p.stderr[-2000:])
    entry = raf.open(str(out)).entry(0, 0)
    return np.concatenate([entry.attenuation, entry.transmittance[..., None]], axis=2), p.stdout


@pytest.mark.parametrize("name", FILES)
def test_equals_the_store_of_vtk_resampling(name, inputs, tmp_path):
    folder, table = inputs
    if name not in table:
        pytest.skip("%s: this VTK has no Exodus writer to make it" % name)
    spec = table[name]
    dims = [str(d) for d in spec["dims"]]
    args = ["--array", spec["array"], "--unit-distance", UNIT[spec["array"]]]
    if name in ("tets.vtu", "points.vtp"):
        # A preset stretched over the bin range: that of the resampled field, which the
        # generator learns from the filter before rendering (auto range otherwise too).
        args += ["--opacity", str(preset(tmp_path))]
    truth, _ = store(spec["reference"], *args, out=tmp_path / "truth.raf")
    assert truth[..., :-1].sum(axis=2).max() > 0.05, "%s: nothing was rendered" % name
    assert truth[..., -1].min() < 0.95
    for np_ in (1,) + PROCESSES.get(name, (2,)):
        out = tmp_path / ("np%d.raf" % np_)
        got, stdout = store(folder / name, "--sampling-dimensions", *dims, *args, np_=np_, out=out)
        assert "resampled to %s x %s x %s points" % tuple(dims) in stdout, stdout
        diff = float(np.abs(got - truth).max())
        assert diff < 1e-5, "%s on %d process(es) differs from the truth by %g" % (name, np_, diff)
        meta = raf.open(str(out)).entry(0, 0).meta
        assert meta["source"]["dims"] == spec["dims"]
        assert meta["source"]["data_type"].startswith("vtk")


def test_automatic_sampling_dimensions(inputs, tmp_path):
    """Without --sampling-dimensions the filter picks about as many points as the input has."""
    folder, _ = inputs
    p = run([PVBATCH, GENERATE, folder / "rect.vtr", "-o", tmp_path / "auto.raf", *COMMON])
    assert p.returncode == 0, p.stderr[-2000:]
    dims = raf.open(str(tmp_path / "auto.raf")).entry(0, 0).meta["source"]["dims"]
    assert 0.5 * 12 ** 3 <= np.prod(dims) <= 2.0 * 12 ** 3, dims


def bad_inputs(folder):
    """(file, extra arguments, words of the one error line) of inputs the generator refuses."""
    from_text = folder / "garbage.vtu"
    from_text.write_text("this is not a VTK file\n")
    truncated = folder / "truncated.vtu"
    whole = (folder / "tets.vtu").read_bytes()
    truncated.write_bytes(whole[:len(whole) // 2])
    table = folder / "table.csv"
    table.write_text("a,b\n1,2\n3,4\n")
    # Files that ParaView reads but that hold nothing to bin: tetrahedra without arrays, an
    # unstructured grid without points, point clouds inside a multiblock.
    make = folder / "make_bad.py"
    make.write_text("""
import sys
from vtkmodules.vtkCommonDataModel import vtkMultiBlockDataSet, vtkPolyData, vtkUnstructuredGrid
from vtkmodules.vtkIOLegacy import vtkDataSetWriter
from vtkmodules.vtkIOXML import (vtkXMLMultiBlockDataWriter, vtkXMLPolyDataWriter,
                                 vtkXMLUnstructuredGridReader, vtkXMLUnstructuredGridWriter)
folder = sys.argv[1]
r = vtkXMLUnstructuredGridReader()
r.SetFileName(folder + "/tets.vtu")
r.Update()
ug = r.GetOutput()
ug.GetPointData().Initialize()
ug.GetCellData().Initialize()
w = vtkXMLUnstructuredGridWriter()
w.SetFileName(folder + "/noarrays.vtu")
w.SetInputData(ug)
w.Write()
w = vtkDataSetWriter()
w.SetFileName(folder + "/empty.vtk")
w.SetInputData(vtkUnstructuredGrid())
w.Write()
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
pr = vtkXMLPolyDataReader()
pr.SetFileName(folder + "/points.vtp")
pr.Update()
mb = vtkMultiBlockDataSet()
mb.SetBlock(0, pr.GetOutput())
mb.SetBlock(1, pr.GetOutput())
w = vtkXMLMultiBlockDataWriter()
w.SetFileName(folder + "/clouds.vtm")
w.SetInputData(mb)
w.Write()
""")
    p = run([PVPYTHON, make, folder])
    assert p.returncode == 0, p.stderr[-2000:]
    return [
        (from_text, [], "ParaView has no reader for this file"),
        (truncated, [], "ParaView cannot read it"),
        (table, [], "holds a vtkTable, which the RAF cannot resample"),
        (folder / "noarrays.vtu", [], "has no point or cell arrays"),
        (folder / "tets.vtu", ["--array", "nothere"], "has no point or cell array 'nothere'"),
        (folder / "points.vtp", ["--array", "nothere"], "has no point or cell array 'nothere' (point arrays: blobs"),
        (folder / "empty.vtk", [], "holds a vtkUnstructuredGrid with no points"),
        (folder / "clouds.vtm", [], "point clouds are resampled only as one polydata"),
    ]


@pytest.mark.parametrize("np_", [1, 2])
def test_bad_inputs_end_in_one_line(inputs, tmp_path, np_):
    folder, _ = inputs
    for path, args, words in bad_inputs(folder):
        out = tmp_path / ("bad_%s.raf" % path.name)
        p = run([PVBATCH, GENERATE, path, "-o", out, *COMMON, *args], np_)
        assert p.returncode == 2, (path, np_, p.stdout[-1500:], p.stderr[-1500:])
        lines = [ln for ln in p.stderr.splitlines() if "error" in ln.lower()]
        assert len(lines) == 1, (path, np_, p.stderr)
        assert words in lines[0] and str(path) in lines[0], (path, lines[0])
        assert lines[0].startswith("raf_generate: error: ")
        assert "Traceback" not in p.stderr and not out.exists(), (path, p.stderr)
        leftovers = [q for q in tmp_path.iterdir() if q.name.startswith("bad_")]
        assert not leftovers, leftovers
