"""The web viewer interpolates colour spaces as the Python package does (issue 11, item 2).

Web/src/colorspace.ts is bundled with the viewer's own esbuild and run in Node on the presets
of Python/presets and one ParaView-style preset per colour space; its colours must equal
raf.tf's (which Testing/paraview/test_colorspace.py holds to vtkColorTransferFunction) to
rounding. Runs in /usr/bin/python3; needs Web/node_modules (the web.build fixture installs it).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))
import raf  # noqa: E402

WEB = ROOT / "Web"
ESBUILD = WEB / "node_modules" / ".bin" / "esbuild"
NODE = os.environ.get("RAF_NODE", "node")

CASES = [
    ("RGB", [0.0, 0.1, 0.2, 0.9, 0.4, 0.9, 0.9, 0.2, 1.0, 0.8, 0.1, 0.1]),
    ("HSV", [0.0, 0.0, 0.0, 1.0, 0.5, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0]),
    ("Lab", [0.0, 0.23, 0.299, 0.754, 1.0, 0.706, 0.016, 0.15]),
    ("Diverging", [0.0, 0.23, 0.299, 0.754, 0.5, 0.865, 0.865, 0.865, 1.0, 0.706, 0.016, 0.15]),
]


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    if not ESBUILD.exists():
        pytest.skip("Web/node_modules is missing (run npm ci in Web, or the web.build test)")
    out = tmp_path_factory.mktemp("web") / "colorspace.mjs"
    subprocess.run([str(ESBUILD), str(WEB / "src" / "colorspace.ts"), "--bundle",
                    "--format=esm", "--outfile=%s" % out], check=True, capture_output=True)
    return out


def run_node(bundle, cases, values):
    script = ("import * as cs from %s;\n"
              "const cases = %s; const values = %s;\n"
              "const out = cases.map(([space, flat, wrap]) => { const pts = [];"
              " for (let i = 0; i < flat.length; i += 4) pts.push(flat.slice(i, i + 4));"
              " return values.map((v) => cs.evaluate(pts, v, cs.checkSpace(space), wrap)); });\n"
              "console.log(JSON.stringify(out));\n"
              % (json.dumps(str(bundle)), json.dumps(cases), json.dumps(list(values))))
    p = subprocess.run([NODE, "--input-type=module", "-e", script], capture_output=True,
                       text=True, timeout=120, check=True)
    return np.array(json.loads(p.stdout))


def test_web_colour_spaces_equal_the_python_package(bundle):
    cases = [[space, flat, wrap] for space, flat in CASES for wrap in (False, True)]
    for path in sorted((ROOT / "Python" / "presets").glob("*.json")):
        t = raf.load_transfer_function(path)
        if t.rgb_points:
            cases.append([t.color_space, [v for p in t.rgb_points for v in p], t.hsv_wrap])
    values = np.linspace(-0.1, 1.1, 241)
    got = run_node(bundle, cases, values)
    for (space, flat, wrap), colours in zip(cases, got):
        t = raf.TransferFunction(name="c", color_space=space, hsv_wrap=wrap,
                                 rgb_points=[tuple(flat[i:i + 4]) for i in range(0, len(flat), 4)])
        assert np.abs(colours - t.color(values)).max() < 1e-9, (space, wrap)
