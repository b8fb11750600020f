"""Partial writes of dead writers, found and removed (``docs/format.md``, "Writing atomically").

Every writer builds a store in ``.NAME.partial-<random>`` beside it, and an appended entry in
``.DIR.partial-<random>`` inside the store, and renames the directory when it is complete. A
writer killed before the rename (kill -9, a crash, a lost node) leaves that directory behind. So
each writer records who it is in the directory as it creates it: the file ``.writer`` holds
``{"pid", "host", "start"}`` (``start``: the process's start time from ``/proc``, so that a
recycled pid is not taken for the writer), and removes the file just before the rename.

A partial directory is **stale** when its writer is known to be dead: its host is this host and
no process with that pid and start time runs; or it has no ``.writer`` file and has not changed
for ``STALE_AGE_S`` (a writer older than this module, or one killed between creating the
directory and recording itself). A partial directory of another host, or of a live writer, is
never touched. Writers (Python and C++: ``Library/Store/rafAtomicFiles.h``) remove the stale
ones of the store they write to; ``python -m raf info --check STORE`` reports them and
``--remove-stale`` removes them.
"""

import json
import os
import re
import shutil
import socket
import time
from pathlib import Path

MARKER = ".writer"
STALE_AGE_S = 3600.0
_PARTIAL = re.compile(r"^\.(.+)\.partial-[0-9A-Za-z]+$")


def _start_time(pid):
    """The start time of process ``pid`` (clock ticks since boot, field 22 of /proc/PID/stat),
    or None when it does not run or /proc is not there."""
    try:
        with open("/proc/%d/stat" % pid, "rb") as f:
            stat = f.read().decode("ascii", "replace")
    except OSError:
        return None
    fields = stat[stat.rfind(")") + 2:].split()
    return fields[19] if len(fields) > 19 else None


def _running(pid, start):
    if not isinstance(pid, int) or pid <= 0:
        return False
    now = _start_time(pid)
    if now is not None:
        return start is None or str(start) == now
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # it exists (another user's)
        return True
    return True


def mark(directory):
    """Record this process as the writer of partial ``directory``."""
    doc = {"pid": os.getpid(), "host": socket.gethostname(), "start": _start_time(os.getpid())}
    with open(os.path.join(str(directory), MARKER), "w", encoding="utf-8") as f:
        json.dump(doc, f)


def unmark(directory):
    """Remove the record just before ``directory`` is renamed into place."""
    try:
        os.unlink(os.path.join(str(directory), MARKER))
    except FileNotFoundError:
        pass


def writer_of(partial):
    """The recorded writer of ``partial`` as a dict, or None."""
    try:
        with open(os.path.join(str(partial), MARKER), encoding="utf-8") as f:
            doc = json.load(f)
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) else None


def state(partial, now=None):
    """"live", "stale" or "foreign" (another host's writer: left alone)."""
    info = writer_of(partial)
    if info is None:
        try:
            age = (time.time() if now is None else now) - os.lstat(str(partial)).st_mtime
        except OSError:
            return "stale"
        return "stale" if age > STALE_AGE_S else "live"
    if info.get("host") != socket.gethostname():
        return "foreign"
    return "live" if _running(info.get("pid"), info.get("start")) else "stale"


def find(directory, name=None):
    """The partial directories in ``directory`` (of store or entry ``name`` only, when given),
    as ``(path, state)`` pairs sorted by name."""
    out = []
    try:
        names = sorted(os.listdir(str(directory)))
    except OSError:
        return out
    for item in names:
        m = _PARTIAL.match(item)
        if not m or (name is not None and m.group(1) != name):
            continue
        path = Path(directory) / item
        if path.is_dir() and not path.is_symlink():
            out.append((path, state(path)))
    return out


def remove_stale(directory, name=None):
    """Remove the stale partial directories in ``directory`` (see :func:`find`); return their
    paths. Failures to remove one are ignored: a later run tries again."""
    removed = []
    for path, st in find(directory, name):
        if st == "stale":
            shutil.rmtree(str(path), ignore_errors=True)
            if not path.exists():
                removed.append(path)
    return removed
