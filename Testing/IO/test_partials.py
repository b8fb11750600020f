"""Partial writes of dead writers are cleaned up (docs/format.md, "Writing atomically"), and
those of live writers and of other hosts never are: by the Python writer (new stores, appends,
``raf encode``), by the C++ writer (``rafStoreTool encode``, new stores and appends), and by
``python -m raf info --check --remove-stale``, which also reports them.

Writers are killed for real (kill -9 in the middle of a write), and the other cases are made
with the ``.writer`` record a writer leaves: a live process (this test's own), a dead one (a
child that has exited), another host, none (old or fresh).
"""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "Python"))

import raf  # noqa: E402
from raf import partials  # noqa: E402

TOOL = os.environ.get("RAF_STORE_TOOL")
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "Python"))


def fields(t=0):
    F = np.full((3, 4, 2), 0.25, np.float32)
    return dict(time_step=t, time=float(t), view=0, attenuation=F,
                transmittance=np.full((3, 4), 0.5, np.float32), meta={"range": [0.0, 1.0]})


def dead_pid():
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def partial(directory, name, writer="dead"):
    """A partial directory of ``name`` with a writer record of the given kind."""
    path = Path(directory) / (".%s.partial-%s" % (name, writer.replace("-", "")))
    path.mkdir()
    (path / "junk.f32").write_bytes(b"\0" * 16)
    if writer in ("dead", "live", "foreign"):
        pid = dead_pid() if writer == "dead" else os.getpid()
        start = partials._start_time(pid) if writer == "live" else None
        host = socket.gethostname() if writer != "foreign" else "elsewhere.invalid"
        (path / partials.MARKER).write_text(json.dumps({"pid": pid, "host": host,
                                                        "start": start}))
    if writer == "old-unmarked":
        old = time.time() - 2 * partials.STALE_AGE_S
        os.utime(path, (old, old))
    return path


KINDS = ("dead", "live", "foreign", "old-unmarked", "fresh-unmarked")
KEPT = {"live", "foreign", "fresh-unmarked"}


def leftovers(directory, name):
    return {k for k in KINDS
            if (Path(directory) / (".%s.partial-%s" % (name, k.replace("-", "")))).exists()}


def plant(directory, name):
    for k in KINDS:
        partial(directory, name, k)


def records_left(store):
    """Writer records outside partial directories (a finished write must leave none)."""
    return [x for x in Path(store).rglob(partials.MARKER) if ".partial-" not in str(x)]


def run_tool(*args):
    p = subprocess.run([TOOL, *map(str, args)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return p



def test_python_writer_removes_dead_writers_partials_only(tmp_path):
    plant(tmp_path, "s.raf")
    plant(tmp_path, "other.raf")
    raf.write_store(tmp_path / "s.raf", [fields()])
    assert leftovers(tmp_path, "s.raf") == KEPT
    assert leftovers(tmp_path, "other.raf") == set(KINDS)  # another store's: not ours to judge
    plant(tmp_path / "s.raf", "t000001_v000")
    raf.append_entry(tmp_path / "s.raf", fields(1))
    assert leftovers(tmp_path / "s.raf", "t000001_v000") == KEPT
    assert len(raf.open(tmp_path / "s.raf")) == 2
    # What a writer leaves in a finished store: nothing of its records.
    assert not records_left(tmp_path / "s.raf")


def test_encode_removes_them(tmp_path):
    raf.write_store(tmp_path / "a.raf", [fields()])
    plant(tmp_path, "b.raf")
    raf.encode(tmp_path / "a.raf", tmp_path / "b.raf", "png16")
    assert leftovers(tmp_path, "b.raf") == KEPT


@pytest.mark.skipif(not TOOL, reason="RAF_STORE_TOOL not set (CTest sets it)")
def test_cxx_writer_removes_dead_writers_partials_only(tmp_path):
    raf.write_store(tmp_path / "a.raf", [fields()])
    plant(tmp_path, "c.raf")
    run_tool("encode", tmp_path / "a.raf", tmp_path / "c.raf", "float32")
    assert leftovers(tmp_path, "c.raf") == KEPT
    assert not records_left(tmp_path / "c.raf")
    raf.write_store(tmp_path / "d.raf", [fields(1)])
    plant(tmp_path / "c.raf", "t000001_v000")
    run_tool("encode", tmp_path / "d.raf", tmp_path / "c.raf", "float32", "--append")
    assert leftovers(tmp_path / "c.raf", "t000001_v000") == KEPT
    assert len(raf.open(tmp_path / "c.raf")) == 2
    assert not records_left(tmp_path / "c.raf")


def test_info_check_reports_and_removes_on_request(tmp_path):
    store = tmp_path / "s.raf"
    raf.write_store(store, [fields()])
    plant(tmp_path, "s.raf")
    plant(store, "t000003_v000")
    cmd = [sys.executable, "-m", "raf", "info", "--check", str(store)]
    p = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=120)
    assert p.returncode == 0, p.stderr
    report = json.loads(p.stdout)["check"]
    states = sorted(x["state"] for x in report["partials"])
    assert states == sorted(["stale", "live", "foreign", "stale", "live"] * 2)
    assert report["removed"] == [] and leftovers(store, "t000003_v000") == set(KINDS)
    assert p.stderr.count("dead writer (remove it with --remove-stale)") == 4
    p = subprocess.run(cmd + ["--remove-stale"], capture_output=True, text=True, env=ENV,
                       timeout=120)
    assert p.returncode == 0 and len(json.loads(p.stdout)["check"]["removed"]) == 4
    assert leftovers(store, "t000003_v000") == KEPT == leftovers(tmp_path, "s.raf")


def test_killed_writer_is_cleaned_up_by_the_next_run(tmp_path):
    script = ("import sys, time, numpy as np, raf\n"
              "w = raf.StoreWriter(sys.argv[1])\n"
              "w.add(time_step=0, time=0.0, view=0, attenuation=np.zeros((3, 4, 2), np.float32),"
              " transmittance=np.ones((3, 4), np.float32), meta={'range': [0.0, 1.0]})\n"
              "print('added', flush=True)\n"
              "time.sleep(600)\n")
    p = subprocess.Popen([sys.executable, "-c", script, str(tmp_path / "k.raf")], env=ENV,
                         stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "added"
    (left,) = [x for x in tmp_path.iterdir() if x.name.startswith(".k.raf.partial-")]
    assert partials.state(left) == "live"
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    p.stdout.close()
    assert partials.state(left) == "stale"
    raf.write_store(tmp_path / "k.raf", [fields()])
    assert sorted(x.name for x in tmp_path.iterdir()) == ["k.raf"]
