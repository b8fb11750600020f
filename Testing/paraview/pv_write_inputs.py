"""pvpython driver for test_generate_resampled.py: small files of every non-image kind that
raf_generate accepts, made from analytic fields, and for each the independent truth the test
compares with.

    pvpython pv_write_inputs.py FOLDER

Writes into FOLDER, with plain VTK writers:

- ``tets.vtu``, ``tets_legacy.vtk``, ``tets.pvtu`` (two pieces), ``tets.exo`` (when VTK has its
  Exodus writer): ParaView's Wavelet (an analytic field, RTData) cut into tetrahedra;
- ``cells.vtu``: hexahedra carrying only a cell array (the blobs field at the cell centres;
  its reference, and the AMR's, averages the cell array to the points first, as raf_generate
  does);
- ``rect.vtr`` and ``rect_legacy.vtk``: a stretched rectilinear grid; ``sgrid.vts``: a rotated,
  stretched structured grid; ``blocks.vtm``: two rectilinear halves in a multiblock; all with
  the blobs field of ``Python/raf_make_volume.py`` at their points;
- ``points.vtp``: a cloud of random points (vertices) with the blobs field;
- ``pulse.vthb``: VTK's AMR Gaussian pulse (two levels, a cell array).

and ``inputs.json``: per file its array, sampling dimensions and reference image
``NAME_EXT_ref.vti``: the file read back with VTK's own reader and resampled by VTK's
vtkResampleToImage at those dimensions over its bounds, or for the cloud interpolated by VTK's
vtkPointInterpolator with the Gaussian kernel the filter documents (radius 2h, sharpness 2, h
the largest image spacing, 0 where no point is that close; docs/gui.md).
"""
import json
import os
import sys

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import (vtkCellArray, vtkImageData, vtkMultiBlockDataSet,
                                           vtkPolyData, vtkRectilinearGrid, vtkStructuredGrid)
from vtkmodules.vtkFiltersCore import vtkAppendFilter, vtkCellDataToPointData, vtkResampleToImage
from vtkmodules.vtkFiltersGeneral import vtkDataSetTriangleFilter
from vtkmodules.vtkFiltersPoints import vtkGaussianKernel, vtkPointInterpolator
from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
from vtkmodules.vtkIOLegacy import vtkDataSetWriter, vtkGenericDataObjectReader
from vtkmodules.vtkIOXML import (vtkXMLGenericDataObjectReader, vtkXMLImageDataWriter,
                                 vtkXMLMultiBlockDataWriter, vtkXMLPolyDataWriter,
                                 vtkXMLRectilinearGridWriter, vtkXMLStructuredGridWriter,
                                 vtkXMLUnstructuredGridWriter)
from vtkmodules.vtkIOParallelXML import vtkXMLPUnstructuredGridWriter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Python"))
from raf_make_volume import blobs  # noqa: E402  (the closed-form field of the analytic volumes)

#: Image points per axis, different on every axis (an exchanged axis shows).
DIMS = [14, 12, 18]
N = 12  # points per axis of the grids


def axis(n, stretch):
    u = np.linspace(0.0, 1.0, n)
    return -1.0 + 2.0 * (u + stretch * np.sin(np.pi * u) / np.pi)


def named(values, name):
    a = numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float64), deep=1)
    a.SetName(name)
    return a


def rectilinear(xs, ys, zs):
    g = vtkRectilinearGrid()
    g.SetDimensions(len(xs), len(ys), len(zs))
    for setter, c in ((g.SetXCoordinates, xs), (g.SetYCoordinates, ys), (g.SetZCoordinates, zs)):
        setter(numpy_to_vtk(np.ascontiguousarray(c), deep=1))
    z, y, x = np.meshgrid(zs, ys, xs, indexing="ij")
    g.GetPointData().SetScalars(named(blobs(x, y, z).ravel(), "blobs"))
    return g


def structured():
    xs, ys, zs = axis(N, 0.25), axis(N, -0.2), axis(N, 0.1)
    z, y, x0 = np.meshgrid(zs, ys, xs, indexing="ij")
    t = np.radians(20.0)
    x, y = np.cos(t) * x0 - np.sin(t) * y, np.sin(t) * x0 + np.cos(t) * y
    g = vtkStructuredGrid()
    g.SetDimensions(N, N, N)
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.stack([x.ravel(), y.ravel(), z.ravel()], 1).copy(), deep=1))
    g.SetPoints(pts)
    g.GetPointData().SetScalars(named(blobs(x, y, z).ravel(), "blobs"))
    return g


def cloud(count=3000):
    # No point on an image point: there VTK's kernel returns that point's value alone, while
    # the filter's (docs/gui.md) keeps averaging over the points within R.
    p = np.random.RandomState(11).uniform(-1.0, 1.0, (count, 3))
    poly = vtkPolyData()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(p.copy(), deep=1))
    poly.SetPoints(pts)
    verts = vtkCellArray()
    for i in range(count):
        verts.InsertNextCell(1, [i])
    poly.SetVerts(verts)
    poly.GetPointData().SetScalars(named(blobs(p[:, 0], p[:, 1], p[:, 2]), "blobs"))
    return poly


def hexahedra():
    """A vtkUnstructuredGrid of 10^3 voxels over [-1, 1]^3 with only a cell array."""
    img = vtkImageData()
    img.SetDimensions(11, 11, 11)
    img.SetOrigin(-1.0, -1.0, -1.0)
    img.SetSpacing(0.2, 0.2, 0.2)
    c = -0.9 + 0.2 * np.arange(10)
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    img.GetCellData().SetScalars(named(blobs(x, y, z).ravel(), "cell_blobs"))
    append = vtkAppendFilter()
    append.SetInputData(img)
    append.Update()
    return append.GetOutput()


def write(writer, data, path):
    writer.SetFileName(path)
    writer.SetInputData(data)
    if not writer.Write():
        raise SystemExit("cannot write %s" % path)


def read_back(path):
    """The file as VTK's own readers give it, whole, in this one process."""
    if path.endswith(".vtk"):
        r = vtkGenericDataObjectReader()
    elif path.endswith(".exo"):
        from vtkmodules.vtkIOIOSS import vtkIOSSReader
        r = vtkIOSSReader()
    else:
        r = vtkXMLGenericDataObjectReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutputDataObject(0)


def reference(path, out, cell_array):
    data = read_back(path)
    if cell_array:
        # raf_generate averages a cell array to the points first (as --cell-to-point does).
        to_points = vtkCellDataToPointData()
        to_points.SetInputDataObject(data)
        to_points.Update()
        data = to_points.GetOutputDataObject(0)
    if isinstance(data, vtkPolyData):
        b = data.GetBounds()
        spacing = [(b[2 * a + 1] - b[2 * a]) / (DIMS[a] - 1) for a in range(3)]
        img = vtkImageData()
        img.SetDimensions(DIMS)
        img.SetOrigin(b[0], b[2], b[4])
        img.SetSpacing(spacing)
        h = max(spacing)
        kernel = vtkGaussianKernel()
        kernel.SetKernelFootprintToRadius()
        kernel.SetRadius(2.0 * h)
        kernel.SetSharpness(2.0)
        interp = vtkPointInterpolator()
        interp.SetInputData(img)
        interp.SetSourceData(data)
        interp.SetKernel(kernel)
        interp.SetNullPointsStrategyToNullValue()
        interp.SetNullValue(0.0)
        interp.Update()
        image = interp.GetOutput()
    else:
        resample = vtkResampleToImage()
        resample.SetInputDataObject(data)
        resample.SetUseInputBounds(True)
        resample.SetSamplingDimensions(DIMS)
        resample.Update()
        image = resample.GetOutput()
    write(vtkXMLImageDataWriter(), image, out)


def main():
    folder = sys.argv[1]
    os.makedirs(folder, exist_ok=True)
    files = {}

    wavelet = vtkRTAnalyticSource()
    wavelet.SetWholeExtent(-6, 6, -6, 6, -6, 6)
    tets = vtkDataSetTriangleFilter()
    tets.SetInputConnection(wavelet.GetOutputPort())
    tets.Update()
    ug = tets.GetOutput()
    write(vtkXMLUnstructuredGridWriter(), ug, os.path.join(folder, "tets.vtu"))
    write(vtkDataSetWriter(), ug, os.path.join(folder, "tets_legacy.vtk"))
    # Two pieces, each the tetrahedra of a piece of the wavelet's extent (the writer asks the
    # pipeline for piece i of 2): a reader of the .pvtu gives each process its own pieces.
    pwriter = vtkXMLPUnstructuredGridWriter()
    pwriter.SetInputConnection(tets.GetOutputPort())
    pwriter.SetFileName(os.path.join(folder, "tets.pvtu"))
    pwriter.SetNumberOfPieces(2)
    pwriter.SetStartPiece(0)
    pwriter.SetEndPiece(1)
    if not pwriter.Write():
        raise SystemExit("cannot write tets.pvtu")
    for name in ("tets.vtu", "tets_legacy.vtk", "tets.pvtu"):
        files[name] = "RTData"
    try:
        from vtkmodules.vtkIOExodus import vtkExodusIIWriter
        from vtkmodules.vtkIOIOSS import vtkIOSSReader  # noqa: F401  (to read it back)
    except ImportError:
        pass
    else:
        exo = vtkExodusIIWriter()
        exo.SetInputData(ug)
        exo.SetFileName(os.path.join(folder, "tets.exo"))
        exo.WriteAllTimeStepsOff()
        if exo.Write():
            files["tets.exo"] = "RTData"

    write(vtkXMLUnstructuredGridWriter(), hexahedra(), os.path.join(folder, "cells.vtu"))
    files["cells.vtu"] = "cell_blobs"
    rect = rectilinear(axis(N, 0.25), axis(N, -0.2), axis(N, 0.1))
    write(vtkXMLRectilinearGridWriter(), rect, os.path.join(folder, "rect.vtr"))
    write(vtkDataSetWriter(), rect, os.path.join(folder, "rect_legacy.vtk"))
    write(vtkXMLStructuredGridWriter(), structured(), os.path.join(folder, "sgrid.vts"))
    write(vtkXMLPolyDataWriter(), cloud(), os.path.join(folder, "points.vtp"))
    blocks = vtkMultiBlockDataSet()
    half = axis(7, 0.0)
    blocks.SetBlock(0, rectilinear(half[:4] * 1.0, axis(N, -0.2), axis(N, 0.1)))
    blocks.SetBlock(1, rectilinear(half[3:] * 1.0, axis(N, -0.2), axis(N, 0.1)))
    write(vtkXMLMultiBlockDataWriter(), blocks, os.path.join(folder, "blocks.vtm"))
    for name in ("rect.vtr", "rect_legacy.vtk", "sgrid.vts", "points.vtp", "blocks.vtm"):
        files[name] = "blobs"
    # AMR: VTK's Gaussian pulse (two levels, cell data).
    from vtkmodules.vtkFiltersAMR import vtkAMRGaussianPulseSource
    from vtkmodules.vtkIOXML import vtkXMLUniformGridAMRWriter
    pulse = vtkAMRGaussianPulseSource()
    pulse.Update()
    write(vtkXMLUniformGridAMRWriter(), pulse.GetOutput(), os.path.join(folder, "pulse.vthb"))
    files["pulse.vthb"] = "Gaussian-Pulse"

    table = {}
    for name, array in files.items():
        ref = os.path.join(folder, name.replace(".", "_") + "_ref.vti")
        cells = name in ("cells.vtu", "pulse.vthb")
        reference(os.path.join(folder, name), ref, cells)
        table[name] = {"array": array, "dims": DIMS, "reference": ref, "cell_array": cells}
    with open(os.path.join(folder, "inputs.json"), "w") as fh:
        json.dump(table, fh, indent=1)


if __name__ == "__main__":
    main()
