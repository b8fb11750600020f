"""Helpers of the web viewer's tests: the server, the browser scenarios, the comparisons."""

import json
import os
import shutil
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PYTHON_DIR = ROOT / "Python"
sys.path.insert(0, str(PYTHON_DIR))

import raf  # noqa: E402

WEB_ROOT = Path(os.environ.get("RAF_WEB_ROOT") or ROOT / "Web" / "dist")
NODE = os.environ.get("RAF_NODE") or shutil.which("node") or "node"
RUNNER = HERE / "run_viewer.mjs"


def output_dir(default):
    """Where screenshots and read-back images go: RAF_WEB_OUTPUT (CTest) or ``default``."""
    out = Path(os.environ.get("RAF_WEB_OUTPUT") or default)
    out.mkdir(parents=True, exist_ok=True)
    return out


@contextmanager
def serve(store, web_root=WEB_ROOT):
    """Run ``python -m raf serve STORE --port 0``; yield the address it prints."""
    env = dict(os.environ, PYTHONPATH=str(PYTHON_DIR))
    proc = subprocess.Popen([sys.executable, "-m", "raf", "serve", str(store), "--port", "0",
                             "--web-root", str(web_root)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline()
        if "http://" not in line:
            proc.kill()
            raise RuntimeError("raf serve printed %r; stderr: %s" % (line, proc.stderr.read()))
        url = line[line.index("http://"):].split()[0]
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def run_scenario(url, steps, out, viewport=(1280, 900), timeout=600, **extra):
    """Run the browser along ``steps``; return the report (raises if the browser step failed)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    doc = dict(url=url, viewport=list(viewport), output=str(out), steps=steps, **extra)
    path = out / "scenario.json"
    path.write_text(json.dumps(doc, indent=1))
    proc = subprocess.run([NODE, str(RUNNER), str(path)], capture_output=True, text=True,
                          timeout=timeout)
    try:
        report = json.loads(proc.stdout)
    except ValueError:
        raise AssertionError("the browser driver failed (exit %d):\n%s\n%s"
                             % (proc.returncode, proc.stdout[-3000:], proc.stderr[-3000:]))
    if report.get("error"):
        raise AssertionError("browser scenario failed: %s\nreport: %s"
                             % (report["error"], json.dumps(report)[:3000]))
    return report


def read_rgba(out, name, width, height):
    """A read-back image as (H, W, 3) uint8."""
    a = np.fromfile(Path(out) / ("%s.rgba" % name), dtype=np.uint8)
    assert a.size == width * height * 4, (a.size, width, height)
    return a.reshape(height, width, 4)[..., :3]


def reference(entry, colors, background, factors=None, method="auto"):
    """raf.reconstruct on the same settings, as 8-bit RGB."""
    img = raf.reconstruct(entry, colors, background=background, opacity_scale=factors,
                          method=method)
    return raf.to_uint8(img)


def max_diff(a, b):
    return int(np.abs(a.astype(int) - b.astype(int)).max())


def hex_color(rgb):
    return "#" + "".join("%02x" % int(round(c * 255)) for c in rgb)


# The viewer's factor scale in the histogram editor (Web/src/tfEditor.ts): y = s / (1 + s).
def y_of_factor(s):
    return s / (1.0 + s)


def factor_of_y(y):
    t = min(0.95, max(0.0, y))
    return t / (1.0 - t)


def editable_points(name, count=7):
    """Web/src/tf.ts editablePoints: ``count`` evenly spaced samples of a named map."""
    pts = np.asarray(raf.colormap(name))
    xs = np.linspace(0.0, 1.0, count)
    xs = np.array([i / (count - 1) for i in range(count)])
    return [[x] + [float(np.interp(x, pts[:, 0], pts[:, c])) for c in (1, 2, 3)] for x in xs]


def colors_of_points(points, bins, rng):
    """Bin colours of (x, r, g, b) points on [0, 1] rescaled to ``rng`` (raf.sample_colors)."""
    s0, s1 = rng
    pts = sorted(points, key=lambda p: p[0])
    scaled = [(s0 + x * (s1 - s0), r, g, b) for x, r, g, b in pts]
    return raf.color_function(scaled)(raf.bin_centers(bins, rng))
