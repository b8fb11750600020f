"""Cost and accuracy of the filter's resampling of non-image inputs (docs/gui.md), one process.

    pvbatch Testing/paraview/measure_resampling.py [N] [DIMS]

The analytic field of pv_resample_inputs.py on an N^3 grid (default 33) as a stretched
rectilinear grid, a rotated structured grid, the tetrahedra of the rectilinear grid (an
unstructured grid) and a cloud of N^3 random points, each straight into the filter with
Sampling Dimensions DIMS^3 (default N). Truth: the same field evaluated exactly at the image
points (an image-data source). Prints per input: the filter's time on it over its time on the
exact image (the same RAF settings, both measured here, so a ratio on one machine), the largest
and the RMS error of the resampled field over the field's range (image points inside the
input), and the largest difference of the RAF's transmittance to the exact image's.
"""
import builtins
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pv_resample_inputs as inputs  # noqa: E402

from paraview import servermanager as sm  # noqa: E402
from paraview import simple  # noqa: E402

from raf import pvsupport  # noqa: E402

EXACT = """
import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
out = self.GetOutput()
d = {dims}
out.SetDimensions(d, d, d)
out.SetOrigin(-10.0, -10.0, -10.0)
h = 20.0 / (d - 1)
out.SetSpacing(h, h, h)
a = np.linspace(-10.0, 10.0, d)
z, y, x = np.meshgrid(a, a, a, indexing="ij")
f = numpy_to_vtk(({field}).ravel().copy(), deep=1)
f.SetName("f")
out.GetPointData().SetScalars(f)
"""

EXACT_INFO = """
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as S
from vtkmodules.vtkCommonDataModel import vtkDataObject as D
info = self.GetOutputInformation(0)
d = {dims}
info.Set(S.WHOLE_EXTENT(), 0, d - 1, 0, d - 1, 0, d - 1)
info.Set(D.SPACING(), 20.0 / (d - 1), 20.0 / (d - 1), 20.0 / (d - 1))
info.Set(D.ORIGIN(), -10.0, -10.0, -10.0)
"""


def timed(f, repeats=3):
    best = None
    for _ in range(repeats):
        f.MarkModified(f)
        t0 = time.perf_counter()
        r = pvsupport.fetch_result(f)
        dt = time.perf_counter() - t0
        best = dt if best is None or dt < best else best  # (the session shadows min)
    return best, r


def main():
    import pv_resample_inputs as inputs  # here: the session replaces some of the module's globals
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 33
    dims = int(sys.argv[2]) if len(sys.argv) > 2 else n
    pvsupport.load_plugin({})
    lo, hi = inputs.DEFAULT_RANGE
    nodes = [[lo, 0.0], [lo + 0.3 * (hi - lo), 0.05], [hi, 0.6]]
    settings = pvsupport.FilterSettings(array="f", bins=16, size=(128, 128), azimuth=30.0,
                                        elevation=20.0, scalar_range=(lo, hi), opacity_nodes=nodes)
    exact = simple.ProgrammableSource(OutputDataSetType="vtkImageData")
    exact.Script = EXACT.format(dims=dims, field=inputs.FIELD)
    exact.ScriptRequestInformation = EXACT_INFO.format(dims=dims)
    truth_field = sm.Fetch(exact).GetPointData().GetArray("f")
    from vtkmodules.util.numpy_support import vtk_to_numpy
    truth = vtk_to_numpy(truth_field).astype(np.float64)
    f0 = pvsupport.new_filter(exact)
    pvsupport.configure(f0, settings)
    t_exact, r0 = timed(f0)
    print("exact image %d^3: %.3f s per RAF (128^2, 16 bins)" % (dims, t_exact))
    cloud = simple.ProgrammableSource(OutputDataSetType="vtkPolyData")
    cloud.Script = inputs.CLOUD.format(count=n ** 3, field=inputs.FIELD)
    rect = inputs.grid_source("rectilinear", n=n)
    kinds = [("rectilinear", rect), ("structured", inputs.grid_source("structured", n=n)),
             ("unstructured", simple.Tetrahedralize(Input=rect)), ("points", cloud)]
    print("%-13s %9s %11s %11s %11s" % ("input", "time/img", "max err", "rms err", "max dT"))
    for name, src in kinds:
        f = pvsupport.new_filter(src)
        pvsupport.configure(f, settings)
        f.SamplingDimensions = [dims, dims, dims]
        t, r = timed(f)
        # The resampled field itself, as the filter makes it (Resample To Image for cells, the
        # kernel of pv_resample_inputs' reference for the cloud).
        e_max = e_rms = float("nan")
        if name != "points":
            img = sm.Fetch(simple.ResampleToImage(Input=src, SamplingDimensions=[dims] * 3,
                                                  UseInputBounds=1))
            mask = vtk_to_numpy(img.GetPointData().GetArray("vtkValidPointMask")).astype(bool)
            got = vtk_to_numpy(img.GetPointData().GetArray("f")).astype(np.float64)
            (x0, y0, z0), (hx, hy, hz) = img.GetOrigin(), img.GetSpacing()
            z, y, x = np.meshgrid(z0 + hz * np.arange(dims), y0 + hy * np.arange(dims),
                                  x0 + hx * np.arange(dims), indexing="ij")
            want = eval(inputs.FIELD, {"np": np}, {"x": x, "y": y, "z": z}).ravel()  # noqa: S307
            err = np.abs(got - want)[mask] / (truth.max() - truth.min())
            e_max, e_rms = float(err.max()), float(np.sqrt((err ** 2).mean()))
        d = float("nan")
        if name != "structured":  # the rotated grid's box is not the exact image's
            # Transmittance: what the resampling changes in the image as a whole (single bins
            # move by more, as samples near a bin edge change bins).
            d = builtins.max(float(np.abs(r["transmittance"] - r0["transmittance"]).max()), 0.0)
        print("%-13s %9.2f %11.2e %11.2e %11.2e" % (name, t / t_exact, e_max, e_rms, d),
              flush=True)


if __name__ == "__main__":
    main()
