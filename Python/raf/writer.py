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
"""

import contextlib
import copy
import csv
import io
import math
import os
import secrets
import shutil
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from . import atomic, depthlayers, encodings, layout, partials
from .errors import RafError
from .image import to_rgb8, to_uint8
from .jsonio import to_json, to_plain
from .png import encode_png, read_png
from .reconstruction import composite
from .store import Entry, Store, read_index
from .version import __version__

#: Metadata keys the writer derives from the arguments; ``meta`` may repeat them only with the
#: same value (so a caller can pass metadata it got from the filter unchanged).
DERIVED_KEYS = ("format", "format_version", "time_step", "time", "view", "size", "bins",
                "channels", "row_order", "encoding", "encoding_params", "arrays",
                "ground_truth", "depth_layers")

#: The values ``meta["range_mode"]`` may take (``docs/format.md``).
RANGE_MODES = ("auto", "custom")

#: Rows per block when scanning a payload for non-finite values, to bound scratch memory.
_ROWS = 64


def _token():
    return secrets.token_hex(6)


def _payload(value, name, where, shape=None, ndim=None):
    """``value`` as a C-contiguous little-endian float32 array, shape-checked."""
    if value is None:
        raise RafError("%s: %r is required" % (where, name))
    a = np.asarray(value)
    if a.dtype.kind not in "fiu":
        raise RafError("%s: %r must hold real numbers, got dtype %s" % (where, name, a.dtype))
    if ndim is not None and a.ndim != ndim:
        raise RafError("%s: %r must have %d dimensions, got shape %r"
                       % (where, name, ndim, a.shape))
    if shape is not None and a.shape != tuple(shape):
        raise RafError("%s: %r must have shape %r (from attenuation's (H, W, N)), got %r"
                       % (where, name, tuple(shape), a.shape))
    if any(n == 0 for n in a.shape):
        raise RafError("%s: %r is empty (shape %r)" % (where, name, a.shape))
    with np.errstate(over="ignore"):
        return np.ascontiguousarray(a, dtype=layout.DTYPE)


def _check_values(a, name, where, allow_posinf=False):
    """Refuse NaN and infinities (``+inf`` is allowed in optical depth: opacity 1, item 3)."""
    flat = a.reshape(a.shape[0], -1)
    for start in range(0, flat.shape[0], _ROWS):
        block = flat[start:start + _ROWS]
        bad = ~np.isfinite(block)
        if allow_posinf:
            bad &= ~np.isposinf(block)
        if bad.any():
            row = start + int(np.argmax(bad.any(axis=1)))
            raise RafError("%s: %r holds %s (first in row %d)"
                           % (where, name, "NaN or -inf" if allow_posinf
                              else "NaN, infinity or values beyond float32's range", row))


def _field(obj, key, default=None):
    """``obj[key]`` for a mapping, ``obj.key`` otherwise (a :class:`raf.GroundTruth`, say)."""
    if isinstance(obj, Mapping):
        return obj.get(key, default)
    return getattr(obj, key, default)


class GroundTruthData:
    """The validated ground truth of an entry to write (see :class:`EntryData`)."""

    _REQUIRED = ("rgb", "transmittance", "color", "opacity", "background")

    def __init__(self, spec, width, height, where):
        where = "%s: ground_truth" % where
        missing = [k for k in self._REQUIRED if _field(spec, k) is None]
        if missing:
            raise RafError("%s: missing %s" % (where, ", ".join(map(repr, missing))))
        self.rgb = _payload(_field(spec, "rgb"), "rgb", where, (height, width, 3))
        self.transmittance = _payload(_field(spec, "transmittance"), "transmittance", where,
                                      (height, width))
        _check_values(self.rgb, "rgb", where)
        _check_values(self.transmittance, "transmittance", where)
        plain = {k: to_plain(_field(spec, k), "%s: %r" % (where, k))
                 for k in ("color", "opacity", "background")}
        self.color = layout.check_point_list(plain["color"], ("v", "r", "g", "b"), "color", where)
        self.opacity = layout.check_point_list(plain["opacity"], ("v", "a"), "opacity", where)
        self.background = list(layout.check_color(plain["background"], "background", where))
        # Optional opacity modulation the DVR was rendered with (one factor per bin, >= 0).
        scale = _field(spec, "opacity_scale")
        self.opacity_scale = None
        if scale is not None:
            scale = [float(x) for x in to_plain(scale, where)]
            if not all(math.isfinite(x) and x >= 0 for x in scale):
                raise RafError("%s: 'opacity_scale' factors must be finite and >= 0" % where)
            self.opacity_scale = scale
        png = _field(spec, "png", True)
        if png is True:
            image = to_uint8(composite(self.rgb, self.transmittance, self.background))
        elif png is False or png is None:
            image = None
        else:
            if isinstance(png, (str, os.PathLike)):
                png = read_png(png)
            image = to_rgb8(png, "%s: png" % where)
            if image.shape != (height, width, 3):
                raise RafError("%s: 'png' image must be %dx%d, got %dx%d"
                               % (where, width, height, image.shape[1], image.shape[0]))
        self.png = None if image is None else encode_png(image)

    def record(self):
        """The ``ground_truth`` object of ``meta.json``."""
        arrays = {name: {"file": layout.GROUND_TRUTH_FILES[name], "dtype": layout.DTYPE,
                         "shape": list(getattr(self, name).shape)}
                  for name in layout.GROUND_TRUTH_FILES}
        doc = {"arrays": arrays}
        if self.png is not None:
            doc["png"] = layout.GROUND_TRUTH_PNG
        doc.update(color=self.color, opacity=self.opacity, background=self.background)
        if self.opacity_scale is not None:
            doc["opacity_scale"] = self.opacity_scale
        return doc


def _check_known_meta(meta, where):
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
    for key in ("sample_distance", "unit_distance"):
        if key in meta:
            layout.check_positive(meta[key], key, where)
    for key in ("timings", "source"):
        if key in meta and not isinstance(meta[key], dict):
            raise RafError("%s: %r must be an object, got %r" % (where, key, meta[key]))
    if "generator" in meta and not isinstance(meta["generator"], str):
        raise RafError("%s: 'generator' must be a string, got %r" % (where, meta["generator"]))


class EntryData:
    """One entry to write, validated on construction so that writing cannot fail halfway on bad
    data.

    Keyword arguments (arrays: any real dtype, converted to float32; row 0 = top of the image):

    ``time_step`` (int >= 0), ``time`` (finite float), ``view`` (int >= 0)
        Which entry this is; together they name its directory ``t{time_step:06d}_v{view:03d}``.
    ``attenuation``
        F, shape (H, W, N) with 1 <= N <= 256; it fixes the size and bin count of the entry.
    ``transmittance``
        T, shape (H, W).
    ``depth_moment``, ``optical_depth``
        Optional channels D and Tau, shape (H, W, N); present ones are listed in ``channels``.
        Tau may hold +inf (a sample of opacity 1); every other array must be finite.
    ``meta``
        A dict of the other ``meta.json`` keys of ``docs/format.md``. ``range`` ([s0, s1],
        s0 < s1) is required; ``array``, ``component``, ``range_mode``, ``camera``,
        ``opacity``, ``sample_distance``, ``unit_distance``, ``timings``, ``source`` and
        ``generator`` (default ``"raf-python <version>"``) are type-checked when present, and
        any other key is written as given. numpy values are accepted; NaN and infinity are not
        (strict JSON). Keys the writer derives (``DERIVED_KEYS``: ``size``, ``bins``,
        ``channels``, ``arrays``, ...) may appear only with the value the writer would give.
    ``ground_truth``
        Optional DVR image, a mapping (or an object with these attributes, e.g. a
        :class:`raf.GroundTruth`): ``rgb`` premultiplied (H, W, 3), ``transmittance`` (H, W),
        ``color`` [[v, r, g, b], ...], ``opacity`` [[v, a], ...], ``background`` [r, g, b]
        (colours in 0..1), and ``png``: True (default: write ``rgb + T * background`` as
        8-bit ``ground_truth.png``), False (no PNG), or an (H, W, 3) image or PNG path to store
        instead. The ground-truth arrays are float32 in every encoding (they are the reference
        the compact encodings are measured against).
    ``encoding``, ``encoding_params``
        How the payloads are stored: ``"float32"`` (default, lossless), ``"png16"``,
        ``"png8"``, ``"gmm"``, ``"gmm-fixed"`` or ``"kde"`` (``raf.encodings``), with that
        encoding's parameters as a dict (``{"estimates": 8, "bandwidth": 1.0}`` for kde,
        ``{"components": 4}`` for gmm, ...). They are validated here, and the payloads are
        encoded here, so that writing has nothing left that can fail on the data.
    """

    def __init__(self, *, time_step, time, view, attenuation=None, transmittance=None,
                 depth_moment=None, optical_depth=None, meta=None, ground_truth=None,
                 encoding="float32", encoding_params=None, layers=None, layer_boundaries=None):
        where = "entry (time step %r, view %r)" % (time_step, view)
        self.where = where
        if layers is not None:
            layers = list(layers)
            if len(layers) == 1 and attenuation is None:
                one = layers[0]
                attenuation, transmittance, depth_moment, optical_depth = (
                    _field(one, n) for n in depthlayers.ARRAYS)
                layers = None
            elif attenuation is None and transmittance is None:
                first = _payload(_field(layers[0], "attenuation"), "attenuation",
                                 "%s: layers[0]" % where, ndim=3)
                for i, layer in enumerate(layers):
                    for name in depthlayers.ARRAYS:
                        value = _field(layer, name)
                        if value is not None or name in layout.REQUIRED_PAYLOADS:
                            lwhere = "%s: layers[%d]" % (where, i)
                            a = _payload(value, name, lwhere, first.shape[:2]
                                         if name == "transmittance" else first.shape)
                            _check_values(a, name, lwhere, name == "optical_depth")
                composed = depthlayers.compose(layers)
                attenuation, transmittance, depth_moment, optical_depth = (
                    composed[n] for n in depthlayers.ARRAYS)
        self.time_step = layout.check_int(time_step, "time_step", where)
        self.view = layout.check_int(view, "view", where)
        if not layout.is_number(time):
            raise RafError("%s: 'time' must be a finite number, got %r" % (where, time))
        self.time = float(time)

        f = _payload(attenuation, "attenuation", where, ndim=3)
        height, width, bins = f.shape
        if bins > layout.MAX_BINS:
            raise RafError("%s: 'attenuation' has %d bins; at most %d are allowed"
                           % (where, bins, layout.MAX_BINS))
        if encoding is None:
            encoding = "float32"
        self.encoding = encoding
        self.encoding_params = encodings.check_params(encoding, encoding_params, bins, where)
        self.arrays = {"attenuation": f,
                       "transmittance": _payload(transmittance, "transmittance", where,
                                                 (height, width))}
        for name, value in (("depth_moment", depth_moment), ("optical_depth", optical_depth)):
            if value is not None:
                self.arrays[name] = _payload(value, name, where, (height, width, bins))
        for name, a in self.arrays.items():
            _check_values(a, name, where, allow_posinf=(name == "optical_depth"))
        self.channels = [c for c in layout.CHANNELS if c in self.arrays]
        self.size = (width, height)
        self.bins = bins
        self.ground_truth = (None if ground_truth is None
                             else GroundTruthData(ground_truth, width, height, where))
        self.layers, self.layer_boundaries = None, None
        if layers is not None:
            self._check_layers(layers, layer_boundaries)
        elif layer_boundaries is not None:
            raise RafError("%s: layer_boundaries given without layers" % where)
        self._user_meta = meta
        self._encode()

    def _check_layers(self, layers, boundaries):
        """Validate the depth layers (``docs/format.md``, "Depth layers") into ``self.layers``:
        one dict of float32 arrays per layer, with the entry's shapes and channels."""
        where = "%s: layers" % self.where
        count = len(layers)
        if not 2 <= count <= depthlayers.MAX_LAYERS:
            raise RafError("%s: %d layers given; a layered entry has 2..%d (one layer is a "
                           "plain entry)" % (where, count, depthlayers.MAX_LAYERS))
        if boundaries is None:
            raise RafError("%s: layer_boundaries (the %d view depths bounding the layers) are "
                           "required" % (where, count + 1))
        self.layer_boundaries = depthlayers.check_boundaries(
            [float(b) for b in to_plain(list(boundaries), where)], count, where)
        height, width = self.size[1], self.size[0]
        out = []
        for i, layer in enumerate(layers):
            lwhere = "%s[%d]" % (where, i)
            arrays = {}
            for name in depthlayers.ARRAYS:
                value = _field(layer, name)
                if name in layout.CHANNELS and name not in self.channels:
                    if value is not None:
                        raise RafError("%s: holds %r, which the entry's channels (%s) do not"
                                       % (lwhere, name, ", ".join(self.channels) or "none"))
                    continue
                shape = (height, width) if name == "transmittance" else (height, width, self.bins)
                arrays[name] = _payload(value, name, lwhere, shape)
                _check_values(arrays[name], name, lwhere, allow_posinf=(name == "optical_depth"))
            out.append(arrays)
        self.layers = out

    def _encode(self, copied=None, copied_layers=None):
        """Encode the arrays (or take ``copied`` = (records, files) verbatim, and
        ``copied_layers`` = one (records, files) per layer) and build ``meta``."""
        if copied is None:
            copied = encodings.encode_arrays(self.arrays, self.encoding, self.encoding_params,
                                             self.where)
        self.records, self.files = copied
        self.files = dict(self.files)
        self.layer_records = None
        if self.layers is not None:
            self.layer_records = []
            for i, arrays in enumerate(self.layers):
                if copied_layers is not None:
                    records, files = copied_layers[i]
                else:
                    records, files = encodings.encode_arrays(
                        arrays, self.encoding, self.encoding_params,
                        "%s: layer %d" % (self.where, i))
                    prefix = layer_prefix(i)
                    records = {n: _prefixed(r, prefix) for n, r in records.items()}
                    files = {prefix + f: b for f, b in files.items()}
                self.layer_records.append(records)
                self.files.update(files)
        self.meta = self._build_meta(self._user_meta)

    def with_encoding(self, encoding, encoding_params=None):
        """This entry in another encoding (a new :class:`EntryData`; ``self`` is unchanged)."""
        encoding = "float32" if encoding is None else encoding
        params = encodings.check_params(encoding, encoding_params, self.bins, self.where)
        if (encoding, params) == (self.encoding, self.encoding_params):
            return self
        other = copy.copy(self)
        other.encoding, other.encoding_params = encoding, params
        other._encode()
        return other

    @classmethod
    def from_entry(cls, entry, **changes):
        """The data of a stored :class:`raf.Entry`, to copy it into another store; keyword
        ``changes`` replace fields (e.g. ``view=2``, ``meta=...``, ``encoding="png8"``).

        The copy keeps the entry's encoding unless ``changes`` give another. When the payloads
        and their encoding are unchanged, the encoded files are copied byte for byte (after
        decoding them once, which validates them), so that copying a lossy entry does not
        lose more: re-fitting a kde's reconstruction would smooth it a second time.
        """
        params = _stored_params(entry)
        fields = {
            "time_step": entry.time_step, "time": entry.time, "view": entry.view,
            "attenuation": entry.attenuation, "transmittance": entry.transmittance,
            "depth_moment": entry.depth_moment, "optical_depth": entry.optical_depth,
            "meta": {k: v for k, v in entry.meta.items() if k not in DERIVED_KEYS},
            "ground_truth": entry.ground_truth,
            "encoding": entry.encoding, "encoding_params": params,
        }
        if getattr(entry, "layers", None):
            fields["layers"] = entry.layers
            fields["layer_boundaries"] = entry.layer_boundaries
        payload_keys = ("attenuation", "transmittance", "depth_moment", "optical_depth",
                        "layers", "layer_boundaries")
        verbatim = not any(k in changes for k in payload_keys)
        if verbatim and ("encoding" in changes or "encoding_params" in changes):
            where = "entry (time step %d, view %d)" % (entry.time_step, entry.view)
            enc = changes.get("encoding", entry.encoding) or "float32"
            wanted = (enc, encodings.check_params(enc, changes.get("encoding_params", params),
                                                  entry.bins, where))
            verbatim = wanted == (entry.encoding, encodings.check_params(
                entry.encoding, params, entry.bins, where))
        fields.update(changes)
        data = cls(**fields) if not verbatim else cls._copy_of(entry, fields)
        return data

    @classmethod
    def _copy_of(cls, entry, fields):
        """An EntryData of ``fields`` whose encoded files are ``entry``'s own bytes."""
        if entry.encoding == "float32":  # lossless: encoding again gives the same bytes
            return cls(**fields)
        # Validate everything as float32 (which costs no copy), then take the stored files.
        data = cls(**dict(fields, encoding="float32", encoding_params=None))
        data.encoding = entry.encoding
        data.encoding_params = encodings.check_params(entry.encoding, fields["encoding_params"],
                                                      data.bins, data.where)
        records = {name: entry.meta["arrays"][name] for name in data.arrays}
        files = _stored_files(entry, entry._files, data.where)
        layers = None
        if data.layers is not None:
            layers = [({name: entry.meta["depth_layers"]["arrays"][i][name]
                        for name in data.layers[i]},
                       _stored_files(entry, layer._files, data.where))
                      for i, layer in enumerate(entry.layers)]
        data._encode((records, files), layers)
        return data

    @property
    def dirname(self):
        """The entry's directory name in a store."""
        return layout.entry_dirname(self.time_step, self.view)

    def record(self):
        """The entry's record in ``raf.json``."""
        return {"time_step": self.time_step, "time": self.time, "view": self.view,
                "path": self.dirname}

    def _build_meta(self, meta):
        where = self.where + ": meta"
        if meta is None:
            meta = {}
        if not isinstance(meta, Mapping):
            raise RafError("%s must be a dict, got %s" % (where, type(meta).__name__))
        user = to_plain(dict(meta), where)
        width, height = self.size
        derived = {
            "format": layout.ENTRY_FORMAT,
            "format_version": encodings.VERSIONS[self.encoding],
            "time_step": self.time_step, "time": self.time, "view": self.view,
            "size": [width, height], "bins": self.bins, "channels": list(self.channels),
            "row_order": layout.ROW_ORDER, "encoding": self.encoding,
            "arrays": self.records,
        }
        if self.encoding != "float32":
            derived["encoding_params"] = self.encoding_params
        if self.ground_truth is not None:
            derived["ground_truth"] = self.ground_truth.record()
        if self.layer_records is not None:
            derived["depth_layers"] = {"count": len(self.layer_records), "depth": "view",
                                       "boundaries": list(self.layer_boundaries),
                                       "arrays": self.layer_records}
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
        _check_known_meta(user, where)
        out = {k: derived[k] for k in ("format", "format_version", "time_step", "time", "view")}
        out.update((k, v) for k, v in user.items() if k not in DERIVED_KEYS)
        out.setdefault("generator", "raf-python %s" % __version__)
        out.update((k, derived[k]) for k in DERIVED_KEYS if k in derived and k not in out)
        return out


def layer_prefix(index):
    """The folder of depth layer ``index`` inside an entry (``docs/format.md``)."""
    return "layer_%02d/" % index


def _prefixed(record, prefix):
    """A copy of an array record with every file name in it (``file``, ``files``, ``count``, at
    any depth) under ``prefix``."""
    out = {}
    for key, value in record.items():
        if key in ("file", "count") and isinstance(value, str):
            out[key] = prefix + value
        elif key == "files" and isinstance(value, list):
            out[key] = [prefix + v for v in value]
        elif isinstance(value, dict):
            out[key] = _prefixed(value, prefix)
        else:
            out[key] = value
    return out


def _stored_files(entry, payloads, where):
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


def _stored_params(entry):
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


def entry_data(entry=None, /, *, store_encoding=None, store_params=None, **fields):
    """Normalise the ways an entry can be given (see the module docstring) to :class:`EntryData`.

    ``store_encoding`` / ``store_params`` (from :class:`StoreWriter`) override the entry's own
    encoding when given; an :class:`EntryData` in another encoding is re-encoded.
    """
    if store_encoding is not None:
        if "encoding" in fields or "encoding_params" in fields:
            raise RafError("give the encoding either to the store writer or to the entry, "
                           "not both")
        if not isinstance(entry, EntryData):
            data = entry_data(entry, **fields, encoding=store_encoding,
                              encoding_params=store_params)
            return data
        if fields:
            raise RafError("give either an EntryData or keyword fields, not both (got %s)"
                           % ", ".join(sorted(fields)))
        return entry.with_encoding(store_encoding, store_params)
    if isinstance(entry, EntryData):
        if fields:
            raise RafError("give either an EntryData or keyword fields, not both (got %s)"
                           % ", ".join(sorted(fields)))
        return entry
    if isinstance(entry, Entry):
        return EntryData.from_entry(entry, **fields)
    if isinstance(entry, Mapping):
        fields = {**entry, **fields}
    elif entry is not None:
        raise RafError("an entry must be an EntryData, a raf.Entry or a mapping of fields, got %s"
                       % type(entry).__name__)
    try:
        return EntryData(**fields)
    except TypeError as exc:  # a missing or unknown field name
        raise RafError("entry fields: %s" % exc) from None


def _bytes(a):
    """The bytes of a C-contiguous array, without a copy."""
    return memoryview(a.reshape(-1).view(np.uint8))


def _write_new_file(path, data):
    """Create ``path`` (it must not exist) holding the bytes-like ``data``, flushed to disk."""
    with open(path, "xb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def _write_entry_dir(parent, data):
    """Write entry ``data`` into ``parent`` as ``parent/<dirname>``, atomically.

    The files go into ``.<dirname>.partial-<random>`` first, ``meta.json`` last, and the
    directory is renamed only when every file is on disk. Returns the final path.
    """
    final = parent / data.dirname
    tmp = parent / (".%s.partial-%s" % (data.dirname, _token()))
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
            _write_new_file(target, content)
        gt = data.ground_truth
        if gt is not None:
            for name, filename in layout.GROUND_TRUTH_FILES.items():
                _write_new_file(tmp / filename, _bytes(getattr(gt, name)))
            if gt.png is not None:
                _write_new_file(tmp / layout.GROUND_TRUTH_PNG, gt.png)
        _write_new_file(tmp / layout.META_FILE, to_json(data.meta, data.where).encode("utf-8"))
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


def _index_json(records, base=None):
    doc = dict(base) if base else {}
    doc.update(format=layout.STORE_FORMAT, format_version=layout.FORMAT_VERSION)
    doc["entries"] = sorted(records, key=lambda r: (r["time_step"], r["view"]))
    return to_json(doc, layout.INDEX_FILE).encode("utf-8")


def _is_store(path):
    return path.is_dir() and (path / layout.INDEX_FILE).is_file()


def _check_target(path, overwrite):
    """Refuse a target that is not a store (never replaced) or a store without ``overwrite``."""
    if not (path.exists() or path.is_symlink()):
        return
    if not _is_store(path):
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
        _check_target(self.path, overwrite)
        parent = self.path.parent
        if not parent.is_dir():
            raise RafError("%s: cannot create the store, directory %s does not exist"
                           % (self.path, parent))
        partials.remove_stale(parent, self.path.name)  # leftovers of killed writers
        self._tmp = parent / (".%s.partial-%s" % (self.path.name, _token()))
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
        _write_entry_dir(self._tmp, data)
        self._records[key] = data.record()
        return data.dirname

    def commit(self):
        """Write ``raf.json``, publish the store at ``path``; return it as a :class:`raf.Store`."""
        self._require_open()
        try:
            _check_target(self.path, self.overwrite)
            atomic.write_file(self._tmp / layout.INDEX_FILE,
                              lambda f: f.write(_index_json(self._records.values())))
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
            old = self.path.parent / (".%s.old-%s" % (self.path.name, _token()))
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
            if not _is_store(path):  # not merely created by someone else meanwhile
                raise
    if not _is_store(path):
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
        final = _write_entry_dir(path, data)
        try:
            index = _index_json(records + [data.record()], base=doc)
            atomic.write_file(path / layout.INDEX_FILE, lambda f: f.write(index))
        except BaseException:
            shutil.rmtree(final, ignore_errors=True)
            raise
        # After the index: data.csv is derived from raf.json, and a crash between the two
        # replacements leaves it one entry behind until the next write, never ahead.
        csv_text = cinema_csv(records + [data.record()], path)
        atomic.write_file(path / layout.CINEMA_FILE, lambda f: f.write(csv_text))
    return Entry(final)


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
    from .store import open as open_store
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
