"""Writing one entry's directory atomically: files assembled in a partial directory, ``meta.json``
last, then published by ``rename``."""

import os
import secrets
import shutil

import numpy as np

from .. import atomic, layout, partials
from ..errors import RafError
from ..jsonio import to_json


def token():
    """A random suffix for partial and set-aside names."""
    return secrets.token_hex(6)


def as_bytes(a):
    """The bytes of a C-contiguous array, without a copy."""
    return memoryview(a.reshape(-1).view(np.uint8))


def write_new_file(path, data):
    """Create ``path`` (it must not exist) holding the bytes-like ``data``, flushed to disk."""
    with open(path, "xb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def write_entry_dir(parent, data):
    """Write entry ``data`` into ``parent`` as ``parent/<dirname>``, atomically.

    The files go into ``.<dirname>.partial-<random>`` first, ``meta.json`` last, and the
    directory is renamed only when every file is on disk. Returns the final path.
    """
    final = parent / data.dirname
    tmp = parent / (".%s.partial-%s" % (data.dirname, token()))
    try:
        os.mkdir(tmp)
    except OSError as exc:
        raise RafError("%s: cannot create a directory in %s: %s"
                       % (final, parent, exc.strerror)) from None
    try:
        partials.mark(tmp)  # so that a later writer can tell a dead writer's leftover
        subdirs = set()
        for rel, content in data.files.items():
            target = tmp / rel
            if target.parent != tmp and target.parent not in subdirs:
                target.parent.mkdir(parents=True, exist_ok=True)
                subdirs.update(p for p in target.parents if tmp in p.parents)
            write_new_file(target, content)
        gt = data.ground_truth
        if gt is not None:
            for name, filename in layout.GROUND_TRUTH_FILES.items():
                write_new_file(tmp / filename, as_bytes(getattr(gt, name)))
            if gt.png is not None:
                write_new_file(tmp / layout.GROUND_TRUTH_PNG, gt.png)
        write_new_file(tmp / layout.META_FILE, to_json(data.meta, data.where).encode("utf-8"))
        for sub in subdirs:
            atomic.fsync_dir(sub)
        partials.unmark(tmp)
        atomic.fsync_dir(tmp)
        os.rename(tmp, final)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            raise RafError("%s: cannot write entry: %s" % (final, exc)) from None
        raise
    atomic.fsync_dir(parent)
    return final
