"""Quantised gray PNG planes: the building block of every compact encoding.

A *plane set* is C images of H x W integer codes, one gray PNG each, with a per-plane
``offset`` and ``scale`` in ``meta.json`` (``docs/format.md``, "Plane sets")::

    value = offset + q * scale / Qf          Qf = 2^bits - 1, or 2^bits - 2 with posinf

png16 and png8 store every bin of a RAF as one plane (a faint bin gets its own scale and so
keeps its precision); gmm and kde store their parameters and estimates as plane sets too, so
one decoder, and one set of checks, serves them all.

Quantisation rounds to nearest, ``q = floor((v - offset) / scale * Qf + 0.5)``, so a value is
restored within ``scale / Qf / 2`` (plus the float32 rounding of the result). ``offset`` and
``scale`` are the minimum and the spread of the plane's finite values: zero stays exactly zero
when the plane holds a zero, which keeps an empty background empty after decoding.
"""

import math
import os
import zlib
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .. import layout, storefiles
from ..errors import RafError
from ..png import decode_png, encode_png

#: zlib settings of every plane the package writes (measured: Benchmarks/compression/).
PNG_OPTIONS = {"filters": "adaptive", "strategy": zlib.Z_FILTERED}
DEFAULT_LEVEL = 9
FLOAT32_MAX = float(np.finfo(np.float32).max)

#: Worker threads for encoding and decoding planes: zlib and most numpy loops release the GIL,
#: so planes of one array compress in parallel. Small, since a reader may run many at once.
WORKERS = max(1, min(4, os.cpu_count() or 1))


def pool_map(function, items):
    """``list(map(function, items))``, on a few threads when there is more than one item."""
    items = list(items)
    if len(items) < 2 or WORKERS < 2:
        return [function(i) for i in items]
    with ThreadPoolExecutor(max_workers=WORKERS) as pool:
        return list(pool.map(function, items))


def levels(bits, posinf):
    """Qf: the largest code of a finite value (the code above it means +inf when posinf)."""
    return (1 << bits) - (2 if posinf else 1)


def quantize(plane, bits, posinf=False, mask=None):
    """Codes, offset and scale of one (H, W) plane.

    Statistics are taken over the finite values (where ``mask`` is true, when given: a GMM
    slot that a pixel does not use is left out and gets code 0). +inf gets the reserved code
    2^bits - 1 when ``posinf``; the caller has refused every other non-finite value.
    """
    v = np.asarray(plane, dtype=np.float64)
    finite = np.isfinite(v)
    use = finite if mask is None else finite & mask
    if use.any():
        lo, hi = float(v[use].min()), float(v[use].max())
    elif finite.any():  # a slot no pixel uses: the plane's own filler values set the offset
        lo = hi = float(v[finite].min())
    else:
        lo = hi = 0.0
    scale = hi - lo
    qf = levels(bits, posinf)
    if scale > 0:
        with np.errstate(invalid="ignore"):
            q = np.floor((v - lo) * (qf / scale) + 0.5)
        q = np.clip(np.where(finite, q, 0), 0, qf)
    else:
        q = np.zeros(v.shape)
    if posinf:
        q[np.isposinf(v)] = (1 << bits) - 1
    if mask is not None:
        q[~mask] = 0
    return q.astype(np.uint16 if bits == 16 else np.uint8), lo, scale


def dequantize(codes, offset, scale, bits, posinf=False):
    """float64 values of integer ``codes``: ``offset + q * scale / Qf`` (+inf for the reserved
    code when ``posinf``), evaluated in that order in double precision as the format says."""
    q = np.asarray(codes).astype(np.float64)
    out = offset + q * scale / levels(bits, posinf)
    if posinf:
        out[np.asarray(codes) == (1 << bits) - 1] = np.inf
    return out


#: ln of float32's largest value: a log plane may not decode beyond it.
LOG_MAX = float(np.log(FLOAT32_MAX))


def log_levels(bits, posinf):
    """Qf of a log plane: codes 1 .. Qf + 1 hold values, 0 is exactly 0, and with posinf the
    code 2^bits - 1 is +inf."""
    return levels(bits, posinf) - 1


def quantize_log(plane, bits, step, posinf=False):
    """Codes, offset and scale of one (H, W) plane of non-negative values, quantised uniformly
    in ``ln v`` (``docs/format.md``, "png16-log"): code 0 is exactly 0, code q >= 1 is
    ``exp(offset + (q - 1) * scale / Qf)``, with a step ``w = scale / Qf = max(step,
    (ln max - ln min) / Qf)`` and ``offset = ln max - ceil((ln max - ln min) / w) w`` (the grid
    ends on the largest value, which so comes back exactly), so a value comes back within a
    factor ``exp(step / 2)`` of itself. +inf (posinf) gets the reserved top code."""
    v = np.asarray(plane, dtype=np.float64)
    finite = np.isfinite(v)
    pos = finite & (v > 0)
    qf = log_levels(bits, posinf)
    q = np.zeros(v.shape, np.int64)
    offset = scale = 0.0
    if pos.any():
        ln = np.log(v[pos])
        lo, hi = float(ln.min()), float(ln.max())
        width = max(step, (hi - lo) / qf)
        # The grid ends on the largest value, so that it comes back exactly (T = 1 stays 1).
        n = min(qf, math.ceil((hi - lo) / width))
        offset, scale = hi - n * width, width * qf
        q[pos] = np.clip(np.floor((ln - offset) / width + 0.5), 0, qf).astype(np.int64) + 1
    if posinf:
        q[np.isposinf(v)] = (1 << bits) - 1
    return q.astype(np.uint16 if bits == 16 else np.uint8), offset, scale


def dequantize_log(codes, offset, scale, bits, posinf=False):
    """float64 values of log-plane ``codes`` (see :func:`quantize_log`): 0 for code 0,
    ``exp(offset + (q - 1) * scale / Qf)`` (the product first, then the division), +inf for the
    reserved code when ``posinf``."""
    c = np.asarray(codes)
    q = c.astype(np.float64)
    with np.errstate(over="ignore"):  # the reserved +inf code, or a damaged record (refused)
        out = np.exp(offset + (q - 1.0) * scale / log_levels(bits, posinf))
    out[c == 0] = 0.0
    if posinf:
        out[c == (1 << bits) - 1] = np.inf
    return out


def encode_codes(codes, offsets, scales, bits, files, *, posinf=False, level=DEFAULT_LEVEL,
                 what="planes", transform=None):
    """Compress already quantised planes (a list of (H, W) code arrays); return
    ``(record, {file: png bytes})`` as :func:`encode_planes` does."""
    done = pool_map(lambda i: encode_png(codes[i], "%s: %s" % (what, files[i]), level=level,
                                         **PNG_OPTIONS), range(len(codes)))
    record = {"bits": bits, "files": list(files), "offset": [float(o) for o in offsets],
              "scale": [float(s) for s in scales], "posinf": bool(posinf)}
    if transform is not None:
        record["transform"] = transform
    return record, dict(zip(files, done))


def encode_planes(planes, bits, files, *, posinf=False, masks=None, level=DEFAULT_LEVEL,
                  what="planes"):
    """Quantise and compress planes; return ``(record, {file: png bytes})``.

    ``planes`` is a sequence of (H, W) arrays (or an (H, W, C) array, one plane per last index),
    ``files`` the relative file name of each. The record is the plane-set object of the format:
    ``{"bits", "files", "offset", "scale", "posinf"}``.
    """
    if isinstance(planes, np.ndarray) and planes.ndim == 3:
        planes = [planes[..., c] for c in range(planes.shape[2])]
    planes = list(planes)
    masks = [None] * len(planes) if masks is None else list(masks)

    def one(i):
        q, lo, scale = quantize(planes[i], bits, posinf, masks[i])
        return encode_png(q, "%s: %s" % (what, files[i]), level=level, **PNG_OPTIONS), lo, scale

    done = pool_map(one, range(len(planes)))
    record = {"bits": bits, "files": list(files), "offset": [d[1] for d in done],
              "scale": [d[2] for d in done], "posinf": bool(posinf)}
    return record, {f: d[0] for f, d in zip(files, done)}


def _check_numbers(values, count, key, where):
    if not isinstance(values, list) or len(values) != count:
        raise RafError("%s: %r must be a list of %d numbers (one per file), got %s"
                       % (where, key, count, _short(values)))
    for i, v in enumerate(values):
        if not layout.is_number(v) or abs(v) > FLOAT32_MAX:
            raise RafError("%s: %s[%d] must be a finite number within float32's range, got %r"
                           % (where, key, i, v))
    return [float(v) for v in values]


def _short(value):
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class PlaneSet:
    """A validated plane-set record of an entry, with its files checked against the header.

    Opening checks the record's types, the ``offset``/``scale`` numbers (finite, scale >= 0, the
    decoded range inside float32), that every file exists inside the entry, and that its PNG
    header is gray, of the stated bit depth and of the entry's size. :meth:`plane` decodes one.
    """

    def __init__(self, directory, record, count, width, height, where, key, allow_posinf=False,
                 bits=None, allow_log=False):
        self.where = "%s: %s" % (where, key)
        if not isinstance(record, dict):
            raise RafError("%s must be an object with bits, files, offset and scale, got %s"
                           % (self.where, _short(record)))
        layout.require_keys(record, ("bits", "files", "offset", "scale"), self.where)
        self.bits = record["bits"]
        if self.bits not in ((8, 16) if bits is None else (bits,)) or not layout.is_int(self.bits):
            raise RafError("%s: 'bits' must be %s, got %r"
                           % (self.where, "8 or 16" if bits is None else bits, self.bits))
        files = record["files"]
        if count is None:  # the number of planes is the record's (kde estimates)
            if not isinstance(files, list) or not files:
                raise RafError("%s: 'files' must be a non-empty list of file names, got %s"
                               % (self.where, _short(files)))
            count = len(files)
        if not isinstance(files, list) or len(files) != count:
            raise RafError("%s: 'files' must list %d file names, got %s"
                           % (self.where, count, _short(files)))
        self.posinf = record.get("posinf", False)
        if not isinstance(self.posinf, bool) or (self.posinf and not allow_posinf):
            raise RafError("%s: 'posinf' must be %s, got %r"
                           % (self.where, "true or false" if allow_posinf else "false",
                              self.posinf))
        self.offset = _check_numbers(record["offset"], count, "offset", self.where)
        self.scale = _check_numbers(record["scale"], count, "scale", self.where)
        self.transform = record.get("transform", "linear")
        if self.transform not in ("linear", "log") or (self.transform == "log"
                                                        and not allow_log):
            raise RafError("%s: 'transform' must be %s, got %r"
                           % (self.where, "\"linear\" or \"log\"" if allow_log
                              else "\"linear\"", self.transform))
        for i, (o, s) in enumerate(zip(self.offset, self.scale)):
            if self.transform == "log":
                # Codes may reach far beyond the values written (the step is fixed), so the
                # decoded values are checked against float32's range when decoded (plane()).
                if s < 0 or o > LOG_MAX:
                    raise RafError("%s: plane %d: scale must be >= 0 and offset at most "
                                   "ln(float32 max) = %.4f, got offset %r, scale %r"
                                   % (self.where, i, LOG_MAX, o, s))
            elif s < 0 or abs(o + s) > FLOAT32_MAX:
                raise RafError("%s: plane %d: scale must be >= 0 and offset + scale within "
                               "float32's range, got offset %r, scale %r" % (self.where, i, o, s))
        self.size = (width, height)
        self.paths, self.directory, self.files = [], directory, []
        for i, name in enumerate(files):
            path = directory / layout.plain_relative(name, "%s.files[%d]" % (key, i), where)
            w, h, depth, color_type = storefiles.png_header(directory, name, self.where)
            if color_type != 0 or depth != self.bits:
                raise RafError("%s: %s must be a %d-bit gray PNG, it is %d-bit of colour type %d"
                               % (self.where, path, self.bits, depth, color_type))
            if (w, h) != (width, height):
                raise RafError("%s: %s is %dx%d, but the entry's size is %dx%d"
                               % (self.where, path, w, h, width, height))
            self.paths.append(path)
            self.files.append(name)

    def __len__(self):
        return len(self.paths)

    def codes(self, i):
        """The integer codes of plane ``i``, (H, W) uint8 or uint16."""
        path = self.paths[i]
        data = storefiles.read_bytes(self.directory, self.files[i], self.where)
        try:
            image = decode_png(data, str(path))
        except RafError as exc:
            raise RafError("%s: %s" % (self.where, exc)) from None
        width, height = self.size
        if image.ndim != 2 or image.shape != (height, width):
            raise RafError("%s: %s changed since the entry was opened (now %s)"
                           % (self.where, path, image.shape))
        return image

    def plane(self, i, codes=None):
        """Plane ``i`` decoded to float64 (H, W)."""
        q = self.codes(i) if codes is None else codes
        if self.transform == "log":
            out = dequantize_log(q, self.offset[i], self.scale[i], self.bits, self.posinf)
            big = out > FLOAT32_MAX
            if self.posinf:
                big &= np.asarray(q) != (1 << self.bits) - 1
            if big.any():
                raise RafError("%s: %s: codes decode beyond float32's range (offset %r, "
                               "scale %r)" % (self.where, self.paths[i], self.offset[i],
                                              self.scale[i]))
            return out
        return dequantize(q, self.offset[i], self.scale[i], self.bits, self.posinf)

    def all_codes(self):
        """Every plane's codes, decoded in parallel."""
        return pool_map(self.codes, range(len(self)))

    def stack(self, dtype=np.float32):
        """All planes decoded into one (H, W, C) array of ``dtype``."""
        width, height = self.size
        out = np.empty((height, width, len(self)), dtype)

        def one(i):
            out[..., i] = self.plane(i)

        pool_map(one, range(len(self)))
        return out


def bound(record):
    """The round-trip bound of each plane of an encoded record: ``scale / Qf / 2``."""
    qf = levels(record["bits"], record.get("posinf", False))
    return [s / qf / 2.0 for s in record["scale"]]


__all__ = ["PlaneSet", "encode_planes", "encode_codes", "quantize", "dequantize",
           "quantize_log", "dequantize_log", "levels", "log_levels", "bound",
           "pool_map"]
