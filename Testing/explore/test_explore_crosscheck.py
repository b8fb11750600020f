"""The project's ground-truth DVR against VTK's / ParaView's volume rendering (pvbatch, xvfb).

Runs ``Benchmarks/exploration/paraview_crosscheck.py`` at 128 x 128 on the closed-form
Marschner-Lobb signal (64^3, always) and on neghip (a real volume from ../shared/test-data: an
extra case, skipped with a message when it is not there), and bounds the differences it reports
(contract section 10 figures, 8-bit). Measured values are beside the bounds. The bounds (about
1.5-2x) catch a change of camera,
transfer function, opacity correction or sampling convention on either side, all of which
give differences of tens of levels.
"""

import json
import os

import pytest

from explore_helpers import PVBATCH, ROOT, run, volume, xvfb

SCRIPT = ROOT / "Benchmarks" / "exploration" / "paraview_crosscheck.py"

# dataset -> name -> (mean bound, max bound); measured at 128^2 in the comment. GPU: the GPU ray
# cast mapper; fixed_point: the fixed-point mapper; paraview: ParaView's volume representation
# at its defaults; gpu_fine: the GPU mapper and the project both at a quarter of the sample
# distance. Marschner-Lobb's fine rings are hard to sample, so its differences are larger.
BOUNDS = {
    "neghip": {
        "gpu": (0.30, 26),          # 0.161 / 17
        "fixed_point": (2.1, 99),   # 1.358 / 66
        "paraview": (0.25, 20),     # 0.130 / 12
        "gpu_fine": (0.15, 8),      # 0.072 / 4
    },
    "marschner_lobb": {
        "gpu": (1.0, 60),           # 0.611 / 39
        "fixed_point": (2.6, 99),   # 1.727 / 75
        "paraview": (0.9, 36),      # 0.547 / 22
        "gpu_fine": (0.6, 32),      # 0.372 / 20
    },
}


@pytest.mark.parametrize("dataset", sorted(BOUNDS))
def test_crosscheck_against_paraview(tmp_path, dataset):
    if dataset == "neghip":
        volume("neghip")  # skips the extra case when the real volume is not there
    out = tmp_path / "cc"
    run([*xvfb(), PVBATCH, SCRIPT, "--datasets", dataset, "--size", "128", "-o", out],
        timeout=600)
    doc = json.loads((out / "crosscheck.json").read_text())
    results = doc[dataset]["results"]
    for name, (mean_bound, max_bound) in BOUNDS[dataset].items():
        assert results[name]["mean_abs"] < mean_bound, (name, results[name])
        assert results[name]["max_abs"] <= max_bound, (name, results[name])
    # Finer sampling brings VTK and the project together: sampling positions were most of it.
    assert results["gpu_fine"]["mean_abs"] < results["gpu"]["mean_abs"]
    assert os.path.getsize(out / ("crosscheck_%s.png" % dataset)) > 10000
