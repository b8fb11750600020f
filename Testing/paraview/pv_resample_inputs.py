"""pvbatch driver for test_resample_inputs.py: a non-image dataset straight into the RayAttenuation
filter, which resamples it to image data itself, on however many processes mpiexec gives.

    mpiexec -np N pvbatch --sym pv_resample_inputs.py KIND OUT.npy [REFERENCE.vti]

KIND: rectilinear (a stretched vtkRectilinearGrid), structured (a rotated, stretched
vtkStructuredGrid), points (a vtkPolyData point cloud), amr (ParaView's AMR Gaussian pulse, a
vtkOverlappingAMR with cell data), multiblock (two rectilinear halves in a vtkMultiBlockDataSet).
The grids and the cloud are programmable sources that make only the piece each process is asked
for (sub-extents for the grids, a share of the points for the cloud), so every process holds a
different part, as under a simulation. Rank 0 saves the composited attenuation and transmittance
to OUT.npy. With REFERENCE.vti (one process only) it also writes the same field resampled
without the filter: ParaView's own Resample To Image for the grids and the AMR, an independent
numpy evaluation of the documented Gaussian kernel for the cloud; raf_generate turns that image
into the offline store the test compares with.
"""
import json
import sys

import numpy as np
from paraview import servermanager as sm
from paraview import simple

from raf import pvsupport

N = 17                      # grid points per axis
DIMS = [19, 19, 19]         # the sampling dimensions given to the filter (and the reference)
CLOUD_POINTS = 5000
SETTINGS = dict(array="f", bins=8, size=(48, 40), azimuth=30.0, elevation=20.0)
#: Per kind: the bin range and the opacity nodes in data units (raf_generate --tf-range preset).
RANGES = {"amr": (0.0, 1.0)}
#: The AMR pulse spans a few units only: a shorter opacity unit distance makes it as opaque.
UNIT_DISTANCES = {"amr": 0.05}
DEFAULT_RANGE = (-40.0, 140.0)

# The analytic field, evaluated by the sources (and by the reference of the cloud).
FIELD = ("100.0 * np.exp(-((x - 1.5) ** 2 + y ** 2 + (z + 1.0) ** 2) / 30.0)"
         " + 25.0 * np.sin(0.45 * x) * np.cos(0.35 * y) + 2.0 * z")

GRID_INFO = """
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm, vtkStreamingDemandDrivenPipeline as S
info = self.GetOutputInformation(0)
info.Set(S.WHOLE_EXTENT(), 0, {n1}, 0, {n1}, 0, {n1})
info.Set(vtkAlgorithm.CAN_PRODUCE_SUB_EXTENT(), 1)
"""

GRID = """
import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as S
from vtkmodules.vtkCommonCore import vtkPoints
e = self.GetOutputInformation(0).Get(S.UPDATE_EXTENT())
out = self.GetOutput()
out.SetExtent(e)
lo, hi = {lo}, {hi}
def axis(i0, i1, stretch):
    u = np.arange(i0, i1 + 1) / {n1}.0
    return lo + (hi - lo) * (u + stretch * np.sin(np.pi * u) / np.pi)
xs, ys, zs = axis(e[0], e[1], 0.25), axis(e[2], e[3], -0.2), axis(e[4], e[5], 0.1)
kind = "{kind}"
if kind == "rectilinear":
    for setter, c in ((out.SetXCoordinates, xs), (out.SetYCoordinates, ys), (out.SetZCoordinates, zs)):
        setter(numpy_to_vtk(c.copy(), deep=1))
    z, y, x = np.meshgrid(zs, ys, xs, indexing="ij")
else:
    z, y, x0 = np.meshgrid(zs, ys, xs, indexing="ij")
    t = np.radians(20.0)
    x, y = np.cos(t) * x0 - np.sin(t) * y, np.sin(t) * x0 + np.cos(t) * y
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.stack([x.ravel(), y.ravel(), z.ravel()], 1).copy(), deep=1))
    out.SetPoints(pts)
f = numpy_to_vtk(({field}).ravel().copy(), deep=1)
f.SetName("f")
out.GetPointData().SetScalars(f)
"""

CLOUD = """
import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as S
from vtkmodules.vtkCommonCore import vtkPoints
info = self.GetOutputInformation(0)
piece = info.Get(S.UPDATE_PIECE_NUMBER()) if info.Has(S.UPDATE_PIECE_NUMBER()) else 0
pieces = info.Get(S.UPDATE_NUMBER_OF_PIECES()) if info.Has(S.UPDATE_NUMBER_OF_PIECES()) else 1
p = np.random.RandomState(7).uniform(-10.0, 10.0, ({count}, 3))
p[:8] = [[a, b, c] for a in (-10, 10) for b in (-10, 10) for c in (-10, 10)]
p = p[{count} * piece // pieces:{count} * (piece + 1) // pieces]
x, y, z = p[:, 0], p[:, 1], p[:, 2]
out = self.GetOutput()
pts = vtkPoints()
pts.SetData(numpy_to_vtk(p.copy(), deep=1))
out.SetPoints(pts)
f = numpy_to_vtk(({field}).copy(), deep=1)
f.SetName("f")
out.GetPointData().SetScalars(f)
"""


def grid_source(kind, lo=-10.0, hi=10.0, n=N):
    src = simple.ProgrammableSource(
        OutputDataSetType="vtkRectilinearGrid" if kind == "rectilinear" else "vtkStructuredGrid")
    src.ScriptRequestInformation = GRID_INFO.format(n1=n - 1)
    src.Script = GRID.format(n1=n - 1, lo=lo, hi=hi, kind=kind, field=FIELD)
    return src


def main():
    """Everything in a function: the session's modules import names into the script's globals."""
    KIND, OUT = sys.argv[1], sys.argv[2]
    REFERENCE = sys.argv[3] if len(sys.argv) > 3 else None
    pvsupport.load_plugin({})
    array_name = "f"
    if KIND in ("rectilinear", "structured"):
        source = grid_source(KIND)
    elif KIND == "multiblock":
        source = simple.GroupDatasets(Input=[grid_source("rectilinear", -10.0, 0.0),
                                             grid_source("rectilinear", 0.0, 10.0)])
    elif KIND == "points":
        source = simple.ProgrammableSource(OutputDataSetType="vtkPolyData")
        source.Script = CLOUD.format(count=CLOUD_POINTS, field=FIELD)
    elif KIND == "amr":
        source = simple.AMRGaussianPulseSource()
        array_name = "Gaussian-Pulse"
    else:
        raise SystemExit("unknown kind %r" % KIND)

    lo, hi = RANGES.get(KIND, DEFAULT_RANGE)
    nodes = [[lo, 0.0], [lo + 0.3 * (hi - lo), 0.05], [hi, 0.6]]
    unit = UNIT_DISTANCES.get(KIND, 1.0)
    settings = pvsupport.FilterSettings(**{**SETTINGS, "array": array_name}, scalar_range=(lo, hi),
                                        opacity_nodes=nodes, unit_distance=unit)
    f = pvsupport.new_filter(source)
    pvsupport.configure(f, settings)
    f.SamplingDimensions = DIMS
    result = pvsupport.fetch_result(f)
    rank = sm.vtkProcessModule.GetProcessModule().GetPartitionId()
    if rank == 0:
        np.save(OUT, np.concatenate([result["attenuation"], result["transmittance"][..., None]], axis=2))
        with open(OUT + ".json", "w") as fh:
            json.dump({"array": array_name, "range": [lo, hi], "opacity": nodes, "dims": DIMS,
                       "unit_distance": unit,
                       "settings": SETTINGS}, fh)

    if REFERENCE and rank == 0:
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonDataModel import vtkImageData
        from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
        if KIND == "points":
            # The documented kernel, evaluated independently (brute force over all points).
            p = np.random.RandomState(7).uniform(-10.0, 10.0, (CLOUD_POINTS, 3))
            p[:8] = [[a, b, c] for a in (-10, 10) for b in (-10, 10) for c in (-10, 10)]
            x, y, z = p[:, 0], p[:, 1], p[:, 2]
            values = eval(FIELD, {"np": np}, {"x": x, "y": y, "z": z})  # noqa: S307 - our expression
            axes = [np.linspace(-10.0, 10.0, d) for d in DIMS]
            h = float(np.max([20.0 / (d - 1) for d in DIMS]))
            gz, gy, gx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
            grid = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], 1)
            num = np.zeros(len(grid))
            den = np.zeros(len(grid))
            for start in range(0, len(p), 500):
                d2 = ((grid[:, None, :] - p[None, start:start + 500, :]) ** 2).sum(-1)
                w = np.where(d2 <= (2 * h) ** 2, np.exp(-d2 / h ** 2), 0.0)
                num += w @ values[start:start + 500]
                den += w.sum(1)
            field = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
            image = vtkImageData()
            image.SetDimensions(DIMS)
            image.SetOrigin(-10.0, -10.0, -10.0)
            image.SetSpacing(*[20.0 / (d - 1) for d in DIMS])
            a = numpy_to_vtk(field, deep=1)
            a.SetName("f")
            image.GetPointData().SetScalars(a)
        else:
            resampled = simple.ResampleToImage(Input=source, SamplingDimensions=DIMS,
                                               UseInputBounds=1)
            image = sm.Fetch(resampled)
        writer = vtkXMLImageDataWriter()
        writer.SetFileName(REFERENCE)
        writer.SetInputData(image)
        writer.Write()


if __name__ == "__main__":
    main()
