"""The offline path end to end, as a user runs it: ``pvbatch Python/raf_generate.py`` (one and two
MPI processes), then ``python -m raf info / recolor / compare`` on the store, on an analytic
volume the test makes (blobs, 41^3 uint8; the real nucleon volume of ../shared/test-data is an
extra case, skipped when that folder is not there); and every bad input refused with a message, exit status 2 and no
output. Runs in /usr/bin/python3 (pytest), starting pvbatch and mpiexec as subprocesses.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))
sys.path.insert(0, str(ROOT / "Testing"))
import raf  # noqa: E402
import volumes  # noqa: E402

#: The volume of most tests: analytic blobs, 41^3 uint8 over 0..255 (made by the test).
VOLUME, RAW = volumes.analytic("blobs41")
GENERATE = ROOT / "Python" / "raf_generate.py"
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
PY = sys.executable
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"), OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")

TF = [{"Name": "test", "ColorSpace": "RGB",
       "RGBPoints": [0, 0.0, 0.0, 1.0, 128, 0.0, 1.0, 0.0, 255, 1.0, 0.0, 0.0],
       "Points": [0, 0.0, 0.5, 0.0, 60, 0.05, 0.5, 0.0, 255, 0.6, 0.5, 0.0]}]


def run(args, mpi=0, check=True):
    args = [str(a) for a in args]
    if "--encoding" not in args:  # most tests compare exact values: float32, not the default
        args += ["--encoding", "float32"]
    cmd = [PVBATCH, str(GENERATE), *args]
    if mpi:
        cmd = [MPIEXEC, "-np", str(mpi), *cmd]
    p = subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (cmd, p.returncode, p.stdout, p.stderr))
    return p


def raf_cli(*args):
    return subprocess.run([PY, "-m", "raf", *map(str, args)], env=ENV, capture_output=True,
                          text=True, timeout=300)


@pytest.fixture(scope="module")
def tf(tmp_path_factory):
    p = tmp_path_factory.mktemp("tf") / "tf.json"
    p.write_text(json.dumps(TF))
    return p


@pytest.fixture(scope="module")
def volume_store(tmp_path_factory, tf):
    out = tmp_path_factory.mktemp("gen") / "blobs.raf"
    p = run([VOLUME, *RAW, "--bins", 16, "--size", 96, 80, "--azimuth", 30, "--elevation", 20,
             "--opacity", tf, "--channels", "depth,tau", "--ground-truth", tf,
             "--ground-truth-per-bin", "-o", out])
    assert "samples/s/thread" in p.stdout
    return out


def test_store_contents(volume_store):
    s = raf.open(volume_store)
    e = s.entry(time_step=0, view=0)
    assert e.attenuation.shape == (80, 96, 16)
    assert e.depth_moment.shape == (80, 96, 16) and e.optical_depth.shape == (80, 96, 16)
    assert np.abs(e.attenuation.sum(-1) + e.transmittance - 1).max() < 1e-5
    m = e.meta
    values = np.fromfile(VOLUME, np.uint8)
    assert m["range"] == [float(values.min()), float(values.max())]  # the volume's finite range
    assert m["array"] == "values" and m["range_mode"] == "auto"
    assert m["sample_distance"] == 0.5 and m["unit_distance"] == 1.0
    assert m["timings"]["samples"] > 0 and m["timings"]["threads"] >= 1
    assert m["opacity"] == [[0, 0.0], [60, 0.05], [255, 0.6]]
    # The volume is opaque enough that the middle pixel is attenuated, the corner is not.
    assert e.transmittance[40, 48] < 0.9 and e.transmittance[0, 0] == 1.0


def test_real_volume_store(tf, tmp_path):
    """Extra case on a real volume (nucleon 41^3 from ../shared/test-data; skipped when it is
    not there): the store holds the volume's own finite range and a complete RAF."""
    path, raw = volumes.real("nucleon")
    out = tmp_path / "nucleon.raf"
    run([path, *raw, "--bins", 16, "--size", 48, 40, "--opacity", tf, "-o", out])
    e = raf.open(out).single()
    assert e.meta["range"] == [0.0, 249.0]  # nucleon's finite range
    assert np.abs(e.attenuation.sum(-1) + e.transmittance - 1).max() < 1e-5
    assert e.transmittance.min() < 0.9


def test_info_recolor_compare_round_trip(volume_store, tf, tmp_path):
    p = raf_cli("info", volume_store)
    assert p.returncode == 0, p.stderr
    info = json.loads(p.stdout)
    assert "16" in json.dumps(info)
    out = tmp_path / "recolor.png"
    p = raf_cli("recolor", volume_store, "--tf", tf, "-o", out)
    assert p.returncode == 0, p.stderr
    gt = volume_store / "t000000_v000" / "ground_truth.png"
    heat = tmp_path / "heat.png"
    p = raf_cli("compare", out, gt, "--heatmap", heat, "--json")
    assert p.returncode == 0, p.stderr
    figures = json.loads(p.stdout)
    # Ground truth with the bin-centre colours equals the reconstruction up to 8-bit rounding.
    assert figures["max_abs"] <= 1
    assert heat.exists()
    # The reconstruction in numpy equals the stored DVR (float) closely.
    e = raf.open(volume_store)
    img = raf.reconstruct(e, str(tf))  # black background: I = sum_k C(k) F(k)
    assert np.abs(img - e.ground_truth.rgb).max() < 1e-4


def test_two_mpi_processes_give_the_serial_result(volume_store, tf, tmp_path):
    out = tmp_path / "mpi.raf"
    run([VOLUME, *RAW, "--bins", 16, "--size", 96, 80, "--azimuth", 30, "--elevation", 20,
         "--opacity", tf, "--channels", "depth,tau", "-o", out], mpi=2)
    a = raf.open(volume_store)
    b = raf.open(out)
    assert np.abs(a.attenuation - b.attenuation).max() < 1e-6
    assert np.abs(a.transmittance - b.transmittance).max() < 1e-6
    assert np.abs(a.optical_depth - b.optical_depth).max() < 1e-5


def test_views_camera_file_and_custom_range(tf, tmp_path):
    cams = [{"position": [20, 20, 120], "focal_point": [20, 20, 20], "view_up": [0, 1, 0],
             "view_angle": 30, "parallel_projection": False, "parallel_scale": 1},
            {"position": [20, -80, 20], "focal_point": [20, 20, 20], "view_up": [0, 0, 1],
             "parallel_projection": True, "parallel_scale": 25}]
    cf = tmp_path / "cams.json"
    cf.write_text(json.dumps(cams))
    out = tmp_path / "views.raf"
    run([VOLUME, *RAW, "--bins", 4, "--size", 32, 24, "--camera", cf, "--range", 10, 200,
         "--opacity", tf, "-o", out])
    s = raf.open(out)
    assert [(e.time_step, e.view) for e in s.entries] == [(0, 0), (0, 1)]
    e1 = s.entry(time_step=0, view=1)
    assert e1.meta["camera"]["parallel_projection"] is True
    assert e1.meta["camera"]["position"] == [20, -80, 20]
    assert e1.meta["range"] == [10, 200] and e1.meta["range_mode"] == "custom"
    # --views N around the default view, then --append one more step to the store.
    out2 = tmp_path / "around.raf"
    run([VOLUME, *RAW, "--bins", 4, "--size", 16, 16, "--views", 3, "-o", out2])
    s2 = raf.open(out2)
    assert len(s2.entries) == 3
    pos = [np.array(e.meta["camera"]["position"]) - 20 for e in s2.entries]
    cosines = [np.dot(pos[0], p) / np.linalg.norm(pos[0]) / np.linalg.norm(p) for p in pos[1:]]
    assert np.allclose(cosines, np.cos(np.radians(120)), atol=1e-9)


def test_vti_input_and_magnitude(tmp_path):
    vti = tmp_path / "ml.vti"
    p = subprocess.run([PVBATCH, str(ROOT / "Python" / "raf_make_volume.py"), "-o", str(vti),
                        "--size", "24", "--field", "blobs"], env=ENV, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out = tmp_path / "blobs.raf"
    run([vti, "--bins", 8, "--size", 32, 32, "--component", "magnitude", "-o", out])
    e = raf.open(out)
    assert e.meta["array"] == "blobs" and e.meta["component"] == "magnitude"
    assert e.meta["sample_distance"] == pytest.approx(0.5 * 2.0 / 23)
    p = run([vti, "--array", "nope", "-o", tmp_path / "nope.raf"], check=False)
    assert p.returncode == 2 and "no point array 'nope' (point arrays: blobs)" in p.stderr
    assert not (tmp_path / "nope.raf").exists()


BAD = [
    # (arguments after INPUT, expected fragment of the message)
    (["--bins", "0"], "--bins must be an integer in 1..256"),
    (["--bins", "257"], "--bins must be an integer in 1..256"),
    (["--size", "0", "10"], "--size"),
    (["--size", "16384", "16384", "--bins", "256"], "GiB"),
    (["--range", "5", "5"], "with s0 < s1"),
    (["--range", "9", "1"], "with s0 < s1"),
    (["--opacity", "MALFORMED"], "bad.json: 'Points' has 3 numbers, not a multiple of 4"),
    (["--camera", "SAMEPOINT"], "position equals the focal point"),
    (["--camera", "PARALLELUP"], "parallel to the view direction"),
    (["--component", "3"], "--component 3"),
]


@pytest.mark.parametrize("extra,fragment", BAD, ids=[b[1] for b in BAD])
def test_bad_options_fail_cleanly(tmp_path, extra, fragment):
    bad_tf = tmp_path / "bad.json"
    bad_tf.write_text('[{"Points": [0, 0.1, 0.5]}]')
    same = tmp_path / "same.json"
    same.write_text(json.dumps({"position": [1, 2, 3], "focal_point": [1, 2, 3],
                                "view_up": [0, 1, 0]}))
    par = tmp_path / "par.json"
    par.write_text(json.dumps({"position": [0, 0, 5], "focal_point": [0, 0, 0],
                               "view_up": [0, 0, 1]}))
    subst = {"MALFORMED": str(bad_tf), "SAMEPOINT": str(same), "PARALLELUP": str(par)}
    extra = [subst.get(x, x) for x in extra]
    out = tmp_path / "out.raf"
    p = run([VOLUME, *RAW, *extra, "-o", out], check=False)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert fragment in p.stderr, p.stderr
    assert not out.exists()
    assert not [x for x in tmp_path.iterdir() if x.name.startswith(".out.raf")]


def test_bad_inputs_and_outputs(tmp_path):
    out = tmp_path / "o.raf"
    p = run([VOLUME, "--dims", "40", "41", "41", "--dtype", "uint8", "-o", out], check=False)
    assert p.returncode == 2 and "68921 bytes" in p.stderr and "need 67240" in p.stderr
    p = run([tmp_path / "missing.vti", "-o", out], check=False)
    assert p.returncode == 2 and "does not exist" in p.stderr
    p = run([VOLUME, *RAW, "-o", tmp_path / "no" / "such" / "dir.raf"], check=False)
    assert p.returncode == 2 and "does not exist" in p.stderr
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):  # root ignores permissions: use a path under a file
            target = tmp_path / "afile" / "x.raf"
            (tmp_path / "afile").write_text("")
        else:
            target = ro / "x.raf"
        p = run([VOLUME, *RAW, "-o", target], check=False)
        assert p.returncode == 2 and str(target.parent) in p.stderr
    finally:
        ro.chmod(0o700)
    # An existing output is never replaced without --overwrite.
    out.mkdir()
    p = run([VOLUME, *RAW, "-o", out], check=False)
    assert p.returncode == 2 and "exists" in p.stderr
    assert not list(out.iterdir())


def test_cell_data_is_refused_or_converted(tmp_path):
    vti = tmp_path / "cells.vti"
    script = tmp_path / "mk.py"
    script.write_text(
        "import numpy as np\n"
        "from vtkmodules.vtkCommonDataModel import vtkImageData\n"
        "from vtkmodules.vtkIOXML import vtkXMLImageDataWriter\n"
        "from vtkmodules.util.numpy_support import numpy_to_vtk\n"
        "img = vtkImageData(); img.SetDimensions(9, 9, 9)\n"
        "a = numpy_to_vtk(np.linspace(0, 1, 512).astype(np.float32)); a.SetName('c')\n"
        "img.GetCellData().AddArray(a)\n"
        "w = vtkXMLImageDataWriter(); w.SetFileName(%r); w.SetInputData(img); w.Write()\n"
        % str(vti))
    subprocess.run([PVBATCH, str(script)], env=ENV, check=True, capture_output=True, timeout=300)
    out = tmp_path / "c.raf"
    p = run([vti, "--array", "c", "-o", out], check=False)
    assert p.returncode == 2 and "cell data" in p.stderr and "--cell-to-point" in p.stderr
    assert not out.exists()
    run([vti, "--array", "c", "--cell-to-point", "--bins", 4, "--size", 8, 8, "-o", out])
    assert raf.open(out).attenuation.shape == (8, 8, 4)


def test_interrupted_run_leaves_no_store(tmp_path):
    out = tmp_path / "big.raf"
    cmd = [PVBATCH, str(GENERATE), str(VOLUME), *RAW, "--size", "512", "512", "--bins", "16",
           "--views", "40", "-o", str(out)]
    proc = subprocess.Popen(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    # Kill it once the first entry is written (the partial store exists, the store does not).
    deadline = time.time() + 120
    while time.time() < deadline:
        partial = [x for x in tmp_path.iterdir() if x.name.startswith(".big.raf.partial")]
        if partial and any(partial[0].iterdir()):
            break
        time.sleep(0.2)
    else:
        pytest.fail("no entry was written within 120 s")
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    # What is left is the hidden partial directory, never a store under the requested name.
    assert not out.exists()
    with pytest.raises(raf.RafError):
        raf.open(out)


@pytest.fixture(scope="module")
def pvti(tmp_path_factory):
    """A 4-piece .pvti of the test volume (float32), written serially."""
    d = tmp_path_factory.mktemp("pvti")
    script = d / "write.py"
    script.write_text(
        "import numpy as np\n"
        "from vtkmodules.vtkCommonDataModel import vtkImageData\n"
        "from vtkmodules.vtkIOParallelXML import vtkXMLPImageDataWriter\n"
        "from vtkmodules.util.numpy_support import numpy_to_vtk\n"
        "v = np.fromfile(%r, np.uint8).astype(np.float32)\n"
        "img = vtkImageData(); img.SetDimensions(41, 41, 41); img.SetSpacing(0.5, 0.5, 0.5)\n"
        "a = numpy_to_vtk(v); a.SetName('density'); img.GetPointData().SetScalars(a)\n"
        "w = vtkXMLPImageDataWriter(); w.SetFileName(%r); w.SetInputData(img)\n"
        "w.SetNumberOfPieces(4); w.SetStartPiece(0); w.SetEndPiece(3); w.Write()\n"
        % (str(VOLUME), str(d / "volume.pvti")))
    p = subprocess.run([PVBATCH, str(script)], env=ENV, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return d / "volume.pvti"


PARALLEL = [
    # (name, input kind, processes, extra options)
    ("pvti-np4-2-3-swap", "pvti", 4, []),
    ("pvti-np3-direct-send", "pvti", 3, ["--compositing", "direct send"]),
    ("raw-np4-gather", "raw", 4, ["--compositing", "gather"]),
    ("wavelet-np3", "wavelet", 3, []),
    ("wavelet-np5-perspective-inside", "wavelet", 5, ["--zoom", "4"]),
    # A cube whose pieces ParaView would split differently from the filter's own request.
    ("wavelet-cube-np2", "cube", 2, []),
    ("wavelet-cube-np3", "cube", 3, []),
]


@pytest.mark.parametrize("name,kind,np_,extra", PARALLEL, ids=[p[0] for p in PARALLEL])
def test_parallel_pvbatch_equals_serial(tmp_path, pvti, tf, name, kind, np_, extra):
    if kind == "pvti":
        args = [pvti, "--opacity", tf]
    elif kind == "raw":
        args = [VOLUME, *RAW, "--opacity", tf]
    elif kind == "cube":
        args = ["source:Wavelet:WholeExtent=[-8,8,-8,8,-8,8]"]
    else:
        args = ["source:Wavelet:WholeExtent=[-12,12,-10,10,-8,8]"]
    common = [*args, "--bins", 8, "--size", 48, 36, "--azimuth", 35, "--elevation", 25,
              "--channels", "depth,tau", *extra]
    run([*common, "-o", tmp_path / "serial.raf"])
    run([*common, "-o", tmp_path / "parallel.raf"], mpi=np_)
    a = raf.open(tmp_path / "serial.raf")
    b = raf.open(tmp_path / "parallel.raf")
    assert b.meta["compositing"]["processes"] == np_
    assert b.meta["timings"]["samples"] == a.meta["timings"]["samples"]
    for key in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
        x, y = getattr(a, key), getattr(b, key)
        assert np.abs(x - y).max() <= 1e-5 * max(1.0, float(np.abs(x).max())), key


def test_bad_option_under_mpi_ends_the_job(tmp_path):
    # The whole job ends with the message on rank 0 and nothing written (a failure inside the
    # filter on one rank is tested in C++: rafMpiTests, DistributedErrors).
    p = run([VOLUME, *RAW, "--range", "1", "2", "--bins", "300", "-o", tmp_path / "x.raf"],
            mpi=3, check=False)
    assert p.returncode != 0
    assert "--bins must be an integer in 1..256" in p.stderr
    assert not (tmp_path / "x.raf").exists()


def test_encoding_option(tmp_path):
    out = tmp_path / "png8.raf"
    run([VOLUME, *RAW, "--bins", 8, "--size", 40, 30, "--encoding", "png8", "-o", out])
    ref = tmp_path / "f32.raf"
    run([VOLUME, *RAW, "--bins", 8, "--size", 40, 30, "-o", ref])
    a, b = raf.open(ref), raf.open(out)
    assert b.encoding == "png8"
    # png8: within half a quantum of each bin's scale (docs/format.md)
    assert np.abs(a.attenuation - b.attenuation).max() <= a.attenuation.max() / 255
    p = run([VOLUME, *RAW, "--encoding", "kde", "--encoding-param", "bogus=1", "-o",
             tmp_path / "bad.raf"], check=False)
    assert p.returncode == 2 and "bogus" in p.stderr and not (tmp_path / "bad.raf").exists()
