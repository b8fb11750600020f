"""The ``meta.json`` of an entry to write: the keys the writer derives, and the checks of the
descriptive keys a caller gives (``docs/format.md``)."""

from collections.abc import Mapping

from .. import encodings, layout
from ..errors import RafError
from ..jsonio import to_plain
from ..version import __version__

#: Metadata keys the writer derives from the arguments; ``meta`` may repeat them only with the
#: same value (so a caller can pass metadata it got from the filter unchanged).
DERIVED_KEYS = ("format", "format_version", "time_step", "time", "view", "size", "bins",
                "channels", "row_order", "encoding", "encoding_params", "arrays",
                "ground_truth", "depth_layers")

#: The values ``meta["range_mode"]`` may take (``docs/format.md``).
RANGE_MODES = ("auto", "custom")


def check_known_meta(meta, where):
    """Type-check the format's descriptive keys that are present (they are not required, so that
    stores made outside the filter can be written too; the generator gives them all)."""
    layout.check_range(meta["range"], "range", where)
    if "array" in meta and not isinstance(meta["array"], str):
        raise RafError("%s: 'array' must be a string, got %r" % (where, meta["array"]))
    if "component" in meta:
        layout.check_component(meta["component"], where)
    if "range_mode" in meta and meta["range_mode"] not in RANGE_MODES:
        raise RafError("%s: 'range_mode' must be one of %s, got %r"
                       % (where, ", ".join(map(repr, RANGE_MODES)), meta["range_mode"]))
    if "camera" in meta:
        layout.check_camera(meta["camera"], where)
    if "opacity" in meta:
        layout.check_point_list(meta["opacity"], ("v", "a"), "opacity", where)
    if layout.MOMENT_ORIGIN in meta and not layout.is_number(meta[layout.MOMENT_ORIGIN]):
        raise RafError("%s: %r must be a finite number (the view depth the optical-depth "
                       "moments are measured from), got %r"
                       % (where, layout.MOMENT_ORIGIN, meta[layout.MOMENT_ORIGIN]))
    for key in ("sample_distance", "unit_distance"):
        if key in meta:
            layout.check_positive(meta[key], key, where)
    for key in ("timings", "source"):
        if key in meta and not isinstance(meta[key], dict):
            raise RafError("%s: %r must be an object, got %r" % (where, key, meta[key]))
    if "generator" in meta and not isinstance(meta["generator"], str):
        raise RafError("%s: 'generator' must be a string, got %r" % (where, meta["generator"]))


def build_meta(data, meta):
    """The ``meta.json`` of entry ``data`` (an :class:`EntryData` whose payloads are encoded):
    the derived keys, and the caller's ``meta``, which may repeat a derived key only with the
    value the writer derives."""
    where = data.where + ": meta"
    if meta is None:
        meta = {}
    if not isinstance(meta, Mapping):
        raise RafError("%s must be a dict, got %s" % (where, type(meta).__name__))
    user = to_plain(dict(meta), where)
    width, height = data.size
    derived = {
        "format": layout.ENTRY_FORMAT,
        "format_version": encodings.VERSIONS[data.encoding],
        "time_step": data.time_step, "time": data.time, "view": data.view,
        "size": [width, height], "bins": data.bins, "channels": list(data.channels),
        "row_order": layout.ROW_ORDER, "encoding": data.encoding,
        "arrays": data.records,
    }
    if data.encoding != "float32":
        derived["encoding_params"] = data.encoding_params
    if data.ground_truth is not None:
        derived["ground_truth"] = data.ground_truth.record()
    if data.layer_records is not None:
        derived["depth_layers"] = {"count": len(data.layer_records), "depth": "view",
                                   "boundaries": list(data.layer_boundaries),
                                   "arrays": data.layer_records}
    for key in DERIVED_KEYS:
        if key not in user:
            continue
        if key == "ground_truth":
            raise RafError("%s: give the ground truth as the ground_truth argument, "
                           "not as a meta key" % where)
        if user[key] != to_plain(derived[key], where):
            raise RafError("%s: %r is %r, but the writer derives %r from the arguments; "
                           "leave it out" % (where, key, user[key], derived[key]))
    layout.require_keys(user, ("range",), where)
    if "optical_depth_moments" in data.channels:
        layout.require_keys(user, (layout.MOMENT_ORIGIN,), where)
    check_known_meta(user, where)
    out = {k: derived[k] for k in ("format", "format_version", "time_step", "time", "view")}
    out.update((k, v) for k, v in user.items() if k not in DERIVED_KEYS)
    out.setdefault("generator", "raf-python %s" % __version__)
    out.update((k, derived[k]) for k in DERIVED_KEYS if k in derived and k not in out)
    return out
