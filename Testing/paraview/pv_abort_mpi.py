"""pvbatch driver for test_abort_mpi.py: the RayAttenuation filter on every process, aborted by
one process only (ABORTING, at 30 % of its rays), as ParaView's Abort button does on a server.

    mpiexec -np N pvbatch --sym pv_abort_mpi.py ABORTING

Every process prints one line "RANK r points P arrays A errors E" after the aborted run and
"RANK r rerun W H N" after a second, unaborted run: the aborted run must leave every process
with an empty output and no error (no hang, no exception), the rerun the whole image.
"""
import sys

from paraview import servermanager as sm
from paraview import simple

from raf import pvsupport

aborting = int(sys.argv[1])
pvsupport.load_plugin({})  # its names into a dict of their own, not over this module's
rank = sm.vtkProcessModule.GetProcessModule().GetPartitionId()
src = simple.Wavelet(WholeExtent=[-12, 12, -12, 12, -12, 12])
f = pvsupport.new_filter(src)
pvsupport.configure(f, pvsupport.FilterSettings(array="RTData", bins=8, size=(256, 256)))
algo = f.GetClientSideObject()
errors = []
seen = []


def abort(o, e):
    seen.append(o.GetProgress())
    if o.GetProgress() >= 0.3:
        o.SetAbortExecute(1)


if rank == aborting:
    tag = algo.AddObserver("ProgressEvent", abort)
algo.AddObserver("ErrorEvent", lambda o, e: errors.append(e))
f.UpdatePipeline()
out = algo.GetOutputDataObject(0)
print("RANK %d points %d arrays %d errors %d" % (rank, out.GetNumberOfPoints(),
                                                 out.GetPointData().GetNumberOfArrays(),
                                                 len(errors)), flush=True)
if rank == aborting:
    algo.RemoveObserver(tag)
    late = [p for p in seen if 0.5 <= p < 1.0]
    print("RANK %d progress after abort %d" % (rank, len(late)), flush=True)
f.NumberOfBins = 9
r = pvsupport.fetch_result(f)
if rank == 0:
    h, w, n = r["attenuation"].shape
    print("RANK %d rerun %d %d %d" % (rank, w, h, n), flush=True)
