"""An installation runs mode catalyst on its own (issue 12): installed to a temporary prefix and
then moved elsewhere, a simulation built against it with find_package(RAF), and the installed
pipeline script under pvbatch, write their stores from a working directory of their own with
neither PYTHONPATH nor RAF_PLUGIN set: the library finds the installed script, the script the
installed ``raf`` package, the package the installed plugin. Without the plugin the message
says where it looked.

Runs in /usr/bin/python3 under CTest (the environment of test_insitu.py; RAF_DIR is the build
tree that is installed).
"""

import json
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_insitu import (HERE, MPIEXEC, PVBATCH, ROOT, SCRIPT,  # noqa: E402
                         assert_entries_equal, entries, env, run)

#: What the installation must do without: where the source tree's copies would come from.
POINTERS = ("PYTHONPATH", "RAF_PLUGIN", "RAF_CATALYST_CONFIG")


def bare_env(**extra):
    """The test's environment without anything pointing at the source or build tree."""
    return {k: v for k, v in env(**extra).items()
            if k not in POINTERS and not (k.startswith("RAF_CATALYST_") and k not in extra)}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The build tree installed to a prefix that is then renamed (a moved installation), and
    Testing/insitu/consumer built against it with find_package(RAF)."""
    tmp = tmp_path_factory.mktemp("installed")
    staging = tmp / "staging"
    run(["cmake", "--install", os.environ.get("RAF_DIR", ROOT / "build"), "--prefix", staging])
    prefix = (tmp / "moved").resolve()
    staging.rename(prefix)
    build = tmp / "consumer-build"
    run(["cmake", "-S", HERE / "consumer", "-B", build, "-G", "Ninja",
         "-DRAF_DIR=%s" % next(prefix.glob("lib*/cmake/RAF")), "-DCMAKE_BUILD_TYPE=Release"],
        environ=bare_env())
    run(["cmake", "--build", build], environ=bare_env())
    linked = run(["ldd", build / "consumer"]).stdout
    mine = [l for l in linked.splitlines() if "libraf_insitu" in l]
    assert mine and str(prefix) in mine[0], linked
    return prefix, build / "consumer"


def test_installation_holds_the_script_the_package_and_the_plugin(installed):
    prefix, _ = installed
    share = prefix / "share" / "raf"
    assert (share / "catalyst" / "raf_pipeline.py").is_file()
    assert (share / "catalyst" / "raf_catalyst_support.py").is_file()
    package = share / "python" / "raf"
    source = ROOT / "Python" / "raf"
    want = {p.relative_to(source) for p in source.rglob("*")
            if p.suffix in (".py", ".json") and "__pycache__" not in p.parts}
    got = {p.relative_to(package) for p in package.rglob("*") if p.is_file()}
    assert got == want | {Path("install_layout.json")}
    plugin = json.loads((package / "install_layout.json").read_text())["plugin"]
    assert not os.path.isabs(plugin), plugin  # relative: the moved prefix still finds it
    assert (package / plugin).resolve() == next(prefix.glob("lib*/paraview-plugins/RAF/RAF.so"))


@pytest.mark.parametrize("ranks", [1, 2])
def test_installed_adaptor_runs_mode_catalyst_from_anywhere(installed, tmp_path, ranks):
    """The consumer (a 12^3 field, one step) on the installed library, in mode catalyst with
    the default script: the store holds one entry, the RAF of the native path of the same
    installation (to float rounding), composited over every rank."""
    _, consumer = installed
    work = tmp_path / "elsewhere"
    work.mkdir()
    stores = {}
    for mode in ("native", "catalyst"):
        stores[mode] = work / ("%s.raf" % mode)
        run([MPIEXEC, "-np", ranks, "--oversubscribe", consumer, stores[mode], mode],
            environ=bare_env(), cwd=work, timeout=240)
    got = entries(stores["catalyst"])
    assert sorted(got) == [(0, 0)]
    e = got[(0, 0)]
    assert e.attenuation.shape == (24, 24, 8)
    assert e.meta["insitu"]["path"] == "catalyst"
    assert e.meta["compositing"]["processes"] == ranks
    assert_entries_equal(e, entries(stores["native"])[(0, 0)],
                         where="installed, catalyst vs native on %d ranks" % ranks)


def test_installed_pipeline_script_under_pvbatch_from_anywhere(installed, tmp_path):
    """The installed raf_pipeline.py under ParaView's wavelet miniapp on 2 ranks, without
    PYTHONPATH or RAF_PLUGIN, writes the store the source tree's script writes with them."""
    prefix, _ = installed
    work = tmp_path / "elsewhere"
    work.mkdir()
    options = dict(RAF_CATALYST_SIZE="[24,20]", RAF_CATALYST_BINS=8, RAF_CATALYST_VIEWS=2,
                   RAF_CATALYST_ENCODING="float32")
    stores = {}
    for name, script, environ in (
            ("installed", prefix / "share" / "raf" / "catalyst" / "raf_pipeline.py", bare_env),
            ("source", SCRIPT, env)):
        stores[name] = work / ("%s.raf" % name)
        run([MPIEXEC, "-np", 2, "--oversubscribe", PVBATCH, "--sym", "-m",
             "paraview.demos.wavelet_miniapp", "-t", 2, "--size", 11, "-s", script,
             "--script-version", 2],
            environ=environ(RAF_CATALYST_OUTPUT=stores[name], **options), cwd=work, timeout=240)
    got, want = entries(stores["installed"]), entries(stores["source"])
    assert sorted(got) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    for key in want:
        assert_entries_equal(got[key], want[key], where="installed vs source script %s" % (key,))


def test_installation_without_its_plugin_says_where_it_looked(installed, tmp_path):
    """The installed plugin removed: raf_insitu_initialize fails on every rank with one line
    naming the installed plugin's path (after $RAF_PLUGIN's, which comes first when set) and
    RAF_PLUGIN; no store is written."""
    prefix, consumer = installed
    plugin = next(prefix.glob("lib*/paraview-plugins/RAF/RAF.so"))
    away = plugin.with_name("RAF.so.away")
    named = tmp_path / "named" / "RAF.so"
    plugin.rename(away)
    try:
        results = []
        for i, extra in enumerate(({}, {"RAF_PLUGIN": named})):
            out = tmp_path / ("none%d.raf" % i)
            p = run([MPIEXEC, "-np", 2, "--oversubscribe", consumer, out, "catalyst"],
                    check=False, environ=dict(bare_env(), **{k: str(v) for k, v in extra.items()}),
                    cwd=tmp_path, timeout=180)
            results.append((p, out))
    finally:
        away.rename(plugin)
    for p, out in results:
        assert p.returncode != 0, p.stdout + p.stderr
        lines = [l for l in p.stderr.splitlines() if "cannot find the RAF ParaView plugin" in l]
        assert lines, p.stderr
        assert str(plugin) in lines[0] and "set RAF_PLUGIN" in lines[0], lines[0]
        assert "Catalyst script" in lines[0], lines[0]
        assert not out.exists()
    line = [l for l in results[1][0].stderr.splitlines() if "cannot find the RAF" in l][0]
    assert str(named) in line and line.index(str(named)) < line.index(str(plugin)), line
