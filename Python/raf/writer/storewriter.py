"""Building a new store entry by entry (:class:`StoreWriter`, :func:`write_store`), published
atomically when complete."""

import os
import shutil
from collections.abc import Mapping
from pathlib import Path

from .. import atomic, encodings, layout, partials
from ..errors import RafError
from ..jsonio import to_json
from ..store import Entry, Store
from .cinema import cinema_csv
from .entrydata import EntryData, entry_data
from .entrydir import token, write_entry_dir


def index_json(records, base=None):
    doc = dict(base) if base else {}
    doc.update(format=layout.STORE_FORMAT, format_version=layout.FORMAT_VERSION)
    doc["entries"] = sorted(records, key=lambda r: (r["time_step"], r["view"]))
    return to_json(doc, layout.INDEX_FILE).encode("utf-8")


def is_store(path):
    return path.is_dir() and (path / layout.INDEX_FILE).is_file()


def check_target(path, overwrite):
    """Refuse a target that is not a store (never replaced) or a store without ``overwrite``."""
    if not (path.exists() or path.is_symlink()):
        return
    if not is_store(path):
        raise RafError("%s: exists and is not a RAF store (no %s); refusing to replace it"
                       % (path, layout.INDEX_FILE))
    if not overwrite:
        raise RafError("%s: a RAF store already exists there; pass overwrite=True to replace it, "
                       "or use raf.append_entry to add entries to it" % path)


class StoreWriter:
    """Build a new store entry by entry, published atomically when complete.

    ::

        with raf.StoreWriter("out.raf") as w:
            for t in steps:
                w.add(time_step=t, time=..., view=0, attenuation=F, transmittance=T,
                      meta={"range": [s0, s1], ...})

    Entries are written to ``.NAME.partial-<random>`` beside ``path`` as they are added (so a
    long series need not be held in memory); :meth:`commit` (the ``with`` block ending
    normally) writes ``raf.json`` and renames the directory to ``path``; :meth:`abort` (or an
    exception in the block) removes it, leaving no trace.

    ``path`` must not exist, unless it is a RAF store and ``overwrite=True``: then the old store
    is replaced at commit, by two renames (old store aside, new store in) and removal of the old
    one. A reader sees the old store or the complete new one, or, in the instant between the two
    renames, no store at all; never a mixture. A path that exists and is not a store (a file, a
    directory without ``raf.json``) is never replaced.

    ``encoding`` and ``encoding_params``, when given, are those of every entry added (see
    :class:`EntryData`); otherwise each entry keeps its own (float32 for plain fields).
    """

    def __init__(self, path, *, overwrite=False, encoding=None, encoding_params=None):
        self.path = Path(path)
        self.overwrite = overwrite
        if encoding is None and encoding_params is not None:
            raise RafError("%s: encoding_params given without an encoding" % path)
        if encoding is not None:
            encodings.check_params(encoding, encoding_params, layout.MAX_BINS,
                                   "%s: store encoding" % path)
        self.encoding, self.encoding_params = encoding, encoding_params
        check_target(self.path, overwrite)
        parent = self.path.parent
        if not parent.is_dir():
            raise RafError("%s: cannot create the store, directory %s does not exist"
                           % (self.path, parent))
        partials.remove_stale(parent, self.path.name)  # leftovers of killed writers
        self._tmp = parent / (".%s.partial-%s" % (self.path.name, token()))
        try:
            os.mkdir(self._tmp)
            partials.mark(self._tmp)
        except OSError as exc:
            raise RafError("%s: cannot create a directory in %s: %s"
                           % (self.path, parent, exc.strerror)) from None
        self._records = {}
        self._open = True

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback):
        if not self._open:
            return
        if kind is None:
            self.commit()
        else:
            self.abort()

    def _require_open(self):
        if not self._open:
            raise RafError("%s: the StoreWriter is already committed or aborted" % self.path)

    def add(self, entry=None, /, **fields):
        """Validate and write one entry (an :class:`EntryData`, a mapping, a :class:`raf.Entry`
        or :class:`EntryData`'s keyword fields). Each (time_step, view) may be added once."""
        self._require_open()
        data = entry_data(entry, store_encoding=self.encoding, store_params=self.encoding_params,
                          **fields)
        key = (data.time_step, data.view)
        if key in self._records:
            raise RafError("%s: time step %d, view %d was already added" % (self.path, *key))
        write_entry_dir(self._tmp, data)
        self._records[key] = data.record()
        return data.dirname

    def commit(self):
        """Write ``raf.json``, publish the store at ``path``; return it as a :class:`raf.Store`."""
        self._require_open()
        try:
            check_target(self.path, self.overwrite)
            atomic.write_file(self._tmp / layout.INDEX_FILE,
                              lambda f: f.write(index_json(self._records.values())))
            csv_text = cinema_csv(self._records.values(), self._tmp)
            atomic.write_file(self._tmp / layout.CINEMA_FILE, lambda f: f.write(csv_text))
            partials.unmark(self._tmp)
            atomic.fsync_dir(self._tmp)
            self._publish()
        except BaseException:
            self.abort()
            raise
        self._open = False
        return Store(self.path)

    def _publish(self):
        old = None
        if self.path.exists():
            old = self.path.parent / (".%s.old-%s" % (self.path.name, token()))
            os.rename(self.path, old)
        try:
            os.rename(self._tmp, self.path)
        except OSError as exc:
            if old is not None:
                os.rename(old, self.path)
            raise RafError("%s: cannot publish the store: %s" % (self.path, exc)) from None
        atomic.fsync_dir(self.path.parent)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def abort(self):
        """Remove everything written so far; ``path`` is left as it was."""
        if self._open:
            self._open = False
            shutil.rmtree(self._tmp, ignore_errors=True)


def write_store(path, entries=(), *, overwrite=False, encoding=None, encoding_params=None):
    """Write a new store at ``path`` holding ``entries`` (each an :class:`EntryData`, a mapping
    of its fields or a :class:`raf.Entry`; a single one need not be put in a list)
    atomically; return the opened :class:`raf.Store`.

    Every entry is validated and written before the store appears; on any error nothing is
    left behind. ``overwrite``, ``encoding`` and ``encoding_params`` are as for
    :class:`StoreWriter`.
    """
    if isinstance(entries, (EntryData, Entry, Mapping)):
        entries = [entries]
    with StoreWriter(path, overwrite=overwrite, encoding=encoding,
                     encoding_params=encoding_params) as writer:
        for entry in entries:
            writer.add(entry)
        return writer.commit()
