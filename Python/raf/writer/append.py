"""Adding one entry to an existing store atomically (:func:`append_entry`), serialised between
processes by a lock on the store directory."""

import contextlib
import os
import shutil
from pathlib import Path

from .. import atomic, layout, partials
from ..errors import RafError
from ..store import Entry, read_index
from .cinema import cinema_csv
from .entrydata import entry_data
from .entrydir import write_entry_dir
from .storewriter import StoreWriter, index_json, is_store


@contextlib.contextmanager
def _locked(directory):
    """Hold an exclusive ``flock`` on ``directory`` (where the platform has one), so that two
    processes appending to the same store do not lose each other's index update."""
    try:
        import fcntl
    except ImportError:  # Windows: no lock; appends must then come from one process at a time
        yield
        return
    fd = os.open(str(directory), os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _remove(path):
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


def append_entry(store_path, entry=None, /, **fields):
    """Add one entry to the store at ``store_path`` atomically; return it as a :class:`raf.Entry`.

    The entry is an :class:`EntryData`, a mapping of its fields, a :class:`raf.Entry`, or the
    fields themselves as keywords::

        raf.append_entry("out.raf", time_step=3, time=0.3, view=0,
                         attenuation=F, transmittance=T, depth_moment=D,
                         meta={"range": [s0, s1], "array": "density", ...},
                         ground_truth={"rgb": rgb, "transmittance": t, "color": ...})

    ``encoding="png16"`` (and ``encoding_params``) choose how the payloads are stored, as for
    :class:`EntryData`. The entry is validated before anything is written. A missing
    ``store_path`` becomes a new
    empty store first (so a generator can call this for every time step); a path that is not a
    RAF store is refused, and so is a (time_step, view) the store already lists. An entry
    directory of the same name that the index does not list can only be the leftover of an
    interrupted append, and is replaced. Appends from several processes are serialised by a
    lock on the store directory (POSIX).
    """
    data = entry_data(entry, **fields)
    path = Path(store_path)
    if not (path.exists() or path.is_symlink()):
        try:
            StoreWriter(path).commit()
        except RafError:
            if not is_store(path):  # not merely created by someone else meanwhile
                raise
    if not is_store(path):
        raise RafError("%s: not a RAF store (no %s); refusing to add an entry to it"
                       % (path, layout.INDEX_FILE))
    with _locked(path):
        partials.remove_stale(path)  # entries of killed appenders
        doc, records = read_index(path)
        key = (data.time_step, data.view)
        if any((r["time_step"], r["view"]) == key for r in records):
            raise RafError("%s: already holds time step %d, view %d" % (path, *key))
        if any(Path(r["path"]) == Path(data.dirname) for r in records):
            raise RafError("%s: the index already uses the directory %s for another entry"
                           % (path, data.dirname))
        leftover = path / data.dirname
        if leftover.exists() or leftover.is_symlink():
            _remove(leftover)
        final = write_entry_dir(path, data)
        try:
            index = index_json(records + [data.record()], base=doc)
            atomic.write_file(path / layout.INDEX_FILE, lambda f: f.write(index))
        except BaseException:
            shutil.rmtree(final, ignore_errors=True)
            raise
        # After the index: data.csv is derived from raf.json, and a crash between the two
        # replacements leaves it one entry behind until the next write, never ahead.
        csv_text = cinema_csv(records + [data.record()], path)
        atomic.write_file(path / layout.CINEMA_FILE, lambda f: f.write(csv_text))
    return Entry(final)
