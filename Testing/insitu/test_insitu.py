"""In situ (issue 6): the example simulation through the C API on both paths, the Catalyst
script under ParaView's own drivers, against offline pvbatch stores of the same fields.

Runs in /usr/bin/python3 (pytest, numpy), starting mpiexec, the example simulation, pvbatch
and cmake as subprocesses. Environment (CTest sets it): RAF_MPIEXEC, RAF_PVBATCH, RAF_PLUGIN,
PYTHONPATH (the raf package), RAF_GRAY_SCOTT (the example), RAF_DIR (the build tree, for
find_package(RAF)), RAF_DEMO (the demo script).
"""

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import raf

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SCRIPT = ROOT / "Python" / "catalyst" / "raf_pipeline.py"
GENERATE = ROOT / "Python" / "raf_generate.py"
MPIEXEC = os.environ.get("RAF_MPIEXEC", "mpiexec")
PVBATCH = os.environ.get("RAF_PVBATCH", "pvbatch")
GRAY_SCOTT = os.environ.get("RAF_GRAY_SCOTT", str(ROOT / "build" / "bin" / "gray_scott"))

#: Metadata that differs by design between paths and generators.
VOLATILE = {"generator", "timings", "insitu", "time", "time_step", "compositing", "source"}

OPACITY_PRESET = [{"Name": "insitu test", "ColorSpace": "RGB",
                   "Points": [0.0, 0.0, 0.5, 0.0, 0.1, 0.0, 0.5, 0.0, 0.25, 0.3, 0.5, 0.0,
                              0.45, 0.6, 0.5, 0.0],
                   "RGBPoints": [0.0, 0.0, 0.0, 1.0, 0.45, 1.0, 0.0, 0.0]}]


def env(**extra):
    e = dict(os.environ)
    e.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    e.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    e.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
    e.update({k: str(v) for k, v in extra.items()})
    return e


def run(cmd, check=True, timeout=300, **kw):
    p = subprocess.run([str(c) for c in cmd], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, timeout=timeout, env=kw.pop("environ", env()), **kw)
    if check and p.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (" ".join(map(str, cmd)), p.returncode,
                                                          p.stdout[-4000:], p.stderr[-4000:]))
    return p


def simulate(tmp, np_, config, size=(32, 24, 20), steps=10, every=5, raw=True, extra=(),
             environ=None, pin=True):
    """Runs the example on np_ ranks with `config` (a dict); returns (store, raw dir, output).
    The stores are compared exactly, so the encoding is float32 unless the config names one
    (``pin=False``: the config's default)."""
    tmp.mkdir(parents=True, exist_ok=True)
    if pin:
        config = dict({"encoding": "float32"}, **config)
    cfg = tmp / "config.json"
    cfg.write_text(json.dumps(config))
    cmd = [MPIEXEC, "-np", np_, "--oversubscribe", GRAY_SCOTT, "--size", *size, "--steps", steps,
           "--every", every, "--config", cfg, *extra]
    rawdir = tmp / "raw"
    if raw:
        rawdir.mkdir(exist_ok=True)
        cmd += ["--raw", rawdir]
    p = run(cmd, environ=environ or env())
    return Path(config["output"]), rawdir, p.stdout + p.stderr


def generate(raw_or_source, out, args, dims=None, dtype=None, np_=1, pin=True):
    """raf_generate.py (pvbatch) of a raw file or source; float32 unless ``args`` name an
    encoding (``pin=False``: the generator's default)."""
    if pin and "--encoding" not in map(str, args):
        args = [*args, "--encoding", "float32"]
    cmd = [PVBATCH, GENERATE, raw_or_source, "-o", out, *args]
    if dims:
        cmd += ["--dims", *dims, "--dtype", dtype]
    if np_ > 1:
        cmd = [MPIEXEC, "-np", np_, "--oversubscribe"] + cmd
    run(cmd)
    return raf.open(out)


def assert_entries_equal(a, b, exact=False, where=""):
    """Two entries hold the same RAF: payloads (exactly, or to the float rounding of a
    different compositing order) and every metadata key that describes the image."""
    for name in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), (where, name)
        if x is None:
            continue
        assert x.shape == y.shape, (where, name)
        if exact:
            assert np.array_equal(x, y), (where, name, float(np.abs(x - y).max()))
        else:
            finite = np.isfinite(x) & np.isfinite(y)
            assert np.array_equal(np.isfinite(x), np.isfinite(y)), (where, name)
            scale = max(1.0, float(np.abs(x[finite]).max()) if finite.any() else 1.0)
            assert np.abs(x[finite] - y[finite]).max() <= 1e-5 * scale, (where, name)
    ma = {k: v for k, v in a.meta.items() if k not in VOLATILE | {"arrays"}}
    mb = {k: v for k, v in b.meta.items() if k not in VOLATILE | {"arrays"}}
    assert ma == mb, where
    for key in ("dims", "origin", "spacing", "bounds"):
        if key in a.meta.get("source", {}) and key in b.meta.get("source", {}):
            assert a.meta["source"][key] == b.meta["source"][key], (where, key)


def entries(store):
    s = raf.open(store)
    return {(e.time_step, e.view): e for e in s}


# ---------------------------------------------------------------- in situ = offline, 1..8 ranks

GRID = ("32", "24", "20")
VIEW_OPTIONS = dict(bins=12, size=[48, 40], views=2, elevation=20.0,
                    channels=["depth_moment", "optical_depth"])


@pytest.fixture(scope="module")
def offline(tmp_path_factory):
    """The field of steps 5 and 10 written by the simulation on one rank (MPI-IO), and the
    stores raf_generate.py (pvbatch) makes of them offline. The in-situ config takes the
    opacity file's values as data units (docs/insitu.md), so the generator is asked for the
    same (``--tf-range preset``; its default rescales a preset to the bin range)."""
    tmp = tmp_path_factory.mktemp("offline")
    tf = tmp / "tf.json"
    tf.write_text(json.dumps(OPACITY_PRESET))
    config = dict(VIEW_OPTIONS, mode="native", output=str(tmp / "np1.raf"), array="v",
                  opacity=str(tf), overwrite=True, report=False)
    store, rawdir, _ = simulate(tmp / "np1", 1, config)
    stores = {}
    for step in (5, 10):
        stores[step] = generate(
            rawdir / ("v_%06d.raw" % step), tmp / ("offline_%d.raf" % step),
            ["--array", "v", "--bins", 12, "--size", 48, 40, "--views", 2, "--elevation", 20,
             "--channels", "depth,tau", "--opacity", tf, "--tf-range", "preset"],
            dims=GRID, dtype="float64")
    return dict(tmp=tmp, tf=tf, rawdir=rawdir, stores=stores, config=config)


@pytest.mark.parametrize("np_,ghosts", [(n, "current") for n in range(1, 9)] +
                         [(n, "stale") for n in (2, 5, 8)])
def test_insitu_store_equals_offline_store(offline, tmp_path, np_, ghosts):
    """The example exchanges its ghost layers after each update and says so (ghosts_current):
    the adaptor reads them in place and exchanges nothing; with --stale-ghosts they are a step
    old, the adaptor skips them and exchanges its own boundary layers. Both give the offline
    store."""
    config = dict(offline["config"], output=str(tmp_path / "insitu.raf"))
    extra = ["--stale-ghosts"] if ghosts == "stale" else []
    store, rawdir, _ = simulate(tmp_path, np_, config, extra=extra)
    got = entries(store)
    assert sorted(got) == [(5, 0), (5, 1), (10, 0), (10, 1)]
    for step in (5, 10):
        # The simulation's field does not depend on the decomposition: the raw files of every
        # rank count are the same bytes.
        name = "v_%06d.raw" % step
        assert (rawdir / name).read_bytes() == (offline["rawdir"] / name).read_bytes()
        for view in (0, 1):
            ref = offline["stores"][step].entry(time_step=0, view=view)
            assert_entries_equal(got[(step, view)], ref, exact=(np_ == 1),
                                 where="np %d step %d view %d" % (np_, step, view))
            e = got[(step, view)]
            assert e.meta["compositing"]["processes"] == np_
            assert e.meta["compositing"]["boundary_exchange"] == (np_ > 1 and ghosts == "stale")
    report = json.loads((store / "insitu_report.json").read_text())
    assert report["ranks"] == np_ and report["triggered_steps"] == 2 and report["calls"] == 10


# ---------------------------------------------------------------- native and Catalyst agree

@pytest.mark.parametrize("case", ["ghosts-float64-cameras", "stale-ghosts-float64",
                                  "contiguous-float32-png16", "one-rank-float64"])
def test_catalyst_and_native_paths_write_the_same_store(tmp_path, case):
    """Both paths write the same store. With current ghosts both read the simulation's memory
    box as it is (the Catalyst channel with its ghost cells marked in vtkGhostType) and exchange
    nothing; with stale ghosts or none, both exchange the boundary layers."""
    base = dict(array="v", bins=10, size=[40, 32], overwrite=True, report=False)
    if case.startswith("stale"):
        np_, extra = 4, ["--stale-ghosts"]
        base.update(channels=["optical_depth"], azimuth=65.0, elevation=-30.0)
    elif case.startswith("one-rank"):
        # one process: the rows are reversed to the store's order without a gather
        np_, extra = 1, []
        base.update(channels=["optical_depth"], azimuth=-25.0)
    elif case.startswith("ghosts"):
        np_, extra = 3, []
        base.update(channels=["depth_moment"], cameras=[
            {"position": [80.0, 50.0, 60.0], "focal_point": [16.0, 12.0, 10.0],
             "view_up": [0.0, 0.0, 1.0], "view_angle": 35.0},
            {"position": [16.0, -60.0, 10.0], "focal_point": [16.0, 12.0, 10.0],
             "view_up": [0.0, 0.0, 1.0], "parallel_projection": True, "parallel_scale": 20.0}])
    else:
        np_, extra = 2, ["--float", "--contiguous"]
        base.update(encoding="png16", opacity=[[0.0, 0.0], [0.3, 0.4]], azimuth=40.0)
    stores = {}
    for mode in ("native", "catalyst"):
        config = dict(base, mode=mode, output=str(tmp_path / ("%s.raf" % mode)))
        stores[mode], _, out = simulate(tmp_path / mode, np_, config, raw=False, extra=extra)
    a, b = entries(stores["native"]), entries(stores["catalyst"])
    assert sorted(a) == sorted(b) and len(a) == 2 * (2 if case.startswith("ghosts") else 1)
    for key in a:
        # Both paths composite with the same compositor, which combines pieces in the order they
        # arrive: on more than one rank the association (and so the last float bit) may differ.
        assert_entries_equal(a[key], b[key], exact=(np_ == 1), where="%s %r" % (case, key))
        assert a[key].meta["insitu"]["path"] == "native"
        assert b[key].meta["insitu"]["path"] == "catalyst"
        assert a[key].meta["source"] == b[key].meta["source"]
        exchanged = np_ > 1 and not case.startswith("ghosts")
        assert a[key].meta["compositing"]["boundary_exchange"] == exchanged, (case, key)
        assert b[key].meta["compositing"]["boundary_exchange"] == exchanged, (case, key)
    # the index and the Cinema table are the same too
    assert (stores["native"] / "raf.json").read_text() == (stores["catalyst"] / "raf.json").read_text()
    assert (stores["native"] / "data.csv").read_text() == (stores["catalyst"] / "data.csv").read_text()


# ---------------------------------------------------------------- C-order (z-fastest) arrays

def assert_stores_within(a, b, tolerance, where):
    """Two stores hold the same entries: every payload within `tolerance` (absolute), the same
    metadata but for what names the run."""
    ea, eb = entries(a), entries(b)
    assert sorted(ea) == sorted(eb) and ea, where
    for key in ea:
        x, y = ea[key], eb[key]
        for name in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
            u, v = getattr(x, name), getattr(y, name)
            assert (u is None) == (v is None), (where, key, name)
            if u is not None:
                assert u.shape == v.shape, (where, key, name)
                assert np.array_equal(np.isfinite(u), np.isfinite(v)), (where, key, name)
                f = np.isfinite(u)
                assert np.abs(u[f] - v[f]).max() <= tolerance, (where, key, name)
        assert x.meta["source"] == y.meta["source"], (where, key)
        assert ({k: w for k, w in x.meta.items() if k not in VOLATILE} ==
                {k: w for k, w in y.meta.items() if k not in VOLATILE}), (where, key)


@pytest.mark.parametrize("mode", ["native", "catalyst"])
def test_z_fastest_block_writes_the_store_of_the_x_fastest_one(tmp_path, mode):
    """The simulation hands v as a C code holds it (v[i][j][k], z fastest, with its ghost
    layer) with memory_layout RAF_INSITU_Z_FASTEST: the store equals the one of the x-fastest
    block of the same field. The grid is not a cube and the camera looks along an oblique
    direction, so relabelled axes (or a turned camera) would show."""
    np_ = 4 if mode == "native" else 2
    base = dict(mode=mode, array="v", bins=10, size=[40, 32], overwrite=True, report=False,
                channels=["depth_moment", "optical_depth"],
                cameras=[{"position": [90.0, -40.0, 55.0], "focal_point": [16.0, 12.0, 10.0],
                          "view_up": [0.0, 0.0, 1.0], "view_angle": 35.0}])
    stores = {}
    for layout, extra in (("x", []), ("z", ["--z-fastest"])):
        if mode == "catalyst":
            extra = extra + ["--float"]
        config = dict(base, output=str(tmp_path / ("%s.raf" % layout)))
        stores[layout], _, _ = simulate(tmp_path / layout, np_, config, raw=False, extra=extra)
    assert_stores_within(stores["x"], stores["z"], 1e-6, "%s z-fastest vs x-fastest" % mode)


# ---------------------------------------------------------------- ParaView's own drivers

def test_pipeline_script_under_the_wavelet_miniapp_in_parallel(tmp_path):
    config = tmp_path / "raf_pipeline.json"
    out = tmp_path / "wavelet.raf"
    config.write_text(json.dumps({"output": str(out), "frequency": 2, "size": [40, 36],
                                  "bins": 8, "views": 2, "encoding": "float32"}))
    run([MPIEXEC, "-np", 4, "--oversubscribe", PVBATCH, "--sym", "-m",
         "paraview.demos.wavelet_miniapp", "-t", 4, "--size", 21, "-s", SCRIPT,
         "--script-version", 2], environ=env(RAF_CATALYST_CONFIG=config))
    got = entries(out)
    assert sorted(got) == [(0, 0), (0, 1), (2, 0), (2, 1)]
    assert got[(2, 0)].meta["compositing"]["processes"] == 4
    # step 2 of the miniapp is the Wavelet source with Maximum = 255 + 200 sin(2)
    maximum = 255 + 200 * math.sin(2)
    ref = generate("source:Wavelet:WholeExtent=[-10,10,-10,10,-10,10]:Maximum=%r" % maximum,
                   tmp_path / "offline.raf", ["--size", 40, 36, "--bins", 8, "--views", 2])
    for view in (0, 1):
        assert_entries_equal(got[(2, view)], ref.entry(time_step=0, view=view),
                             where="wavelet view %d" % view)


def _write_vti(path, field, spacing=(0.5, 0.5, 0.5)):
    nz, ny, nx = field.shape
    values = " ".join("%.9g" % v for v in field.ravel())
    path.write_text(
        '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="0.1" '
        'byte_order="LittleEndian">\n'
        '<ImageData WholeExtent="0 %d 0 %d 0 %d" Origin="0 0 0" Spacing="%g %g %g">\n'
        '<Piece Extent="0 %d 0 %d 0 %d"><PointData Scalars="f">\n'
        '<DataArray type="Float32" Name="f" format="ascii">%s</DataArray>\n'
        '</PointData><CellData/></Piece></ImageData></VTKFile>\n'
        % (nx - 1, ny - 1, nz - 1, *spacing, nx - 1, ny - 1, nz - 1, values))


def test_pipeline_script_under_the_filedriver_miniapp(tmp_path):
    z, y, x = np.mgrid[0:14, 0:12, 0:16].astype(np.float32)
    for t in range(3):
        f = np.sin(0.4 * x + t) * np.cos(0.3 * y) + 0.05 * z * (t + 1)
        _write_vti(tmp_path / ("f_%d.vti" % t), f)
    out = tmp_path / "files.raf"
    run([MPIEXEC, "-np", 2, "--oversubscribe", PVBATCH, "--sym", "-m",
         "paraview.demos.filedriver_miniapp", "-g", tmp_path / "f_*.vti", "-s", SCRIPT,
         "--script-version", 2],
        environ=env(RAF_CATALYST_OUTPUT=out, RAF_CATALYST_SIZE="[32,28]", RAF_CATALYST_BINS=8,
                    RAF_CATALYST_ARRAY="f", RAF_CATALYST_ENCODING="float32"))
    got = entries(out)
    assert sorted(got) == [(0, 0), (1, 0), (2, 0)]
    ref = generate(tmp_path / "f_1.vti", tmp_path / "offline.raf",
                   ["--array", "f", "--size", 32, 28, "--bins", 8])
    assert_entries_equal(got[(1, 0)], ref.entry(time_step=0, view=0), where="filedriver")


def test_pipeline_script_refuses_a_bad_configuration_before_any_step(tmp_path):
    out = tmp_path / "never.raf"
    p = run([MPIEXEC, "-np", 1, PVBATCH, "--sym", "-m", "paraview.demos.wavelet_miniapp", "-t", 2,
             "--size", 11, "-s", SCRIPT, "--script-version", 2], check=False,
            environ=env(RAF_CATALYST_OUTPUT=out, RAF_CATALYST_BINS=0))
    assert "'bins' must be an integer in 1..256" in p.stdout + p.stderr
    assert not out.exists()


def test_catalyst_path_fails_at_initialize_not_at_the_first_step(tmp_path):
    """A bad configuration, and a broken installation of the script (its support module
    missing), stop raf_insitu_initialize on every rank; no step runs, no store appears."""
    lonely = tmp_path / "lonely"
    lonely.mkdir()
    shutil.copy(SCRIPT, lonely / "raf_pipeline.py")
    cases = [
        (dict(mode="catalyst", bins=0), "'bins' must be an integer in 1..256"),
        (dict(mode="catalyst", script=str(lonely / "raf_pipeline.py")),
         "No module named 'raf_catalyst_support'"),
    ]
    for i, (config, message) in enumerate(cases):
        config = dict(config, output=str(tmp_path / ("x%d.raf" % i)), size=[16, 16])
        cfg = tmp_path / ("config%d.json" % i)
        cfg.write_text(json.dumps(config))
        p = run([MPIEXEC, "-np", 2, "--oversubscribe", GRAY_SCOTT, "--size", 12, "--steps", 3,
                 "--config", cfg], check=False)
        assert p.returncode == 1, p.stdout + p.stderr
        assert "raf_insitu_initialize" in p.stderr and message in p.stderr, p.stderr
        assert "RAF_INSITU_ERROR_CONFIG" in p.stderr
        assert "simulation" not in p.stdout  # it stopped before its first step
        assert not (tmp_path / ("x%d.raf" % i)).exists()


def _script_variant(tmp_path, name, old, new):
    """A copy of raf_pipeline.py (with its support module beside it) with one line changed."""
    d = tmp_path / name
    d.mkdir()
    text = SCRIPT.read_text()
    assert old in text
    (d / "raf_pipeline.py").write_text(text.replace(old, new, 1))
    shutil.copy(SCRIPT.parent / "raf_catalyst_support.py", d)
    return d / "raf_pipeline.py"


@pytest.mark.parametrize("variant", ["old-copy", "one-rank-hands-nothing"])
def test_catalyst_step_failures_are_agreed_and_write_nothing(tmp_path, variant):
    """A pipeline script that does not hand its views to the adaptor (an older or customised
    copy of raf_pipeline.py, which writes its own entries) is told so on every step; a rank
    that hands over no image still takes part in the delivery, so nothing hangs, rank 0
    writes no entry, and the one error line names that rank."""
    if variant == "old-copy":
        script = _script_variant(tmp_path, variant, "sink = _support.adaptor_sink()", "sink = None")
        message = "is not this version's raf_pipeline.py"
    else:
        script = _script_variant(
            tmp_path, variant, "_pipeline.execute_for_adaptor(time_value, sink)",
            "_pipeline.execute_for_adaptor(time_value, sink if _pipeline.rank != 1 else "
            "(lambda view, algorithm: None))")
        message = "rank 1 (extent"
    out = tmp_path / "x.raf"
    cfg = tmp_path / "config.json"
    cfg.write_text(json.dumps(dict(mode="catalyst", script=str(script), output=str(out),
                                   size=[16, 16], bins=4, array="v")))
    p = run([MPIEXEC, "-np", 3, "--oversubscribe", GRAY_SCOTT, "--size", 12, "--steps", 4,
             "--every", 2, "--config", cfg], check=False, timeout=240)
    assert p.returncode != 0, p.stdout + p.stderr
    assert "RAF_INSITU_ERROR_CATALYST" in p.stderr and message in p.stderr, p.stderr
    failed = [line for line in p.stderr.splitlines() if "raf_insitu_execute: step 2" in line]
    assert len(failed) == 1, p.stderr  # once, from rank 0
    if variant != "old-copy":
        assert "handed 0 of 1 view(s)" in failed[0] and "rank 0" not in failed[0], failed[0]
    assert not out.exists() or not list(raf.open(out)), "an entry was written"


# ---------------------------------------------------------------- steering: valid after every step

def test_store_is_readable_while_running_and_after_a_kill(tmp_path):
    out = tmp_path / "live.raf"
    cfg = tmp_path / "config.json"
    cfg.write_text(json.dumps({"mode": "native", "output": str(out), "size": [48, 48],
                               "bins": 8, "array": "v"}))
    proc = subprocess.Popen([MPIEXEC, "-np", "2", "--oversubscribe", GRAY_SCOTT, "--size", "24",
                             "--steps", "100000", "--every", "1", "--config", str(cfg)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env(),
                            start_new_session=True)
    seen = 0
    try:
        deadline = time.time() + 120
        while seen < 6 and time.time() < deadline:
            if (out / "raf.json").exists():
                s = raf.open(out)             # a reader polling the store while it grows
                es = list(s)
                if es:
                    newest = es[-1]
                    assert newest.attenuation.shape == (48, 48, 8)
                    assert np.all(np.isfinite(newest.transmittance))
                seen = len(es)
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # killed mid-run, wherever it is
        proc.wait(timeout=30)
    # mpiexec dies at once; its ranks notice a moment later and may append an entry or more
    # meanwhile: the store is checked once it has stopped changing.
    def snapshot():
        return (out / "raf.json").read_bytes(), sorted(p.name for p in out.iterdir())

    before, deadline = snapshot(), time.time() + 60
    while time.time() < deadline:
        time.sleep(1.0)
        now = snapshot()
        if now == before:
            break
        before = now
    assert seen >= 6
    s = raf.open(out)
    listed = list(s)
    assert len(listed) >= seen
    for e in listed:                          # every listed entry is complete and readable
        a = e.attenuation
        assert np.abs(a.sum(-1) + e.transmittance - 1).max() < 1e-5
    steps = [e.time_step for e in listed]
    assert steps == list(range(1, len(steps) + 1))
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    dirs = {n for n in names if n.startswith("t")}
    assert dirs >= {e.path.name for e in listed}
    assert len(dirs - {e.path.name for e in listed}) <= 1  # at most the one being published


# ---------------------------------------------------------------- packaging, demo

def test_find_package_raf_from_another_project(tmp_path):
    build = tmp_path / "build"
    run(["cmake", "-S", HERE / "consumer", "-B", build, "-G", "Ninja",
         "-DRAF_DIR=%s" % os.environ.get("RAF_DIR", ROOT / "build"),
         "-DCMAKE_BUILD_TYPE=Release"])
    run(["cmake", "--build", build])
    out = tmp_path / "consumer.raf"
    run([MPIEXEC, "-np", 2, "--oversubscribe", build / "consumer", out])
    got = entries(out)
    assert sorted(got) == [(0, 0)] and got[(0, 0)].attenuation.shape == (24, 24, 8)
    # A rank without data (empty extent, no arrays), the last or rank 0 (which writes the
    # store), on both paths: the same image as the 2 full ranks make.
    for where in ("empty-last", "empty-first"):
        for mode in ("native", "catalyst"):
            store = tmp_path / ("%s_%s.raf" % (where, mode))
            run([MPIEXEC, "-np", 3, "--oversubscribe", build / "consumer", store, mode, where],
                timeout=180)
            e = entries(store)[(0, 0)]
            assert_entries_equal(e, got[(0, 0)], where="%s, %s path, vs 2 full ranks" % (where, mode))
            assert e.meta["compositing"]["processes"] == 3
            assert e.meta["source"] == got[(0, 0)].meta["source"], (where, mode)


def test_insitu_demo_script(tmp_path):
    demo = os.environ.get("RAF_DEMO", str(ROOT / "Adaptor" / "run-insitu-demo.sh"))
    out = tmp_path / "demo"
    run([demo, out], environ=env(RAF_DEMO_SIZE=24, RAF_DEMO_STEPS=40, RAF_DEMO_EVERY=20,
                                 RAF_DEMO_IMAGE=64))
    s = raf.open(out / "gray_scott.raf")
    assert sorted({e.time_step for e in s}) == [20, 40]
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert len(pngs) >= 2
    assert (out / "gray_scott.raf" / "insitu_report.json").exists()


def test_pkg_config_makefile_consumer_of_an_installation(tmp_path):
    """Installed to a temporary prefix, the adaptor is found by pkg-config: the Makefile of
    docs/insitu.md builds the consumer (consumer/main.c) with `pkg-config --cflags --libs
    raf-insitu` and nothing else, and it runs under mpiexec against the installed library."""
    if shutil.which("pkg-config") is None or shutil.which("make") is None:
        pytest.skip("pkg-config or make is not installed")
    build_tree = Path(os.environ.get("RAF_DIR", ROOT / "build"))
    prefix = tmp_path / "prefix"
    run(["cmake", "--install", build_tree, "--prefix", prefix])
    pcs = list(prefix.glob("lib*/pkgconfig/raf-insitu.pc"))
    assert len(pcs) == 1, "raf-insitu.pc not installed beside the CMake package"
    assert list(prefix.glob("lib*/cmake/RAF/RAFConfig.cmake"))
    pc_env = env(PKG_CONFIG_PATH=pcs[0].parent)
    flags = run(["pkg-config", "--cflags", "--libs", "raf-insitu"], environ=pc_env).stdout
    assert "-lraf_insitu" in flags
    work = tmp_path / "make"
    work.mkdir()
    shutil.copy(HERE / "makefile_consumer" / "Makefile", work / "Makefile")
    shutil.copy(HERE / "consumer" / "main.c", work / "main.c")
    run(["make", "-C", work], environ=pc_env)
    linked = run(["ldd", work / "consumer"]).stdout
    mine = [l for l in linked.splitlines() if "libraf_insitu" in l]
    assert mine and str(prefix.resolve()) in str(Path(mine[0].split("=>")[1].split()[0]).resolve()), linked
    out = tmp_path / "made.raf"
    run([MPIEXEC, "-np", 2, "--oversubscribe", work / "consumer", out])
    got = entries(out)
    assert sorted(got) == [(0, 0)]
    e = got[(0, 0)]
    assert e.attenuation.shape == (24, 24, 8)
    assert np.abs(e.attenuation.sum(-1) + e.transmittance - 1).max() < 1e-5
    assert e.meta["compositing"]["processes"] == 2


def test_report_rows_only_for_what_was_measured(tmp_path):
    """The cost table (printed, and insitu_report.json) has rows for the figures measured in
    the run and none for the others: without --raw no raw-write rows; with every step rendered
    no 'step not triggered' row; with --raw both raw rows, holding what the simulation
    recorded."""
    base = dict(mode="native", array="v", bins=6, size=[24, 24], overwrite=True, report=True)
    plain, _, out = simulate(tmp_path / "plain", 2, dict(base, output=str(tmp_path / "a.raf")),
                             size=("16", "16", "16"), steps=4, every=1, raw=False)
    table = [l for l in out.splitlines() if l.startswith("| ")]
    assert any(l.startswith("| RAF total") for l in table), out
    assert not [l for l in table if "raw" in l or "not triggered" in l], table
    per = json.loads((plain / "insitu_report.json").read_text())["per_step"]
    assert "raw_write_s" not in per and "raw_bytes" not in per and "idle_call_s" not in per
    assert per["simulation_s"] > 0 and per["raf_total_s"] > 0
    raw, _, out = simulate(tmp_path / "raw", 2, dict(base, output=str(tmp_path / "b.raf")),
                           size=("16", "16", "16"), steps=4, every=2, raw=True)
    table = [l for l in out.splitlines() if l.startswith("| ")]
    assert [l for l in table if l.startswith("| raw field write")], table
    assert [l for l in table if l.startswith("| adaptor, step not triggered")], table
    per = json.loads((raw / "insitu_report.json").read_text())["per_step"]
    assert per["raw_bytes"] == 16 ** 3 * 8 and per["raw_write_s"] > 0 and per["idle_call_s"] > 0


# ---------------------------------------------------------------- the default encoding

#: Opacity factors the compact default must survive (issue 14 item 3): uniform, and the low and
#: high halves of the bins scaled apart both ways.
def _factor_cases(bins):
    half = np.arange(bins) < bins // 2
    return [None, 0.2, 0.5, 2.0, np.where(half, 0.2, 2.0), np.where(half, 2.0, 0.2)]


def assert_default_store_survives_modulation(default, lossless, where):
    """``default`` (a store in the table's default encoding, F and T only) against ``lossless``
    (the same view in float32): modulated images within 2/255, over black and white."""
    from raf import options

    a, b = raf.open(default), raf.open(lossless)
    assert sorted((e.time_step, e.view) for e in a) == sorted((e.time_step, e.view) for e in b)
    for x in a:
        y = b.entry(time_step=x.time_step, view=x.view)
        assert x.encoding == options.DEFAULT_ENCODING and y.encoding == "float32", where
        assert {r["encoding"] for r in x.meta["arrays"].values()} == {options.DEFAULT_ENCODING}
        assert x.payload_bytes()["attenuation"] < y.payload_bytes()["attenuation"], where
        for bg in ((0, 0, 0), (1, 1, 1)):
            for s in _factor_cases(x.bins):
                for method in ("auto", "layers"):
                    got = raf.to_uint8(np.clip(raf.reconstruct(
                        x, "viridis", bg, opacity_scale=s, method=method), 0, 1)).astype(int)
                    want = raf.to_uint8(np.clip(raf.reconstruct(
                        y, "viridis", bg, opacity_scale=s, method=method), 0, 1)).astype(int)
                    err = int(np.abs(got - want).max())
                    assert err <= 2, (where, x.time_step, x.view, bg, s, method, err)


def test_default_encoding_of_the_generator_and_the_insitu_config(tmp_path):
    """raf_generate.py without --encoding and the in-situ config without 'encoding' write the
    options table's default encoding (png-depth), and its stores stay within 2/255 of float32
    stores of the same views under opacity factors 0.2-2 (an analytic volume; the in-situ
    example's field)."""
    sys.path.insert(0, str(ROOT / "Testing"))
    import volumes

    raw, args = volumes.analytic("blobs41")
    common = ["--bins", 16, "--size", 64, 48, "--views", 2, "--elevation", 25, *args]
    generate(raw, tmp_path / "default.raf", common, pin=False)
    generate(raw, tmp_path / "float32.raf", common + ["--encoding", "float32"])
    assert_default_store_survives_modulation(tmp_path / "default.raf", tmp_path / "float32.raf",
                                             "raf_generate")
    base = dict(mode="native", array="v", bins=16, size=[48, 40], views=2, elevation=20.0,
                overwrite=True, report=False)
    simulate(tmp_path / "d", 1, dict(base, output=str(tmp_path / "insitu_default.raf")),
             raw=False, pin=False)
    simulate(tmp_path / "f", 1, dict(base, output=str(tmp_path / "insitu_float32.raf"),
                                     encoding="float32"), raw=False)
    assert_default_store_survives_modulation(tmp_path / "insitu_default.raf",
                                             tmp_path / "insitu_float32.raf", "in situ")
