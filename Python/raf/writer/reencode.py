"""Rewriting a store or entry in another encoding (:func:`encode`, ``raf encode``)."""

import os
from pathlib import Path

from ..errors import RafError
from ..store import Entry, Store
from .storewriter import StoreWriter


def encode(source, destination, encoding="float32", *, overwrite=False, encoding_params=None,
           ground_truth=True, progress=None, **params):
    """Write a new store at ``destination`` holding ``source`` in ``encoding``; return it.

    ``source`` is a store or entry path, a :class:`raf.Store` or a :class:`raf.Entry`; every
    entry is decoded and encoded again (or copied byte for byte when already in ``encoding``
    with the same parameters). Parameters are given as keywords (``raf.encode(s, d, "kde",
    estimates=8, bandwidth=1.0)``) or as ``encoding_params``. ``ground_truth=False`` leaves the
    DVR reference out. The new store appears atomically and only when complete (see
    :class:`StoreWriter`); ``destination`` must not be ``source`` itself. ``progress``, when
    given, is called as ``progress(done, total)`` after each entry is written.
    """
    from ..store import open as open_store
    if params and encoding_params is not None:
        raise RafError("encode: give the parameters as keywords or as encoding_params, not both")
    params = dict(encoding_params or {}, **params)
    src = open_store(source) if isinstance(source, (str, os.PathLike)) else source
    if not isinstance(src, (Store, Entry)):
        raise RafError("encode: the source must be a store or entry (path, raf.Store or "
                       "raf.Entry), got %s" % type(src).__name__)
    entries = list(src) if isinstance(src, Store) else [src]
    dst = Path(destination)
    src_dir = src.path.resolve()
    if dst.resolve() == src_dir or src_dir in dst.resolve().parents or (
            isinstance(src, Entry) and dst.resolve() in src_dir.parents):
        raise RafError("%s: refusing to encode %s onto itself or into itself; write a new store"
                       % (dst, src.path))
    with StoreWriter(dst, overwrite=overwrite, encoding=encoding,
                     encoding_params=params) as writer:
        for i, e in enumerate(entries):
            writer.add(e) if ground_truth else writer.add(e, ground_truth=None)
            if progress is not None:
                progress(i + 1, len(entries))
        return writer.commit()
