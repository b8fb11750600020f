"""``pip install ./Python`` as a user runs it: into a fresh venv (with the system's numpy), then
the installed ``raf`` command and package work from a directory outside the checkout.

Run by Debian's /usr/bin/python3 (pytest). The venv sees the system site packages for numpy and
setuptools, and pip builds without isolation, so the test needs no network.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PYTHON = os.environ.get("RAF_PYTHON", "/usr/bin/python3")


def run(cmd, cwd, check=True):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # only the installation
    p = subprocess.run([str(c) for c in cmd], cwd=str(cwd), env=env, capture_output=True,
                       text=True, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (cmd, p.returncode, p.stdout, p.stderr))
    return p


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    d = tmp_path_factory.mktemp("venv")
    run([PYTHON, "-m", "venv", "--system-site-packages", d / "env"], cwd=d)
    py = d / "env" / "bin" / "python"
    # pip builds in the source tree (egg-info, build/): build from a copy of the two folders a
    # clone gives it, Python/ and the viewer bundle Web/dist, so the checkout stays clean.
    src = d / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "build")
    shutil.copytree(ROOT / "Python", src / "Python", ignore=ignore)
    shutil.copytree(ROOT / "Web" / "dist", src / "Web" / "dist")
    run([py, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-index",
         src / "Python"], cwd=d)
    return d, py, d / "env" / "bin" / "raf"


def test_raf_command_version_and_help(venv):
    d, py, raf_cmd = venv
    sys.path.insert(0, str(ROOT / "Python"))
    from raf.version import __version__
    p = run([raf_cmd, "--version"], cwd=d)
    assert p.stdout.strip() == "raf %s" % __version__
    p = run([raf_cmd, "--help"], cwd=d)
    for command in ("info", "recolor", "encode", "serve", "error"):
        assert command in p.stdout


def test_every_module_imports_from_the_installation(venv):
    d, py, _ = venv
    modules = sorted(
        ".".join(path.relative_to(ROOT / "Python").with_suffix("").parts)
        for path in (ROOT / "Python" / "raf").rglob("*.py") if path.name != "__main__.py")
    modules = [m[:-len(".__init__")] if m.endswith(".__init__") else m for m in modules]
    code = ("import importlib, json, sys\n"
            "mods = json.loads(sys.argv[1])\n"
            "files = [importlib.import_module(m).__file__ for m in mods]\n"
            "print(json.dumps(files))\n")
    p = run([py, "-c", code, json.dumps(modules)], cwd=d)
    files = json.loads(p.stdout)
    assert len(files) == len(modules)
    for f in files:  # the installed copy, not the checkout
        assert str(ROOT / "Python") not in f and "/src/Python/" not in f, f


def test_write_read_recolor_and_serve_root(venv):
    d, py, raf_cmd = venv
    code = (
        "import numpy as np, raf\n"
        "F = np.zeros((4, 6, 3), np.float32); F[..., 1] = 0.5\n"
        "T = np.full((4, 6), 0.5, np.float32)\n"
        "raf.write_store('s.raf', [raf.EntryData(time_step=0, time=0.0, view=0, attenuation=F, "
        "transmittance=T, meta={'range': [0.0, 1.0]})], encoding='png16')\n"
        "from raf.commands import serve\n"
        "print(serve.DEFAULT_WEB_ROOT)\n")
    p = run([py, "-c", code], cwd=d)
    web_root = Path(p.stdout.strip().splitlines()[-1])
    assert (web_root / "index.html").is_file() and str(ROOT) not in str(web_root)
    p = run([raf_cmd, "info", "s.raf"], cwd=d)
    assert json.loads(p.stdout)
    p = run([raf_cmd, "recolor", "s.raf", "--colormap", "viridis", "-o", "a.png"], cwd=d)
    assert (d / "a.png").is_file()
    p = run([raf_cmd, "info", "missing.raf"], cwd=d, check=False)
    assert p.returncode == 2 and "missing.raf" in p.stderr and "Traceback" not in p.stderr
