"""Shared by the exploration tests: paths, and running pvbatch / pvpython / ``python -m raf``.

Every program runs as a user would start it, as a subprocess: ``pvbatch raf_generate.py`` for
stores with ground truth, ``python -m raf error`` for the figures, ``xvfb-run -a pvpython
raf_recolor.py`` for the ParaView side.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))
sys.path.insert(0, str(ROOT / "Testing"))
from volumes import volume  # noqa: E402,F401  (analytic volumes, and the real ones or a skip)

#: Pairs of volumes the exploration tests run on: the analytic pair always, the real pair
#: (nucleon 41^3, neghip 64^3 from ../shared/test-data) as extra cases when it is there.
VOLUME_SETS = {"analytic": ("blobs41", "marschner_lobb64"), "real": ("nucleon", "neghip")}
GENERATE = ROOT / "Python" / "raf_generate.py"
RECOLOR = ROOT / "Python" / "raf_recolor.py"
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
PVPYTHON = os.environ.get("RAF_PVPYTHON", "pvpython")
PYTHON = os.environ.get("RAF_PYTHON", sys.executable)
XVFB_RUN = os.environ.get("RAF_XVFB_RUN", "xvfb-run")
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"))

#: Colours and opacity of the tests (every test volume's values are 0..255).
TF = [{"Name": "explore test", "ColorSpace": "RGB",
       "RGBPoints": [0, 0.0, 0.0, 1.0, 128, 0.0, 1.0, 0.0, 255, 1.0, 0.0, 0.0],
       "Points": [0, 0.0, 0.5, 0.0, 60, 0.05, 0.5, 0.0, 255, 0.6, 0.5, 0.0]}]
#: Another opacity function for the same colours (ground truth with a new opacity TF).
TF_NEW_OPACITY = [dict(TF[0], Points=[0, 0.0, 0.5, 0.0, 60, 0.15, 0.5, 0.0, 160, 0.05, 0.5, 0.0,
                                      255, 0.9, 0.5, 0.0])]


def xvfb():
    """``xvfb-run -a -n N`` with a random first display number: two ``xvfb-run -a`` started at
    the same moment (parallel CTest jobs) both try display 99 and one fails with "bad X server
    connection"; starting the search at a random number avoids the race."""
    import random
    return [XVFB_RUN, "-a", "-n", str(random.randint(200, 30000))]


#: What a program started by xvfb-run prints when the X server it was given is not there: the
#: server, not the program, failed (seen intermittently with parallel CTest jobs).
_NO_X_SERVER = "bad X server connection"


def run(cmd, check=True, timeout=600):
    cmd = [str(c) for c in cmd]
    p = subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=timeout)
    for _ in range(2):  # a new X server on another display, only when the server failed
        if p.returncode == 0 or cmd[:3] != [XVFB_RUN, "-a", "-n"] or _NO_X_SERVER not in p.stderr:
            break
        cmd = xvfb() + cmd[4:]
        p = subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=timeout)
    if check and p.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (cmd, p.returncode, p.stdout, p.stderr))
    return p


def write_json(path, doc):
    Path(path).write_text(json.dumps(doc))
    return path


def generate(volume, out, *args):
    """``pvbatch raf_generate.py VOLUME ... -o OUT``; returns OUT."""
    path, raw = volume
    if "--encoding" not in map(str, args):  # the truths are exact: float32, not the default
        args = (*args, "--encoding", "float32")
    run([PVBATCH, GENERATE, path, *raw, *args, "-o", out])
    return out


def raf_cli(*args, check=False):
    return run([PYTHON, "-m", "raf", *args], check=check)
