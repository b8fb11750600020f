"""Writing RAF stores (``docs/format.md``), atomically and only from validated data.

Everything a writer is given is checked first (:class:`EntryData`): array shapes and dtypes,
finite values, metadata types. Only then is anything created, so a bad call leaves no trace.
Files are then assembled out of sight and published by ``rename``, the one file-system
operation that is atomic, so a reader (the web viewer polling a store that a simulation is
filling, say) never sees a half-written store, entry or index:

* :class:`StoreWriter` / :func:`write_store` build a whole store in a sibling directory
  ``.NAME.partial-<random>`` and rename it to ``NAME`` when complete.
* :func:`append_entry` writes one entry into ``.DIR.partial-<random>`` inside the store, renames
  it to its final name, then replaces ``raf.json`` through a temporary file and ``os.replace``.
  A crash at any point leaves ``raf.json`` listing complete entries only.

All three take an entry in the same form: an :class:`EntryData`, or its keyword fields
``time_step, time, view, attenuation, transmittance, depth_moment=None, optical_depth=None,
meta=None, ground_truth=None, encoding="float32", encoding_params=None`` (as keywords or as one
mapping), or a :class:`raf.Entry` read from another store (copied). ``StoreWriter`` and
``write_store`` also take a store-wide ``encoding`` and ``encoding_params``, applied to every
entry they are given (an entry already built in another encoding is re-encoded).

Every write also refreshes ``data.csv``, the store's Cinema (spec D) index, from the entries
``raf.json`` lists; ``raf.json`` is the authority and ``data.csv`` a derived view of it.

The package, one idea per module: :mod:`.payloads` (array checks), :mod:`.groundtruth`,
:mod:`.meta` (``meta.json``), :mod:`.layerfiles` (depth-layer folders), :mod:`.copying`
(entries copied from other stores), :mod:`.entrydata` (:class:`EntryData`), :mod:`.entrydir`
(one entry's directory), :mod:`.cinema` (``data.csv``), :mod:`.storewriter` (new stores),
:mod:`.append` (appends) and :mod:`.reencode` (:func:`encode`).
"""

from .append import append_entry
from .cinema import cinema_csv
from .entrydata import EntryData, entry_data
from .layerfiles import layer_prefix
from .meta import DERIVED_KEYS, RANGE_MODES
from .reencode import encode
from .storewriter import StoreWriter, write_store

__all__ = ["EntryData", "entry_data", "StoreWriter", "write_store", "append_entry", "encode",
           "cinema_csv", "layer_prefix", "DERIVED_KEYS", "RANGE_MODES"]
