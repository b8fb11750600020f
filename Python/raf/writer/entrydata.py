"""One entry to write, validated and encoded on construction (:class:`EntryData`), and the ways
an entry can be given to a writer (:func:`entry_data`)."""

import copy
from collections.abc import Mapping

from .. import depthlayers, encodings, layout
from ..errors import RafError
from ..jsonio import to_plain
from ..store import Entry
from . import copying
from .groundtruth import GroundTruthData
from .layerfiles import layer_prefix, prefixed
from .meta import build_meta
from .payloads import check_values, field, payload
from .preview import preview_png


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
    ``depth_moment``, ``optical_depth``, ``optical_depth_moment1``, ``optical_depth_moment2``
        Optional channels D, Tau and the moments M1, M2 of the position of the optical depth
        (both or neither, and only with Tau; ``meta["moment_origin"]``, the view depth they are
        measured from, is then required), shape (H, W, N); present ones are listed in
        ``channels``. Tau and the moments may hold +inf (a sample of opacity 1); every other
        array must be finite.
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
                 depth_moment=None, optical_depth=None, optical_depth_moment1=None,
                 optical_depth_moment2=None, meta=None, ground_truth=None,
                 encoding="float32", encoding_params=None, layers=None, layer_boundaries=None):
        where = "entry (time step %r, view %r)" % (time_step, view)
        self.where = where
        given = {"attenuation": attenuation, "transmittance": transmittance,
                 "depth_moment": depth_moment, "optical_depth": optical_depth,
                 "optical_depth_moment1": optical_depth_moment1,
                 "optical_depth_moment2": optical_depth_moment2}
        if layers is not None:
            layers = list(layers)
            if len(layers) == 1 and attenuation is None:
                given = {n: field(layers[0], n) for n in depthlayers.ARRAYS}
                layers = None
            elif attenuation is None and transmittance is None:
                first = payload(field(layers[0], "attenuation"), "attenuation",
                                 "%s: layers[0]" % where, ndim=3)
                for i, layer in enumerate(layers):
                    for name in depthlayers.ARRAYS:
                        value = field(layer, name)
                        if value is not None or name in layout.REQUIRED_PAYLOADS:
                            lwhere = "%s: layers[%d]" % (where, i)
                            a = payload(value, name, lwhere, first.shape[:2]
                                         if name == "transmittance" else first.shape)
                            check_values(a, name, lwhere, name in layout.POSINF_PAYLOADS)
                given = depthlayers.compose(layers)
        self.time_step = layout.check_int(time_step, "time_step", where)
        self.view = layout.check_int(view, "view", where)
        if not layout.is_number(time):
            raise RafError("%s: 'time' must be a finite number, got %r" % (where, time))
        self.time = float(time)

        f = payload(given["attenuation"], "attenuation", where, ndim=3)
        height, width, bins = f.shape
        if bins > layout.MAX_BINS:
            raise RafError("%s: 'attenuation' has %d bins; at most %d are allowed"
                           % (where, bins, layout.MAX_BINS))
        if encoding is None:
            encoding = "float32"
        self.encoding = encoding
        self.encoding_params = encodings.check_params(encoding, encoding_params, bins, where)
        self.arrays = {"attenuation": f,
                       "transmittance": payload(given["transmittance"], "transmittance", where,
                                                 (height, width))}
        for name in layout.OPTIONAL_PAYLOADS:
            if given[name] is not None:
                self.arrays[name] = payload(given[name], name, where, (height, width, bins))
        for name, a in self.arrays.items():
            check_values(a, name, where, allow_posinf=name in layout.POSINF_PAYLOADS)
        self.channels = [c for c in layout.CHANNELS
                         if any(n in self.arrays for n in layout.CHANNEL_ARRAYS[c])]
        for c in self.channels:
            missing = [n for n in layout.CHANNEL_ARRAYS[c] if n not in self.arrays]
            if missing:
                raise RafError("%s: channel %s needs %s too" % (where, c, " and ".join(missing)))
        if "optical_depth_moments" in self.channels and "optical_depth" not in self.channels:
            raise RafError("%s: the optical-depth moments need optical_depth too (they are "
                           "its moments)" % where)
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
                value = field(layer, name)
                if name in layout.CHANNEL_OF and layout.CHANNEL_OF[name] not in self.channels:
                    if value is not None:
                        raise RafError("%s: holds %r, which the entry's channels (%s) do not"
                                       % (lwhere, name, ", ".join(self.channels) or "none"))
                    continue
                shape = (height, width) if name == "transmittance" else (height, width, self.bins)
                arrays[name] = payload(value, name, lwhere, shape)
                check_values(arrays[name], name, lwhere,
                             allow_posinf=name in layout.POSINF_PAYLOADS)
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
                    records = {n: prefixed(r, prefix) for n, r in records.items()}
                    files = {prefix + f: b for f, b in files.items()}
                self.layer_records.append(records)
                self.files.update(files)
        if self.ground_truth is None or self.ground_truth.png is None:
            # data.csv lists an image for every entry: without a ground-truth image, a preview.
            self.files[layout.PREVIEW_PNG] = preview_png(self.arrays["attenuation"],
                                                         self.arrays["transmittance"])
        self.meta = build_meta(self, self._user_meta)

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
        return copying.from_entry(cls, entry, changes)

    @property
    def dirname(self):
        """The entry's directory name in a store."""
        return layout.entry_dirname(self.time_step, self.view)

    def record(self):
        """The entry's record in ``raf.json``."""
        return {"time_step": self.time_step, "time": self.time, "view": self.view,
                "path": self.dirname}


def entry_data(entry=None, /, *, store_encoding=None, store_params=None, **fields):
    """Normalise the ways an entry can be given (see :mod:`raf.writer`) to :class:`EntryData`.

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
