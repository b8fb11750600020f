"""Progress and abort of the RayAttenuation filter (issue 11, item 4) in pvpython.

ParaView's progress bar and Abort button work through vtkAlgorithm's ProgressEvent and
AbortExecute: the filter must report progress many times during its ray loop and, when asked
to abort, stop and leave an empty output (never a half-written image) without an error.
"""

import numpy as np

from paraview import simple

from raf import pvsupport

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
NS = globals()


def new_filter(size=256):
    src = simple.Wavelet(WholeExtent=[-12, 12, -12, 12, -12, 12])
    return NS["RayAttenuationFunction"](Input=src, Scalars=["POINTS", "RTData"], NumberOfBins=8,
                                         ImageSize=[size, size], NumberOfThreads=2)


def test_progress_is_reported_often_during_the_ray_loop():
    f = new_filter()
    algo = f.GetClientSideObject()
    seen = []
    algo.AddObserver("ProgressEvent", lambda o, e: seen.append(o.GetProgress()))
    f.UpdatePipeline()
    inside = sorted({p for p in seen if 0.0 < p < 1.0})
    assert len(inside) >= 5, seen
    assert seen == sorted(seen), "progress goes backwards"
    assert max(np.diff([0.0] + inside + [1.0])) <= 0.06, "a gap of more than 5 % without news"
    assert seen[-1] == 1.0


def test_abort_at_30_percent_leaves_no_output_and_no_error():
    f = new_filter()
    algo = f.GetClientSideObject()
    seen, errors = [], []

    def abort(o, e):
        seen.append(o.GetProgress())
        if o.GetProgress() >= 0.3:
            o.SetAbortExecute(1)

    algo.AddObserver("ProgressEvent", abort)
    algo.AddObserver("ErrorEvent", lambda o, e: errors.append(e))
    f.UpdatePipeline()
    out = algo.GetOutputDataObject(0)
    assert out.GetNumberOfPoints() == 0 and out.GetPointData().GetNumberOfArrays() == 0
    assert errors == []
    assert max(p for p in seen if p < 1.0) < 0.5, "the ray loop went on after the abort"

    # The next run (after a change) computes the whole image again.
    algo.RemoveAllObservers()
    f.NumberOfBins = 9
    r = pvsupport.fetch_result(f)
    assert r["attenuation"].shape == (256, 256, 9)
