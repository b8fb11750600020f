"""Copying a stored entry into another store: its fields, and its encoded files byte for byte
when neither the payloads nor their encoding change (so that a lossy entry loses no more)."""

from .. import encodings
from ..errors import RafError
from .meta import DERIVED_KEYS

#: The fields of an entry that hold (or shape) its payloads: changing one means encoding anew.
PAYLOAD_FIELDS = ("attenuation", "transmittance", "depth_moment", "optical_depth",
                  "optical_depth_moment1", "optical_depth_moment2", "layers", "layer_boundaries")


def from_entry(entry_class, entry, changes):
    """An ``entry_class`` (:class:`EntryData`) of the stored :class:`raf.Entry` ``entry``, with
    the fields in ``changes`` replaced (see :meth:`EntryData.from_entry`)."""
    params = stored_params(entry)
    fields = {
        "time_step": entry.time_step, "time": entry.time, "view": entry.view,
        "attenuation": entry.attenuation, "transmittance": entry.transmittance,
        "depth_moment": entry.depth_moment, "optical_depth": entry.optical_depth,
        "optical_depth_moment1": entry.optical_depth_moment1,
        "optical_depth_moment2": entry.optical_depth_moment2,
        "meta": {k: v for k, v in entry.meta.items() if k not in DERIVED_KEYS},
        "ground_truth": entry.ground_truth,
        "encoding": entry.encoding, "encoding_params": params,
    }
    if getattr(entry, "layers", None):
        fields["layers"] = entry.layers
        fields["layer_boundaries"] = entry.layer_boundaries
    verbatim = not any(k in changes for k in PAYLOAD_FIELDS)
    if verbatim and ("encoding" in changes or "encoding_params" in changes):
        where = "entry (time step %d, view %d)" % (entry.time_step, entry.view)
        enc = changes.get("encoding", entry.encoding) or "float32"
        wanted = (enc, encodings.check_params(enc, changes.get("encoding_params", params),
                                              entry.bins, where))
        verbatim = wanted == (entry.encoding, encodings.check_params(
            entry.encoding, params, entry.bins, where))
    fields.update(changes)
    return entry_class(**fields) if not verbatim else copy_of(entry_class, entry, fields)


def copy_of(entry_class, entry, fields):
    """An ``entry_class`` of ``fields`` whose encoded files are ``entry``'s own bytes."""
    if entry.encoding == "float32":  # lossless: encoding again gives the same bytes
        return entry_class(**fields)
    # Validate everything as float32 (which costs no copy), then take the stored files.
    data = entry_class(**dict(fields, encoding="float32", encoding_params=None))
    data.encoding = entry.encoding
    data.encoding_params = encodings.check_params(entry.encoding, fields["encoding_params"],
                                                  data.bins, data.where)
    records = {name: entry.meta["arrays"][name] for name in data.arrays}
    files = stored_files(entry, entry._files, data.where)
    layers = None
    if data.layers is not None:
        layers = [({name: entry.meta["depth_layers"]["arrays"][i][name]
                    for name in data.layers[i]},
                   stored_files(entry, layer._files, data.where))
                  for i, layer in enumerate(entry.layers)]
    data._encode((records, files), layers)
    return data


def stored_files(entry, payloads, where):
    """{relative name: bytes} of the files of ``payloads`` (name -> payload) of ``entry``."""
    files = {}
    for payload in payloads.values():
        for path in payload.paths:
            rel = path.relative_to(entry.path).as_posix()
            try:
                files[rel] = path.read_bytes()
            except OSError as exc:
                raise RafError("%s: cannot read %s: %s" % (where, path, exc)) from None
    return files


def stored_params(entry):
    """The encoding parameters of a stored entry that this package knows, or None.

    ``encoding_params`` is informative (the records in ``arrays`` are what a reader needs), so a
    store written elsewhere may hold other keys or none: those are dropped (defaults then), so
    that copying such an entry never fails on them.
    """
    if entry.encoding == "float32":
        return None
    known = {k: v for k, v in entry.encoding_params.items()
             if k in encodings.PARAMS[entry.encoding]}
    try:
        encodings.check_params(entry.encoding, known, entry.bins, str(entry.path))
    except RafError:
        return None
    return known
