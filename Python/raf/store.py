"""Reading RAF stores and entries (``docs/format.md``), in every encoding.

Opening validates everything that can be checked without reading the payloads: format and
version, encoding, required keys, shapes against ``size`` and ``bins``, the exact byte size of
every float32 file, and the header (size, bit depth, gray) of every PNG plane. The arrays
themselves are read and decoded on first use only, because a time series of 1024^2 x 64
entries is gigabytes; decoding checks the rest (CRCs, compressed data, component counts, NaN)
and raises :class:`~raf.RafError` naming the file and the entry. Whatever the encoding, an
entry's arrays are float32 of the documented shape.

Reading is lenient where the format allows it (unknown keys are ignored, descriptive keys such
as ``camera`` are not required); :mod:`raf.writer` is the strict side.
"""

import contextlib
from functools import cached_property
from pathlib import Path

import numpy as np

from . import encodings, layout, storefiles
from .errors import RafError
from .jsonio import read_store_json
from .reconstruction import composite
from .tf import bin_centers, bin_edges


def open(path):  # noqa: A001 - the package's public name, used as ``raf.open``
    """Open a store or a single entry.

    ``path`` is a store directory (holding ``raf.json``), an entry directory (holding
    ``meta.json``), or the path of either file. Returns a :class:`Store` or an :class:`Entry`.
    Raises :class:`~raf.RafError` naming the offending file when anything does not validate;
    no other exception escapes (the reader contract, ``docs/format.md``).
    """
    with guard(path):
        return _open(path)


@contextlib.contextmanager
def guard(where):
    """Turn what hostile input can still provoke below the checks (a claimed size beyond this
    machine's memory, an OS error, deep recursion) into a :class:`RafError` naming ``where``."""
    try:
        yield
    except RafError:
        raise
    except MemoryError:
        raise RafError("%s: not enough memory to read it" % where) from None
    except RecursionError:
        raise RafError("%s: nested too deeply to read" % where) from None
    except (OSError, ValueError, OverflowError) as exc:
        raise RafError("%s: cannot read it: %s" % (where, getattr(exc, "strerror", None) or exc)) \
            from None


def _open(path):
    p = Path(path)
    if "\0" in str(path):
        raise RafError("%r: not a path (it holds a NUL character)" % str(path))
    if p.is_file():
        if p.name == layout.INDEX_FILE:
            return Store(p.parent)
        if p.name == layout.META_FILE:
            return Entry(p.parent)
        raise RafError("%s: not a RAF store or entry (expected a directory, %s or %s)"
                       % (p, layout.INDEX_FILE, layout.META_FILE))
    if p.is_dir():
        if (p / layout.INDEX_FILE).is_file():
            return Store(p)
        if (p / layout.META_FILE).is_file():
            return Entry(p)
        raise RafError("%s: holds neither %s (a store) nor %s (an entry)"
                       % (p, layout.INDEX_FILE, layout.META_FILE))
    raise RafError("%s: no such file or directory" % p)


def read_index(directory):
    """Read and validate ``raf.json`` of the store at ``directory`` without opening any entry.

    Returns ``(doc, records)``: the whole document and its ``entries`` list, each record checked
    for ``time_step``, ``view``, ``time`` and a safe ``path``, and no (time_step, view) twice.
    The writer uses this too, so that appending to a store never needs to read every entry.
    """
    index_path = Path(directory) / layout.INDEX_FILE
    where = str(index_path)
    doc = read_store_json(directory, layout.INDEX_FILE)
    layout.check_format(doc, layout.STORE_FORMAT, where)
    layout.require_keys(doc, ("entries",), where)
    records = doc["entries"]
    if not isinstance(records, list):
        raise RafError("%s: 'entries' must be a list, got %r" % (where, records))
    seen = set()
    for i, record in enumerate(records):
        rwhere = "%s: entries[%d]" % (where, i)
        if not isinstance(record, dict):
            raise RafError("%s must be an object, got %r" % (rwhere, record))
        layout.require_keys(record, ("time_step", "view", "path"), rwhere)
        key = (layout.check_int(record["time_step"], "time_step", rwhere),
               layout.check_int(record["view"], "view", rwhere))
        if "time" in record and not layout.is_number(record["time"]):
            raise RafError("%s: 'time' must be a finite number, got %r" % (rwhere, record["time"]))
        layout.plain_relative(record["path"], "path", rwhere)
        if key in seen:
            raise RafError("%s: time step %d, view %d is listed twice" % (where, *key))
        seen.add(key)
    return doc, records


def _array_file(directory, arrays, name, shape, where):
    """Check float32 record ``arrays[name]`` against ``shape`` and the file on disk; return a
    payload whose ``load()`` reads it (ground-truth arrays are float32 in every version)."""
    spec = arrays.get(name)
    if not isinstance(spec, dict):
        raise RafError("%s: %r must be an object with file, dtype and shape, got %r"
                       % (where, "arrays.%s" % name, spec))
    layout.require_keys(spec, ("file", "dtype", "shape"), "%s: arrays.%s" % (where, name))
    if spec.get("encoding", "float32") != "float32":
        raise RafError("%s: arrays.%s: ground-truth arrays are float32, got encoding %r"
                       % (where, name, spec.get("encoding")))
    return encodings.open_array(directory, dict(spec, encoding="float32"), shape, name, where,
                                layout.ENCODED_VERSION)


def _load(payload):
    """Decode a payload; read-only, because the entry caches and shares it."""
    with guard(payload.where):
        data = payload.load()
    data.flags.writeable = False
    return data


class GroundTruth:
    """The DVR image stored beside an entry (``meta.json`` key ``ground_truth``).

    ``rgb`` (H, W, 3) is premultiplied colour and ``transmittance`` (H, W) what the rays left,
    both float32 and loaded on first use; ``color`` ([v, r, g, b] points), ``opacity`` ([v, a]
    points) and ``background`` (r, g, b) are what it was rendered with; ``png`` is the path of
    the 8-bit image composited over ``background``, or None.
    """

    def __init__(self, directory, spec, width, height, where):
        where = "%s: ground_truth" % where
        if not isinstance(spec, dict):
            raise RafError("%s must be an object, got %r" % (where, spec))
        layout.require_keys(spec, ("arrays", "color", "opacity", "background"), where)
        arrays = spec["arrays"]
        if not isinstance(arrays, dict):
            raise RafError("%s: 'arrays' must be an object, got %r" % (where, arrays))
        self._files = {}
        for name in layout.GROUND_TRUTH_FILES:
            shape = layout.ground_truth_shape(name, width, height)
            self._files[name] = _array_file(directory, arrays, name, shape, where)
        self.color = layout.check_point_list(spec["color"], ("v", "r", "g", "b"), "color", where)
        self.opacity = layout.check_point_list(spec["opacity"], ("v", "a"), "opacity", where)
        self.background = layout.check_color(spec["background"], "background", where)
        #: Per-bin opacity factors the DVR was rendered with, or None (no modulation).
        self.opacity_scale = spec.get("opacity_scale")
        png = spec.get("png")
        self.png = None
        if png is not None:
            self.png = directory / layout.plain_relative(png, "png", where)
            storefiles.size(directory, png, where)

    def __repr__(self):
        return "<raf.GroundTruth background=%r png=%s>" % (self.background, self.png)

    @cached_property
    def rgb(self):
        """Premultiplied DVR colour, (H, W, 3) float32."""
        return _load(self._files["rgb"])

    @cached_property
    def transmittance(self):
        """DVR transmittance, (H, W) float32."""
        return _load(self._files["transmittance"])

    def composite(self, background=None):
        """The DVR image ``rgb + T * background`` (default: the stored background), float64."""
        return composite(self.rgb, self.transmittance,
                         self.background if background is None else background)


class _ChannelArrays:
    """The RAF arrays of an entry or of one of its depth layers, each decoded on first use by the
    class's ``_channel(name)`` (None for an optional channel it does not hold)."""

    @cached_property
    def attenuation(self):
        """F, (H, W, N) float32; row 0 is the top of the image."""
        return self._channel("attenuation")

    @cached_property
    def transmittance(self):
        """T, (H, W) float32."""
        return self._channel("transmittance")

    @cached_property
    def depth_moment(self):
        """D, (H, W, N) float32, or None when the entry does not hold it."""
        return self._channel("depth_moment")

    @cached_property
    def optical_depth(self):
        """Tau, (H, W, N) float32, or None when the entry does not hold it."""
        return self._channel("optical_depth")

    @cached_property
    def optical_depth_moment1(self):
        """M1 = sum over the bin's samples of tau_i w_i (w_i the sample's view depth minus the
        entry's ``moment_origin``), (H, W, N) float32 (+inf where Tau is), or None."""
        return self._channel("optical_depth_moment1")

    @cached_property
    def optical_depth_moment2(self):
        """M2 = sum of tau_i w_i^2, (H, W, N) float32 (+inf where Tau is), or None."""
        return self._channel("optical_depth_moment2")


class Entry(_ChannelArrays):
    """One (time step, view) of a store: the RAF of one image, and its metadata.

    Attributes: ``path`` (the entry directory), ``meta`` (``meta.json`` as a dict),
    ``time_step``, ``time``, ``view``, ``size`` (W, H), ``bins`` (N), ``range`` (s0, s1),
    ``channels`` (optional channels present), ``encoding`` (``"float32"``, ``"png16"``, ...),
    ``encoding_params`` (dict, empty for float32), ``ground_truth`` (:class:`GroundTruth` or
    None). The arrays ``attenuation``, ``transmittance``, ``depth_moment``, ``optical_depth``,
    ``optical_depth_moment1``, ``optical_depth_moment2`` are read-only float32 arrays with row 0
    at the top, decoded on first access whatever the encoding; ``moment_origin`` is the view
    depth the moments are measured from (None without them).
    """

    _REQUIRED = ("time_step", "time", "view", "size", "bins", "range", "row_order", "encoding",
                 "arrays")

    def __init__(self, path):
        self.path = Path(path)
        meta_path = self.path / layout.META_FILE
        where = str(meta_path)
        self.meta = read_store_json(self.path, layout.META_FILE)
        version = layout.check_format(self.meta, layout.ENTRY_FORMAT, where,
                                      layout.ENTRY_VERSIONS)
        layout.require_keys(self.meta, self._REQUIRED, where)
        meta = self.meta
        self.time_step = layout.check_int(meta["time_step"], "time_step", where)
        self.view = layout.check_int(meta["view"], "view", where)
        if not layout.is_number(meta["time"]):
            raise RafError("%s: 'time' must be a finite number, got %r" % (where, meta["time"]))
        self.time = float(meta["time"])
        where = "%s (entry time step %d, view %d)" % (meta_path, self.time_step, self.view)
        if meta["row_order"] != layout.ROW_ORDER:
            raise RafError("%s: 'row_order' must be %r, got %r"
                           % (where, layout.ROW_ORDER, meta["row_order"]))
        self.encoding = meta["encoding"]
        if self.encoding not in encodings.ENCODINGS:
            raise RafError("%s: unknown encoding %r; this raf package reads %s"
                           % (where, self.encoding, ", ".join(encodings.ENCODINGS)))
        if encodings.VERSIONS[self.encoding] > version:
            raise RafError("%s: encoding %r needs format_version %d, the entry says %d"
                           % (where, self.encoding, encodings.VERSIONS[self.encoding], version))
        params = meta.get("encoding_params", {})
        if not isinstance(params, dict):
            raise RafError("%s: 'encoding_params' must be an object, got %r" % (where, params))
        self.encoding_params = params
        width, height, self.bins, self.range = layout.check_geometry(meta, where)
        self.size = (width, height)
        arrays = meta["arrays"]
        if not isinstance(arrays, dict):
            raise RafError("%s: 'arrays' must be an object, got %r" % (where, arrays))
        self.channels = layout.check_channels(meta.get("channels", []), where)
        self.moment_origin = None
        if "optical_depth_moments" in self.channels:
            origin = meta.get(layout.MOMENT_ORIGIN)
            if not layout.is_number(origin):
                raise RafError("%s: %r must be a finite number (the view depth the moments' "
                               "positions are measured from), got %r"
                               % (where, layout.MOMENT_ORIGIN, origin))
            #: View depth from which the positions of the moments M1, M2 are measured.
            self.moment_origin = float(origin)
        self._files = {}
        for name in layout.payload_names(self.channels):
            if name not in arrays:
                raise RafError("%s: 'arrays' has no record of %r" % (where, name))
            shape = layout.payload_shape(name, width, height, self.bins)
            self._files[name] = encodings.open_array(self.path, arrays[name], shape, name,
                                                     where, version)
        self._files = encodings.open_moments(self._files, arrays, where)
        gt = meta.get("ground_truth")
        self.ground_truth = (None if gt is None
                             else GroundTruth(self.path, gt, width, height, where))
        self.layers, self.layer_boundaries = _open_layers(self, meta.get("depth_layers"),
                                                          where, version)

    @property
    def depth_layers(self):
        """Number of depth layers L (1 for an entry without layers: its RAF is one interval)."""
        return max(1, len(self.layers))

    def payload_bytes(self):
        """Bytes on disk of each payload array (its files), name -> int: what an encoding
        costs. Ground truth and ``meta.json`` are not counted."""
        return {name: sum(p.stat().st_size for p in payload.paths)
                for name, payload in self._files.items()}

    def __repr__(self):
        return "<raf.Entry time_step=%d view=%d size=%dx%d bins=%d at %s>" % (
            self.time_step, self.view, self.size[0], self.size[1], self.bins, self.path)

    def _channel(self, name):
        return _load(self._files[name]) if name in self._files else None

    @property
    def bin_centers(self):
        """Scalar value at the centre of each bin, ``s0 + (k + 0.5)(s1 - s0)/N``, float64 (N,)."""
        return bin_centers(self.bins, self.range)

    @property
    def bin_edges(self):
        """The N + 1 bin boundaries from s0 to s1, float64."""
        return bin_edges(self.bins, self.range)


class DepthLayer(_ChannelArrays):
    """One depth interval of a layered entry (``docs/format.md``, "Depth layers"): the interval
    attenuation function of the samples whose view depth lies in ``depth`` = (z_l, z_l+1).

    ``attenuation``, ``transmittance``, ``depth_moment``, ``optical_depth`` and the moments are
    read-only float32 arrays like an entry's (the channels the entry has), decoded on first use;
    ``index`` is l (0 = front), and ``bins``, ``range``, ``size``, ``channels`` are the entry's.
    Composing the layers front to back (:func:`raf.depthlayers.compose`) gives the entry's RAF.
    """

    def __init__(self, entry, index, files, depth):
        self.index, self._files, self.depth = index, files, depth
        self.bins, self.range, self.size = entry.bins, entry.range, entry.size
        self.channels, self.moment_origin = entry.channels, entry.moment_origin

    def __repr__(self):
        return "<raf.DepthLayer %d depth %g..%g>" % (self.index, *self.depth)

    def _channel(self, name):
        return _load(self._files[name]) if name in self._files else None

    def payload_bytes(self):
        return {name: sum(p.stat().st_size for p in payload.paths)
                for name, payload in self._files.items()}


def _open_layers(entry, spec, where, version):
    """The :class:`DepthLayer` list and boundaries of ``meta["depth_layers"]`` (none: ``[]``)."""
    from .depthlayers import MAX_LAYERS, check_boundaries
    if spec is None:
        return [], None
    lwhere = "%s: depth_layers" % where
    if not isinstance(spec, dict):
        raise RafError("%s must be an object, got %r" % (lwhere, spec))
    layout.require_keys(spec, ("count", "depth", "boundaries", "arrays"), lwhere)
    count = layout.check_int(spec["count"], "count", lwhere, 2, MAX_LAYERS)
    if spec["depth"] != "view":
        raise RafError("%s: 'depth' must be \"view\", got %r" % (lwhere, spec["depth"]))
    bounds = check_boundaries(spec["boundaries"], count, lwhere)
    records = spec["arrays"]
    if not isinstance(records, list) or len(records) != count:
        raise RafError("%s: 'arrays' must be a list of %d objects (one per layer), got %r"
                       % (lwhere, count, type(records).__name__))
    width, height = entry.size
    layers = []
    for i, arrays in enumerate(records):
        awhere = "%s: arrays[%d]" % (lwhere, i)
        if not isinstance(arrays, dict):
            raise RafError("%s must be an object, got %r" % (awhere, arrays))
        names = layout.payload_names(entry.channels)
        extra = sorted(set(arrays) - set(names))
        if extra:
            raise RafError("%s: unexpected arrays %s (the entry's channels are %s)"
                           % (awhere, ", ".join(extra), list(entry.channels)))
        files = {}
        for name in names:
            if name not in arrays:
                raise RafError("%s: has no record of %r" % (awhere, name))
            shape = layout.payload_shape(name, width, height, entry.bins)
            files[name] = encodings.open_array(entry.path, arrays[name], shape, name, awhere,
                                               version)
        files = encodings.open_moments(files, arrays, awhere)
        layers.append(DepthLayer(entry, i, files, (bounds[i], bounds[i + 1])))
    return layers, bounds


#: Entry attributes a one-entry :class:`Store` answers itself.
DELEGATED = ("attenuation", "transmittance", "depth_moment", "optical_depth",
             "optical_depth_moment1", "optical_depth_moment2", "moment_origin", "ground_truth",
             "meta", "bins", "range", "size", "bin_centers", "bin_edges", "channels",
             "time_step", "time", "view", "encoding", "encoding_params", "layers",
             "layer_boundaries", "depth_layers")


def _delegated(name):
    """A Store property that forwards to the store's only entry."""
    def get(self):
        return getattr(self.single(), name)
    return property(get, doc="``%s`` of the store's only entry (RafError if it has several)."
                    % name)


class Store:
    """A directory of entries indexed by ``raf.json``.

    ``index`` is the ``raf.json`` document and ``entries`` the :class:`Entry` objects sorted by
    (time_step, view); ``len(store)`` and iteration go over the entries. A store of exactly one
    entry also answers that entry's attributes (``attenuation``, ``meta``, ``bins``, ``range``,
    ... see ``DELEGATED``), so the common one-image case needs no :meth:`entry` call; with several
    entries those attributes raise :class:`~raf.RafError` saying how to choose one.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.index, records = read_index(self.path)
        where = str(self.path / layout.INDEX_FILE)
        entries = {}
        for i, record in enumerate(records):
            key = (record["time_step"], record["view"])
            storefiles.check_directory(self.path, record["path"], "%s: entries[%d]" % (where, i))
            entry = Entry(self.path / record["path"])
            if (entry.time_step, entry.view) != key:
                raise RafError("%s: entries[%d] lists time step %d, view %d but %s says "
                               "time step %d, view %d"
                               % (where, i, key[0], key[1], entry.path / layout.META_FILE,
                                  entry.time_step, entry.view))
            entries[key] = entry
        self.entries = [entries[k] for k in sorted(entries)]

    def __repr__(self):
        return "<raf.Store %d entries at %s>" % (len(self.entries), self.path)

    def __len__(self):
        return len(self.entries)

    def __iter__(self):
        return iter(self.entries)

    @property
    def time_steps(self):
        """The distinct time steps, ascending."""
        return sorted({e.time_step for e in self.entries})

    @property
    def views(self):
        """The distinct views, ascending."""
        return sorted({e.view for e in self.entries})

    def _available(self):
        return ", ".join("(%d, %d)" % (e.time_step, e.view) for e in self.entries) or "none"

    def entry(self, time_step=None, view=None):
        """The entry of ``time_step`` and ``view``.

        Either may be None, meaning "whichever there is": it is an error only if that leaves
        more than one entry (or none), and the message lists the (time_step, view) pairs held.
        """
        found = [e for e in self.entries
                 if (time_step is None or e.time_step == time_step)
                 and (view is None or e.view == view)]
        if len(found) == 1:
            return found[0]
        if not found:
            raise RafError("%s: no entry for time step %s, view %s; available (time_step, view): %s"
                           % (self.path, "any" if time_step is None else time_step,
                              "any" if view is None else view, self._available()))
        raise RafError("%s: %d entries match time step %s, view %s; choose one of "
                       "(time_step, view): %s"
                       % (self.path, len(found), "any" if time_step is None else time_step,
                          "any" if view is None else view,
                          ", ".join("(%d, %d)" % (e.time_step, e.view) for e in found)))

    def single(self):
        """The only entry; RafError naming the choices when the store has none or several."""
        if len(self.entries) != 1:
            raise RafError("%s: the store holds %d entries (%s); choose one with "
                           "store.entry(time_step=..., view=...)"
                           % (self.path, len(self.entries), self._available()))
        return self.entries[0]



for _name in DELEGATED:
    setattr(Store, _name, _delegated(_name))
del _name


def select_entry(r, time_step=None, view=None):
    """The entry of ``r`` (a Store or an Entry) at ``time_step`` and ``view`` (None: any); an
    Entry is returned itself after checking it is the one asked for. Used by every command that
    works on one entry."""
    if isinstance(r, Store):
        return r.entry(time_step=time_step, view=view)
    for name, wanted, got in (("time step", time_step, r.time_step), ("view", view, r.view)):
        if wanted is not None and wanted != got:
            raise RafError("%s: the entry is %s %d, not %d" % (r.path, name, got, wanted))
    return r
