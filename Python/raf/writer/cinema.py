"""``data.csv``: the store as a Cinema (spec D) database, derived from the entries ``raf.json``
lists (``raf.json`` is the authority).

The view angles ``phi`` (azimuth) and ``theta`` (elevation), in degrees, place every entry's
camera relative to the first entry's that has one (``docs/format.md``, "data.csv"): theta is the
elevation of the direction from the focal point to the camera above the plane perpendicular to
the reference up axis (the first camera's view-up made perpendicular to its direction), and phi
the angle of that direction about the up axis, counted from the first camera's direction,
right-handed (as VTK's Azimuth turns a camera, so ``raf_generate.py --views N`` gives
``phi = 360 v / N``), in [0, 360). Both are written with four decimals, and are empty for an
entry without a camera. The web viewer labels views with the same angles.
"""

import csv
import io
import json
import math
from pathlib import Path

from .. import layout

#: Columns of data.csv: the parameters, then the files (spec D puts FILE columns last).
HEADER = ["time", "time_step", "view", "phi", "theta", "FILE", "FILE_meta"]


def _sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _scaled(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def _norm(a):
    length = math.sqrt(_dot(a, a))
    return [a[0] / length, a[1] / length, a[2] / length] if length > 0 else None


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def camera_axes(camera):
    """(direction, up) unit vectors of a ``meta.json`` camera, or None when it has none."""
    try:
        p, f, u = (list(map(float, camera[k])) for k in ("position", "focal_point", "view_up"))
    except (KeyError, TypeError, ValueError):
        return None
    if not all(len(v) == 3 and all(math.isfinite(x) for x in v) for v in (p, f, u)):
        return None
    d, up = _norm(_sub(p, f)), _norm(u)
    return None if d is None or up is None else (d, up)


def view_angles(cameras):
    """(phi, theta) in degrees of each camera (None where one is missing), relative to the
    first camera present (see the module docstring)."""
    axes = [camera_axes(c) if c is not None else None for c in cameras]
    first = next((a for a in axes if a is not None), None)
    if first is None:
        return [None] * len(axes)
    d0, u0 = first
    up = _norm(_sub(u0, _scaled(d0, _dot(u0, d0))))
    if up is None:  # view-up along the direction: no elevation is defined
        return [None] * len(axes)

    def flat(d):
        return _norm(_sub(d, _scaled(up, _dot(d, up))))

    ref = flat(d0)
    out = []
    for a in axes:
        if a is None:
            out.append(None)
            continue
        d = a[0]
        theta = math.degrees(math.asin(max(-1.0, min(1.0, _dot(d, up)))))
        p = flat(d)
        if p is None:  # looking straight down the up axis
            phi = 0.0
        else:
            phi = math.degrees(math.atan2(_dot(_cross(ref, p), up), _dot(ref, p)))
            if phi < 0:
                phi += 360.0
        out.append((phi, theta))
    return out


def _angle_text(value):
    """Four decimals, as Python's repr of the rounded number (``-0`` written as ``0.0``)."""
    v = float("%.4f" % value)
    if v == 0 or v == 360.0:
        v = 0.0
    return repr(v)


def _camera(store_path, record):
    try:
        text = (Path(store_path) / record["path"] / layout.META_FILE).read_text("utf-8")
        return json.loads(text).get("camera")
    except (OSError, ValueError, AttributeError):
        return None


def cinema_csv(records, store_path):
    """The text of ``data.csv``: the store as a Cinema spec D database.

    One header row, then one row per entry in index order: ``time``, ``time_step``, ``view``,
    ``phi`` and ``theta`` (the parameters; the angles from the entries' cameras), ``FILE`` (the
    entry's image: ``ground_truth.png``, else its ``preview.png``, empty when it has neither)
    and ``FILE_meta`` (its ``meta.json``), paths relative to the store.
    """
    rows = sorted(records, key=lambda r: (r["time_step"], r["view"]))
    angles = view_angles([_camera(store_path, r) for r in rows])
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(HEADER)
    for r, a in zip(rows, angles):
        base = Path(r["path"])
        image = ""
        for name in (layout.GROUND_TRUTH_PNG, layout.PREVIEW_PNG):
            if (Path(store_path) / base / name).is_file():
                image = (base / name).as_posix()
                break
        w.writerow([repr(float(r.get("time", r["time_step"]))), r["time_step"], r["view"],
                    "" if a is None else _angle_text(a[0]),
                    "" if a is None else _angle_text(a[1]),
                    image, (base / layout.META_FILE).as_posix()])
    return out.getvalue().encode("utf-8")
