"""``data.csv``: the store as a Cinema (spec D) database, derived from the entries ``raf.json``
lists (``raf.json`` is the authority)."""

import csv
import io
from pathlib import Path

from .. import layout


def cinema_csv(records, store_path):
    """The text of ``data.csv``: the store as a Cinema spec D database.

    One header row, then one row per entry in index order: ``time``, ``time_step`` and
    ``view`` (the parameters), ``FILE`` (the entry's ``ground_truth.png``, empty when it has
    none) and ``FILE_meta`` (its ``meta.json``), paths relative to the store.
    """
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["time", "time_step", "view", "FILE", "FILE_meta"])
    for r in sorted(records, key=lambda r: (r["time_step"], r["view"])):
        base = Path(r["path"])
        png = base / layout.GROUND_TRUTH_PNG
        w.writerow([repr(float(r.get("time", r["time_step"]))), r["time_step"], r["view"],
                    png.as_posix() if (Path(store_path) / png).is_file() else "",
                    (base / layout.META_FILE).as_posix()])
    return out.getvalue().encode("utf-8")
