"""How many bytes an entry's payloads can take in each encoding, known before anything is
rendered: the generator prints it and refuses a run whose store would exceed its limit.

float32 is exact. The compressed encodings are bounded by their uncompressed samples, a filter
byte for every image row (two a code row for the 2-byte codes: png-light's and png-depth's W x
2H planes have 2H rows), PNG framing and deflate's worst growth as zlib's ``deflateBound``
gives it for the writers' parameters (memLevel 9, which is not zlib's default, so its
conservative form: n + n/8 + n/256 + n/512 + 4 bytes and the 6 of the zlib wrapper): an upper
bound of every payload, random incompressible codes included (the earlier bound, 5 bytes a 16
KiB block, was exceeded by such planes by 0.06-0.17 % at 512^2). For
png-depth without depth channels (the default store) that bound, half of float32, is 8.0x-55.8x
above what the real volumes take at 512^2 x 16 bins and the default zlib level 6 (16.0x-111.5x
smaller than float32: miranda 15.96x, hcci_oh 111.5x; docs/format.md, "png-depth", and
Benchmarks/exploration/results/compact_png_depth_level6.json), so :func:`entry_estimate` also
gives a typical size: float32's over ``TYPICAL_RATIO`` (12), below the smallest of those
ratios. It is an estimate, not a bound: a store of a noisier field can be larger.
"""

#: Bytes per sample of the plane images of each encoding of the attenuation array.
_SAMPLE_BYTES = {"float32": 4, "png16": 2, "png16-log": 2, "png8": 1,
                 "png-light": 2, "png-depth": 2}  # at most two 8-bit rows a row
#: PNG signature, IHDR, IDAT and IEND framing (57 bytes), with room to spare.
_PNG_OVERHEAD = 128


def _deflate_bound(n):
    """zlib's deflateBound for n bytes at non-default memLevel, zlib wrapper included."""
    return n + (n >> 3) + (n >> 8) + (n >> 9) + 4 + 6


def _planes_bytes(planes, width, height, sample_bytes):
    # a filter byte for each row of each byte: 16-bit planes have fewer, W x 2H planes as many
    raw = height * sample_bytes * (width + 1)
    return planes * (_deflate_bound(raw) + _PNG_OVERHEAD)


def attenuation_bound(encoding, params, width, height, bins):
    """Upper bound of the bytes of the attenuation array (F) of one entry in ``encoding`` with
    the checked ``params`` (:func:`raf.encodings.check_params`)."""
    if encoding == "float32":
        return 4 * width * height * bins
    if encoding in _SAMPLE_BYTES:
        return _planes_bytes(bins, width, height, _SAMPLE_BYTES[encoding])
    sample = params.get("bits", 16) // 8
    if encoding == "kde":
        return _planes_bytes(params["estimates"], width, height, sample)
    per_slot = 3 if encoding == "gmm" else 2  # weight, mean (and sigma)
    k = params["components"]
    return _planes_bytes(1, width, height, 1) + _planes_bytes(per_slot * k, width, height, sample)


def entry_bound(encoding, params, width, height, bins, channels=0, layers=1):
    """Upper bound of the payload bytes of one entry: F, T and ``channels`` optional (H, W, N)
    arrays, times ``layers`` + 1 when the entry has depth layers (the layers and their
    composition)."""
    other = "float32" if encoding == "float32" else ("png16-log" if encoding in ("png16-log",
                                                                               "png-light",
                                                                               "png-depth")
                                                     else "png8" if encoding == "png8"
                                                     else "png16")
    per = (attenuation_bound(encoding, params, width, height, bins)
           + channels * attenuation_bound(other, {}, width, height, bins)
           + attenuation_bound(other, {}, width, height, 1))
    return per * (1 if layers <= 1 else 1 + layers)


#: encoding -> how many times smaller than float32 its F and T are at least expected to be, for
#: the encodings whose bound is far above real stores (F and T only, no depth channels).
TYPICAL_RATIO = {"png-depth": 12.0}


def entry_estimate(encoding, params, width, height, bins, channels=0, layers=1):
    """``(typical, bound)`` payload bytes of one entry: ``typical`` is None where the bound is
    the only estimate (float32: both exact)."""
    bound = entry_bound(encoding, params, width, height, bins, channels, layers)
    if channels or encoding not in TYPICAL_RATIO:
        return None, bound
    f32 = entry_bound("float32", {}, width, height, bins, 0, layers)
    return min(bound, f32 / TYPICAL_RATIO[encoding]), bound


def ground_truth_bytes(width, height):
    """The ground truth of one entry: float32 rgb and transmittance, plus its 8-bit RGB PNG
    (bounded by its uncompressed samples)."""
    return 4 * width * height * 4 + _planes_bytes(1, width, height, 3)
