"""pvbatch driver for test_decompositions.py: one ParaView pipeline into the RayAttenuation
filter, on however many processes mpiexec gives, the composited attenuation saved on rank 0.

    pvbatch pv_pipelines.py KIND OUT.npy

KIND: wavelet (image pieces), resample (Wavelet -> Tetrahedralize -> ResampleToImage -> filter,
the path that crashed), unstructured (the tetrahedra straight into the filter, which resamples
them itself), ghosts (image pieces with ghost layers marked in vtkGhostType), group (two halves
of the image, side by side, grouped into a multiblock: several image blocks per process).
"""
import sys

import numpy as np
from paraview import servermanager as sm
from paraview import simple

from raf import pvsupport

kind, out = sys.argv[1], sys.argv[2]
pvsupport.load_plugin()
whole = [-10, 10, -10, 10, -10, 10]
wavelet = simple.Wavelet(WholeExtent=whole)
if kind == "wavelet":
    source = wavelet
elif kind == "resample":
    source = simple.ResampleToImage(Input=simple.Tetrahedralize(Input=wavelet),
                                    SamplingDimensions=[21, 21, 21])
elif kind == "unstructured":
    source = simple.Tetrahedralize(Input=wavelet)
elif kind == "ghosts":
    source = simple.GhostCellsGenerator(Input=wavelet)
    source.BuildIfRequired = 0
    source.MinimumNumberOfGhosts = 2
elif kind == "group":
    left = simple.ExtractSubset(Input=wavelet, VOI=[-10, 0, -10, 10, -10, 10])
    right = simple.ExtractSubset(Input=wavelet, VOI=[0, 10, -10, 10, -10, 10])
    source = simple.GroupDatasets(Input=[left, right])
else:
    raise SystemExit("unknown kind %r" % kind)
f = pvsupport.new_filter(source)
pvsupport.configure(f, pvsupport.FilterSettings(array="RTData", bins=8, size=(48, 40),
                                                azimuth=30, elevation=20))
if kind == "unstructured":
    f.SamplingDimensions = [21, 21, 21]  # the same image ResampleToImage makes above
result = pvsupport.fetch_result(f)
if sm.vtkProcessModule.GetProcessModule().GetPartitionId() == 0:
    np.save(out, np.concatenate([result["attenuation"], result["transmittance"][..., None]], axis=2))
