"""Volumes for the tests that start pvbatch / pvpython on files.

Two kinds:

- *analytic* volumes, made on the spot from the closed-form fields of
  ``Python/raf_make_volume.py``: every required test runs on these, so a clean clone with
  nothing beside it tests everything;
- *real* volumes from public collections in ``../shared/test-data`` (``RAF_SHARED_DIR``), which
  the project must not commit: the tests on them are extra cases that run when the folder is
  there and are skipped, with a message naming the missing file, when it is not.

Plain numpy; imported by pytest files run with Debian's /usr/bin/python3.
"""

import os
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "Python"))
from raf_make_volume import make  # noqa: E402  (the closed-form fields)

SHARED = Path(os.environ.get("RAF_SHARED_DIR", ROOT.parent / "shared"))
REAL = SHARED / "test-data" / "exact"

#: Stand-ins for the real volumes the tests were first written on: the same size and type
#: (uint8, 0..255), made from a closed-form field. name -> (field, edge length).
ANALYTIC = {
    "blobs41": ("blobs", 41),                  # for nucleon 41^3: separate features in few bins
    "marschner_lobb64": ("marschner-lobb", 64),  # for neghip 64^3: fine rings, hard to sample
}

#: The real volumes the extra cases use: name -> file in test-data/exact, edge length.
REAL_VOLUMES = {
    "nucleon": ("nucleon_41x41x41_uint8.raw", 41),
    "neghip": ("neghip_64x64x64_uint8.raw", 64),
}

_CACHE = Path(tempfile.gettempdir()) / ("raf-test-volumes-%d" % os.getuid())


def uint8_field(field, n):
    """``field`` on an n^3 grid, scaled to the whole 0..255 range and rounded, x fastest."""
    v = make(field, n).astype(np.float64)
    q = np.rint(255.0 * (v - v.min()) / (v.max() - v.min()))
    return q.astype(np.uint8)


def analytic(name):
    """(raw file, generator arguments) of an analytic volume, written once per machine user
    (atomically: concurrent test processes may ask for it at the same moment)."""
    field, n = ANALYTIC[name]
    path = _CACHE / ("%s_%dx%dx%d_uint8.raw" % (name, n, n, n))
    if not path.is_file():
        _CACHE.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name("%s.partial-%d" % (path.name, os.getpid()))
        uint8_field(field, n).tofile(str(tmp))
        os.replace(tmp, path)
    return path, ["--dims", str(n), str(n), str(n), "--dtype", "uint8"]


def real(name):
    """(raw file, generator arguments) of a real volume, or skip the calling test."""
    import pytest

    filename, n = REAL_VOLUMES[name]
    path = REAL / filename
    if not path.is_file():
        pytest.skip("extra case on a real volume skipped: %s not found (the real volumes are "
                    "in ../shared/test-data, or set RAF_SHARED_DIR)" % path)
    return path, ["--dims", str(n), str(n), str(n), "--dtype", "uint8"]


def volume(name):
    """An analytic or a real volume by name."""
    return analytic(name) if name in ANALYTIC else real(name)
