"""The RAF store writer proxy under MPI (run by mpiexec -np N pvbatch this.py OUTDIR).

The script runs on process 0 (pvbatch's other processes serve the pipeline). Every process holds
some rows of the RayAttenuation image; the writer gathers them to process 0, which writes the
store. The store must hold the image raf.pvsupport.fetch_result gathers in the same run (within
png16's bound), and a failure on process 0 (the store already exists) must fail the write on every
process (the others report "process 0 could not write the store") instead of leaving them
waiting. Exits non-zero on any mismatch.
"""

import sys
from pathlib import Path

import numpy as np

from paraview import servermanager as sm
from paraview import simple
from paraview.modules.vtkRemotingCore import vtkProcessModule

import raf
import raf.depthlayers
from raf import pvsupport

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
out = Path(sys.argv[1]) / "mpi.raf"
pm = vtkProcessModule.GetProcessModule()
procs = pm.GetNumberOfLocalPartitions()
assert procs >= 2, "run me under mpiexec -np 2 or more"

wavelet = simple.Wavelet(WholeExtent=[-8, 8, -8, 8, -8, 8])
f = RayAttenuationFunction(Input=wavelet, Scalars=["POINTS", "RTData"],  # noqa: F821
                           NumberOfBins=4, ImageSize=[16, 12], ComputeDepthMoment=1)
result = pvsupport.fetch_result(f)
writer = sm.writers.RAFStoreWriter(Input=f, FileName=str(out), Encoding=1, TimeStep=0)
writer.UpdatePipeline()
e = raf.open(out).entry(0, 0)
assert e.encoding == "png16" and e.channels == ("depth_moment",), e
bound = (result["attenuation"].max(axis=(0, 1)) - result["attenuation"].min(axis=(0, 1)))
err = np.abs(e.attenuation - result["attenuation"]).max(axis=(0, 1))
assert np.all(err <= bound / 65535 / 2 + 1e-7), (err, bound)
assert e.meta["range"] == list(result["meta"]["range"])

# The store exists now: without Overwrite process 0 refuses (and tells the others).
errors = pvsupport.VtkErrors(writer)
writer.UpdatePipeline()
try:
    errors.check("RAFStoreWriter")
    raise SystemExit("the second write should fail")
except raf.RafError as exc:
    assert "already exists" in str(exc), exc

# Depth layers: every process's rows of each layer gathered too (float32: exactly the layers
# fetch_result gathers), composing to the RAF the entry holds.
f.DepthLayers = 3
layered = pvsupport.fetch_result(f)
assert len(layered["layers"]) == 3
out3 = Path(sys.argv[1]) / "mpi-layers.raf"
writer3 = sm.writers.RAFStoreWriter(Input=f, FileName=str(out3), Encoding=0, TimeStep=0,
                                    Overwrite=1)
writer3.UpdatePipeline()
e3 = raf.open(out3).entry(0, 0)
assert e3.depth_layers == 3 and e3.layer_boundaries == list(layered["meta"]["layer_boundaries"])
for l, layer in enumerate(e3.layers):
    for name in ("attenuation", "transmittance", "depth_moment"):
        assert np.array_equal(getattr(layer, name), layered["layers"][l][name]), (l, name)
composed = raf.depthlayers.compose(e3.layers)
assert np.abs(composed["attenuation"] - e3.attenuation).max() <= 1e-6
print("store written by %d processes: ok" % procs)
