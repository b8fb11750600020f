"""Abort under MPI (issue 11, item 4): one of 2 processes aborts at 30 % of its rays, as
ParaView's Abort button does on a parallel server. Every process ends with an empty output and
no error, nothing hangs (the run finishes well within its time limit), and the next run
computes the whole image."""
import os
import re
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")


@pytest.mark.parametrize("aborting", [0, 1])
def test_abort_on_one_rank_leaves_every_rank_empty(aborting):
    cmd = [MPIEXEC, "-np", "2", "--oversubscribe", PVBATCH, "--sym",
           os.path.join(HERE, "pv_abort_mpi.py"), str(aborting)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    text = p.stdout + p.stderr
    assert p.returncode == 0, text[-3000:]
    assert "Traceback" not in text and "ERROR" not in text, text[-3000:]
    runs = {int(r): (int(n), int(a), int(e))
            for r, n, a, e in re.findall(r"RANK (\d) points (\d+) arrays (\d+) errors (\d+)", text)}
    assert runs == {0: (0, 0, 0), 1: (0, 0, 0)}, text[-3000:]
    late = re.findall(r"RANK %d progress after abort (\d+)" % aborting, text)
    assert late == ["0"], "the aborting process went on with its rays: %s" % text[-2000:]
    assert re.search(r"RANK 0 rerun 256 256 9", text), text[-3000:]
