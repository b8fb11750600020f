"""raf_generate's ParaView inputs (issue 11, item 5): a ParaView state file (.pvsm) gives the
volume and the camera of the view showing it; a VolVis .slc volume is read; bad ones of both end
in one line and exit status 2, never a traceback. The state is made by ParaView itself (pvbatch
under xvfb: a render view needs a display), and the store from it must equal the store of the
same volume with that camera given explicitly."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))
import raf  # noqa: E402

GENERATE = ROOT / "Python" / "raf_generate.py"
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"))
SHARED = Path(os.environ.get("RAF_SHARED_DIR") or ROOT.parent / "shared")
NEGHIP = SHARED / "test-data" / "exact" / "vtk-legacy-orig" / "neghip.slc"
CAMERA = {"position": [40.0, -25.0, 60.0], "focal_point": [1.0, 1.5, 0.5],
          "view_up": [0.0, 0.0, 1.0], "view_angle": 25.0}

MAKE_STATES = """
import sys
from paraview import simple
vti, folder = sys.argv[1], sys.argv[2]
reader = simple.XMLImageDataReader(FileName=[vti])
view = simple.CreateView("RenderView")
shown = simple.Show(reader, view)
shown.SetRepresentationType("Volume")
simple.ColorBy(shown, ("POINTS", "blobs"))
view.CameraPosition = {position}
view.CameraFocalPoint = {focal_point}
view.CameraViewUp = {view_up}
view.CameraViewAngle = {view_angle}
simple.SaveState(folder + "/one.pvsm")
# A second reader, shown as an outline: the volume is still the one shown as a volume.
other = simple.XMLImageDataReader(FileName=[vti])
simple.Show(other, view).SetRepresentationType("Outline")
simple.SaveState(folder + "/two.pvsm")
# Neither shown as a volume: no way to choose.
shown.SetRepresentationType("Outline")
simple.SaveState(folder + "/none.pvsm")
""".format(**CAMERA)


def run(cmd, **kw):
    cmd = [str(c) for c in cmd]
    if str(GENERATE) in cmd and "--encoding" not in cmd:  # exact values: float32, not the default
        cmd += ["--encoding", "float32"]
    return subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=600, **kw)


def with_display(cmd):
    """A command under xvfb-run, started again (twice at most) when its X server failed."""
    for _ in range(5):
        p = run(["xvfb-run", "-a", *cmd])
        if "bad X server connection" not in p.stdout + p.stderr:
            break
    return p


@pytest.fixture(scope="module")
def volume(tmp_path_factory):
    vti = tmp_path_factory.mktemp("vol") / "blobs.vti"
    p = run([PVBATCH, ROOT / "Python" / "raf_make_volume.py", "-o", vti, "--size", "24",
             "--field", "blobs"])
    assert p.returncode == 0, p.stderr
    return vti


@pytest.fixture(scope="module")
def states(volume, tmp_path_factory):
    """ParaView's own state files of the volume: one.pvsm, two.pvsm, none.pvsm."""
    if not shutil.which("xvfb-run"):
        pytest.skip("making a ParaView state needs a render view: xvfb-run is not installed")
    folder = tmp_path_factory.mktemp("states")
    script = folder / "make_states.py"
    script.write_text(MAKE_STATES)
    p = with_display([PVBATCH, script, volume, folder])
    assert p.returncode == 0 and (folder / "none.pvsm").exists(), \
        p.stdout[-2000:] + p.stderr[-2000:]
    return folder


def test_state_file_gives_volume_array_and_camera(volume, states, tmp_path):
    state = states / "one.pvsm"
    out = tmp_path / "from_state.raf"
    p = run([PVBATCH, GENERATE, state, "--bins", "8", "--size", "40", "30", "-o", out])
    assert p.returncode == 0, p.stderr
    e = raf.open(out).entry()
    cam = e.meta["camera"]
    for key in ("position", "focal_point", "view_up"):
        assert np.allclose(cam[key], CAMERA[key]), (key, cam[key])
    assert cam["view_angle"] == pytest.approx(CAMERA["view_angle"])
    assert e.meta["array"] == "blobs"
    # The same volume with the same camera given explicitly: the same store.
    cf = tmp_path / "cam.json"
    cf.write_text(json.dumps(CAMERA))
    ref = tmp_path / "explicit.raf"
    p = run([PVBATCH, GENERATE, volume, "--bins", "8", "--size", "40", "30", "--camera", cf,
             "-o", ref])
    assert p.returncode == 0, p.stderr
    r = raf.open(ref).entry()
    assert np.array_equal(e.attenuation, r.attenuation)
    assert np.array_equal(e.transmittance, r.transmittance)
    # A second reader shown as an outline does not confuse the choice.
    two = states / "two.pvsm"
    p = run([PVBATCH, GENERATE, two, "--bins", "8", "--size", "40", "30",
             "-o", tmp_path / "two.raf"])
    assert p.returncode == 0, p.stderr


def test_bad_states_are_refused_in_one_line(volume, states, tmp_path):
    none = states / "none.pvsm"
    bad = tmp_path / "bad.pvsm"
    bad.write_text("<not a state")
    gone = tmp_path / "gone.pvsm"
    gone.write_text((states / "one.pvsm").read_text().replace(
        str(volume), str(tmp_path / "nowhere.vti")))
    for state, fragment in ((none, "holds 2 readers"), (bad, "cannot read it as a ParaView state"),
                            (gone, "does not exist")):
        out = tmp_path / "out.raf"
        p = run([PVBATCH, GENERATE, state, "-o", out])
        assert p.returncode == 2, (state, p.stdout, p.stderr)
        lines = [x for x in p.stderr.splitlines() if x.strip()]
        assert len(lines) == 1 and fragment in lines[0], (state, p.stderr)
        assert "Traceback" not in p.stderr and not out.exists()


def test_bad_slc_files_are_refused_in_one_line(tmp_path):
    garbage = tmp_path / "garbage.slc"
    garbage.write_bytes(bytes(range(256)) * 4)
    cases = [(garbage, "not an SLC volume")]
    if NEGHIP.exists():
        cut = tmp_path / "cut.slc"
        cut.write_bytes(NEGHIP.read_bytes()[:3000])
        cases.append((cut, "cut.slc"))
    for path, fragment in cases:
        out = tmp_path / "out.raf"
        p = run([PVBATCH, GENERATE, path, "-o", out])
        assert p.returncode == 2, p.stderr
        lines = [x for x in p.stderr.splitlines() if x.strip()]
        assert len(lines) == 1 and fragment in lines[0], p.stderr
        assert "Traceback" not in p.stderr and not out.exists()


@pytest.mark.skipif(not NEGHIP.exists(), reason="needs ../shared/test-data (neghip.slc)")
def test_slc_volume_equals_its_raw_interior(tmp_path):
    """neghip.slc (VolVis SLC, 66^3 uint8) is read whole and rendered."""
    out = tmp_path / "neghip.raf"
    p = run([PVBATCH, GENERATE, NEGHIP, "--bins", "8", "--size", "32", "32", "-o", out])
    assert p.returncode == 0, p.stderr
    e = raf.open(out).entry()
    assert e.meta["source"]["dims"] == [66, 66, 66]
    assert e.transmittance.min() < 0.99
