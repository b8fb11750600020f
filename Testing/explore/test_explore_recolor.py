"""``pvpython raf_recolor.py``: ParaView's colour-map presets on a RAF store, and the render view.

The bin colours must be exactly what ParaView's transfer function object gives at the bin
centres (checked against a ``vtkDiscretizableColorTransferFunction`` built here from the same
preset), the image must be :func:`raf.reconstruct` with those colours, and ``--show`` must put
that image on screen: the screenshot of the render view (under ``xvfb-run``) equals the PNG up
to a bound measured here (mean 0.2, max 16 on a few edge pixels of the texture).
"""

import json
import re

import numpy as np
import pytest

import raf
from explore_helpers import PVPYTHON, RECOLOR, TF, generate, run, volume, write_json, xvfb


@pytest.fixture(scope="module", params=["blobs41", "nucleon"])
def store(request, tmp_path_factory):
    """A store of the analytic blobs (always) or of the real nucleon volume (an extra case,
    skipped when ../shared/test-data is not there)."""
    source = volume(request.param)
    d = tmp_path_factory.mktemp("recolor")
    tf = write_json(d / "tf.json", TF)
    return generate(source, d / "n.raf", "--bins", "16", "--size", "96", "80", "--azimuth", "30",
                    "--opacity", tf, "--channels", "depth,tau")


def recolor(*args, check=True):
    return run([*xvfb(), PVPYTHON, RECOLOR, *args], check=check)


COLORS_SCRIPT = """
import json, sys
from paraview import simple
lut = simple.GetColorTransferFunction("check")
lut.ApplyPreset(sys.argv[1], True)
lut.RescaleTransferFunction(float(sys.argv[2]), float(sys.argv[3]))
ctf = lut.GetClientSideObject()
n = int(sys.argv[4])
s0, s1 = float(sys.argv[2]), float(sys.argv[3])
out = []
for k in range(n):
    c = [0.0, 0.0, 0.0]
    ctf.GetColor(s0 + (k + 0.5) * (s1 - s0) / n, c)
    out.append(c)
print(json.dumps(out))
"""


def test_preset_colours_are_paravews_and_image_is_the_reconstruction(store, tmp_path):
    out = tmp_path / "cw.png"
    p = recolor(store, "--preset", "Cool to Warm", "-o", out)
    assert "wrote" in p.stdout
    e = raf.open(store).single()
    script = tmp_path / "colors.py"
    script.write_text(COLORS_SCRIPT)
    q = run([PVPYTHON, script, "Cool to Warm", *e.range, e.bins])
    colors = np.array(json.loads(q.stdout.strip().splitlines()[-1]))
    want = raf.to_uint8(raf.reconstruct(e, colors))
    np.testing.assert_array_equal(raf.read_png(out), want)
    # ParaView's Cool to Warm is diverging (Msh) interpolation; the plain-Python map is RGB
    # through 33 points: close, not identical.
    py = raf.to_uint8(raf.reconstruct(e, "Cool to Warm"))
    assert np.abs(py.astype(int) - want.astype(int)).max() <= 3


def test_opacity_modulation_and_render_view(store, tmp_path):
    out, shot = tmp_path / "m.png", tmp_path / "view.png"
    recolor(store, "--preset", "Viridis (matplotlib)", "--opacity-scale", "0.5",
            "--method", "depth", "-o", out, "--show", "--screenshot", shot)
    e = raf.open(store).single()
    img = raf.read_png(out)
    plain = raf.to_uint8(raf.reconstruct(e, "viridis"))
    assert np.abs(img.astype(int) - plain.astype(int)).mean() > 1  # the opacity did change
    view = raf.read_png(shot)[..., :3]
    assert view.shape == img.shape
    d = np.abs(view.astype(int) - img.astype(int))
    assert d.mean() < 0.6 and d.max() <= 32, (d.mean(), d.max())


def test_tf_file(store, tmp_path):
    tf = write_json(tmp_path / "tf.json", TF)
    out = tmp_path / "t.png"
    recolor(store, "--tf", tf, "-o", out)
    e = raf.open(store).single()
    want = raf.to_uint8(raf.reconstruct(e, str(tf)))
    # ParaView's lookup table is discretised (256 table values by default), so its colours
    # between control points differ from exact RGB interpolation by up to 1/255: measured max 1.
    d = np.abs(raf.read_png(out).astype(int) - want.astype(int))
    assert d.max() <= 2 and d.mean() < 0.1


@pytest.mark.parametrize("args, message", [
    (["--preset", "Cool to Wrm"], "unknown ParaView preset 'Cool to Wrm'; did you mean: Cool "
                                  "to Warm"),
    (["--preset", "Cool to Warm", "--opacity-scale", "1,2"], "16 bins but 2 opacity factors"),
    (["--preset", "Cool to Warm", "--opacity-scale", "x"], "must be a number"),
    (["--preset", "Cool to Warm", "--opacity-scale", "-1"], "must be >= 0"),
    (["--preset", "Cool to Warm", "--method", "magic", "--opacity-scale", "2"],
     "unknown method 'magic'"),
])
def test_bad_input(store, tmp_path, args, message):
    out = tmp_path / "bad.png"
    p = recolor(store, *args, "-o", out, check=False)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert re.search(message, p.stderr), p.stderr
    assert not out.exists()
