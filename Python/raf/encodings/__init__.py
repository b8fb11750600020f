"""The payload encodings of a RAF entry (``docs/format.md``, "Encodings").

An entry names one ``encoding``; every array record in its ``meta.json`` names its own, because
the model encodings (gmm, kde) describe F only and keep T and the channels as 16-bit planes:

============  ==============  ==========================================================
entry         attenuation     transmittance, depth_moment, optical_depth, and the moments
                              optical_depth_moment1/2 (stored as depth_moment is)
============  ==============  ==========================================================
float32       float32         float32                      (lossless, format version 1)
png16         png16           png16                        (one 16-bit PNG per bin)
png8          png8            png8                         (one 8-bit PNG per bin)
gmm           gmm             png16                        (w, mu, sigma per component)
gmm-fixed     gmm-fixed       png16                        (w, mu; one sigma per entry)
kde           kde             png16                        (M kernel estimates)
png16-log     png16-log       png16-log                    (16-bit planes uniform in ln v)
png-light     png-light       T: png-light; channels       (codes of a curve of the light,
              (png16-log      png16-log                     :mod:`raf.encodings.light`)
              with channels)
png-depth     png-depth       T: png-depth (no plane of    (each bin's optical depth coded
              (png16-log      its own); channels            front to back,
              with channels)  png16-log                     :mod:`raf.encodings.depth`)
============  ==============  ==========================================================

:func:`check_params` fills in and validates an encoding's parameters, :func:`encode_arrays`
turns validated float32 arrays into ``meta.json`` records and file bytes, and
:func:`open_array` validates a stored record against the files on disk and returns a payload
whose ``load()`` gives the float32 array back. Writer and reader share these, so what one
writes the other reads.
"""

import math
from pathlib import Path

import numpy as np

from .. import layout, options, storefiles
from ..errors import RafError
from ..png import decode_png, encode_png
from . import gmm as _gmm
from . import kde as _kde
from . import depth as _depth
from . import light as _light
from .planes import (DEFAULT_LEVEL, PNG_OPTIONS, PlaneSet, dequantize_log, encode_codes,
                     encode_planes, log_levels, pool_map, quantize_log)

ENCODINGS = options.ENCODINGS  # the options table (raf/options.json)
#: Entry format version of each encoding: float32 entries are exactly format version 1.
VERSIONS = {e: (1 if e == "float32" else 2) for e in ENCODINGS}
BITS = {"png16": 16, "png8": 8}
MAX_COMPONENTS = 32
#: The encoding whose planes are quantised uniformly in ln(value) (optical depth for T).
LOG = "png16-log"
#: Its default step in ln(value) per code: every value within a factor exp(step/2) = 1.002.
DEFAULT_STEP = 0.004
#: Its default zlib level: as small as 9 within 1.5 % on the real volumes, and faster.
LOG_LEVEL = 6
#: The encoding of F and T as codes of a curve of the light (raf.encodings.light).
LIGHT = _light.ENCODING
#: The encoding of each bin's optical depth, coded front to back (raf.encodings.depth).
DEPTH = _depth.ENCODING

#: name -> (default, description) of every encoding's parameters.
PARAMS = {
    "float32": {},
    "png16": {"level": (DEFAULT_LEVEL, "zlib level 0..9")},
    "png8": {"level": (DEFAULT_LEVEL, "zlib level 0..9")},
    LOG: {"level": (LOG_LEVEL, "zlib level 0..9"),
          "step": (DEFAULT_STEP, "quantisation step in ln(value), 1e-5..0.1")},
    LIGHT: {"level": (DEFAULT_LEVEL, "zlib level 0..9"),
            "step": (_light.DEFAULT_STEP, "quantisation step of the light curve, %g..%g"
                     % _light.STEP_RANGE)},
    DEPTH: {"level": (_depth.DEFAULT_LEVEL, "zlib level 0..9"),
            "step": (_depth.DEFAULT_STEP, "largest move of a modulated colour per code, %g..%g"
                     % _depth.STEP_RANGE)},
    "gmm": {"components": (4, "most Gaussians per pixel, 1..%d" % MAX_COMPONENTS),
            "iterations": (10, "k-means iterations (64 bins or more), 0..1000"),
            "bits": (16, "bits of the parameter images, 8 or 16"),
            "level": (DEFAULT_LEVEL, "zlib level 0..9")},
    "gmm-fixed": {"components": (4, "most Gaussians per pixel, 1..%d" % MAX_COMPONENTS),
                  "sigma": ("auto", "the one sigma in bins (> 0), or 'auto'"),
                  "iterations": (10, "k-means iterations (64 bins or more), 0..1000"),
                  "bits": (16, "bits of the parameter images, 8 or 16"),
                  "level": (DEFAULT_LEVEL, "zlib level 0..9")},
    "kde": {"estimates": (None, "M, the number of estimates, 1..N (default: N/2 rounded up)"),
            "bandwidth": (None, "kernel bandwidth h in bins, > 0 (default: 0.3 N/M)"),
            "bits": (16, "bits of the estimate images, 8 or 16"),
            "level": (DEFAULT_LEVEL, "zlib level 0..9")},
}


def _int_param(value, key, where, lo, hi):
    if not layout.is_int(value) or not lo <= value <= hi:
        raise RafError("%s: encoding parameter %r must be an integer in %d..%d, got %r"
                       % (where, key, lo, hi, value))
    return int(value)


def check_params(encoding, params, bins, where):
    """Validate ``params`` of ``encoding`` for an entry of ``bins`` bins; return them complete.

    Unknown encodings and unknown parameter names are errors that list the valid ones.
    """
    if encoding not in ENCODINGS:
        raise RafError("%s: unknown encoding %r; known encodings: %s"
                       % (where, encoding, ", ".join(ENCODINGS)))
    params = dict(params or {})
    known = PARAMS[encoding]
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise RafError("%s: encoding %s takes no parameter %s (its parameters: %s)"
                       % (where, encoding, ", ".join(map(repr, unknown)),
                          ", ".join(known) or "none"))
    out = {k: params.get(k, d) for k, (d, _) in known.items()}
    if "level" in out:
        out["level"] = _int_param(out["level"], "level", where, 0, 9)
    if "bits" in out and out["bits"] not in (8, 16):
        raise RafError("%s: encoding parameter 'bits' must be 8 or 16, got %r"
                       % (where, out["bits"]))
    if "components" in out:
        out["components"] = _int_param(out["components"], "components", where, 1,
                                       MAX_COMPONENTS)
    if "iterations" in out:
        out["iterations"] = _int_param(out["iterations"], "iterations", where, 0, 1000)
    if encoding == "gmm-fixed" and out["sigma"] != "auto":
        s = out["sigma"]
        if not layout.is_number(s) or not 0 < s <= layout.MAX_BINS:
            raise RafError("%s: encoding parameter 'sigma' must be 'auto' or a number of bins "
                           "in (0, %d], got %r" % (where, layout.MAX_BINS, s))
        out["sigma"] = float(s)
    if encoding in (LIGHT, DEPTH):
        st, (lo, hi) = out["step"], (_light if encoding == LIGHT else _depth).STEP_RANGE
        if not layout.is_number(st) or not lo <= st <= hi:
            raise RafError("%s: encoding parameter 'step' must be a number in %g..%g, got %r"
                           % (where, lo, hi, st))
        out["step"] = float(st)
    if encoding == LOG:
        st = out["step"]
        if not layout.is_number(st) or not 1e-5 <= st <= 0.1:
            raise RafError("%s: encoding parameter 'step' must be a number in 1e-5..0.1, got %r"
                           % (where, st))
        out["step"] = float(st)
    if encoding == "kde":
        m = out["estimates"]
        m = _kde.default_estimates(bins) if m is None else _int_param(m, "estimates", where,
                                                                      1, bins)
        h = out["bandwidth"]
        if h is None:
            h = _kde.default_bandwidth(bins, m)
        elif not layout.is_number(h) or not 0 < h <= 1e6:
            raise RafError("%s: encoding parameter 'bandwidth' must be a number of bins > 0, "
                           "got %r" % (where, h))
        out["estimates"], out["bandwidth"] = m, float(h)
    return out


def array_encoding(encoding, name, channels=()):
    """The encoding of array ``name`` in an entry of ``encoding`` with optional ``channels``.

    png-light keeps F and T as light codes when the entry has no depth channels, and every
    array in png16-log when it has them: the ``depth`` and ``consistent`` methods compare the
    layer depths of F with Tau, which needs F's relative precision (measured: up to 11/255
    off under modulation with light codes, within 1/255 with png16-log). png-depth does the
    same (its optical-depth codes lose F's relative precision as light codes do)."""
    if encoding in (LIGHT, DEPTH):
        return LIGHT if name in ("attenuation", "transmittance") and not channels else LOG
    if encoding in ("float32", "png16", "png8", LOG) or name == "attenuation":
        return encoding
    return "png16"


def plane_files(name, count):
    """File names of the planes of array ``name`` in png16/png8."""
    if name == "transmittance":
        return ["transmittance.png"]
    return ["%s/bin_%03d.png" % (name, k) for k in range(count)]


# --------------------------------------------------------------------------- writing

def _encode_one(name, a, encoding, params, where):
    """(record, files) of float32 array ``a`` in array encoding ``encoding``."""
    shape = list(a.shape)
    level = params.get("level", DEFAULT_LEVEL)
    what = "%s: %s" % (where, name)
    if encoding == "float32":
        file = layout.PAYLOAD_FILES[name]
        record = {"file": file, "dtype": layout.DTYPE, "shape": shape}
        return record, {file: memoryview(np.ascontiguousarray(a).reshape(-1).view(np.uint8))}
    if encoding == LOG:
        planes = [a] if a.ndim == 2 else [a[..., k] for k in range(a.shape[2])]
        posinf = name in layout.POSINF_PAYLOADS and bool(np.isposinf(a).any())
        quantised = pool_map(lambda p: quantize_log(p, 16, params["step"], posinf), planes)
        rec, files = encode_codes([q[0] for q in quantised], [q[1] for q in quantised],
                                  [q[2] for q in quantised], 16, plane_files(name, len(planes)),
                                  posinf=posinf, level=level, what=what, transform="log")
        return {"encoding": encoding, "shape": shape, **rec}, files
    if encoding in BITS:
        planes = [a] if a.ndim == 2 else [a[..., k] for k in range(a.shape[2])]
        posinf = name in layout.POSINF_PAYLOADS and bool(np.isposinf(a).any())
        rec, files = encode_planes(planes, BITS[encoding], plane_files(name, len(planes)),
                                   posinf=posinf, level=level, what=what)
        return {"encoding": encoding, "shape": shape, **rec}, files
    height, width, bins = a.shape
    flat = a.reshape(-1, bins)
    bits = params["bits"]
    if encoding == "kde":
        m, h = params["estimates"], params["bandwidth"]
        est = (flat.astype(np.float64) @ _kde.encode_matrix(bins, m, h).T).reshape(height, width, m)
        rec, files = encode_planes(est, bits, ["%s/estimate_%03d.png" % (name, i) for i in range(m)],
                                   level=level, what=what)
        return {"encoding": encoding, "shape": shape, "bandwidth": h, "estimates": rec}, files
    k = params["components"]
    count, w, mu, sd = _gmm.fit(flat, k, params["iterations"])
    slots = np.arange(k)[None, :] < count[:, None]
    masks = [slots[:, j].reshape(height, width) for j in range(k)]

    def planes_of(values):
        return [values[:, j].reshape(height, width) for j in range(k)]

    record = {"encoding": encoding, "shape": shape, "components": k,
              "count": "%s/count.png" % name}
    files = {record["count"]: encode_png(count.reshape(height, width).astype(np.uint8),
                                         what, level=level, **PNG_OPTIONS)}
    for key, values in (("weight", w), ("mean", mu)) + ((("sigma", sd),)
                                                          if encoding == "gmm" else ()):
        rec, fs = encode_planes(planes_of(values), bits,
                                ["%s/%s_%d.png" % (name, key, j) for j in range(k)],
                                masks=masks, level=level, what=what)
        record[key] = rec
        files.update(fs)
    if encoding == "gmm-fixed":
        s = params["sigma"]
        record["sigma"] = _gmm.choose_sigma(flat, count, w, mu) if s == "auto" else s
    return record, files


def encode_arrays(arrays, encoding, params, where):
    """Encode validated float32 ``arrays`` (name -> array) as entry encoding ``encoding``.

    ``params`` must come from :func:`check_params`. Returns ``(records, files)``: the
    ``arrays`` object of ``meta.json`` and ``{relative file name: bytes}``.
    """
    records, files = {}, {}
    channels = [n for n in arrays if n in layout.OPTIONAL_PAYLOADS]
    if encoding == DEPTH and not channels:
        F, T = arrays["attenuation"], arrays["transmittance"]
        if _depth.applies(F, T):
            rf, rt, fs = _depth.encode(F, T, params, where,
                                       plane_files("attenuation", F.shape[2]))
            return {"attenuation": rf, "transmittance": rt}, fs
        # Not an attenuation function (T + sum F far from 1): png-light's codes, which hold
        # any light (docs/format.md, "png-depth").
        encoding = LIGHT
        params = dict(params, step=_light.DEFAULT_STEP)
    if encoding == LIGHT and not channels:
        rf, rt, fs = _light.encode(arrays["attenuation"], arrays["transmittance"], params, where,
                                   plane_files("attenuation", arrays["attenuation"].shape[2]),
                                   plane_files("transmittance", 1)[0])
        return {"attenuation": rf, "transmittance": rt}, fs
    if encoding in (LIGHT, DEPTH):
        params = dict(params, step=DEFAULT_STEP)  # the channels' png16-log planes
        encoding = LOG
    for name, a in arrays.items():
        if encoding == LOG and name == "depth_moment":
            rec, fs = _encode_ordered_depth(a, arrays["attenuation"], params, where)
        elif name in MOMENT_FORMS and array_encoding(encoding, name) != "float32":
            form = moment_forms(arrays["optical_depth"], arrays["optical_depth_moment1"],
                                arrays["optical_depth_moment2"])[MOMENT_FORMS[name]]
            rec, fs = _encode_one(name, form, array_encoding(encoding, name), params, where)
            rec["form"] = MOMENT_FORMS[name]
        else:
            rec, fs = _encode_one(name, a, array_encoding(encoding, name), params, where)
        records[name] = rec
        files.update(fs)
    return records, files


#: The form in which a quantising encoding stores each optical-depth moment (``docs/format.md``,
#: "Optical-depth moments"): the mean position ``mu = M1 / Tau`` and the standard deviation
#: ``sd = sqrt(M2 / Tau - mu^2)`` of the bin's optical depth, which the reader multiplies back
#: by the decoded Tau. Quantising M1 and M2 themselves loses the spread model: its variance
#: ``M2 / Tau - mu^2`` is a difference of nearly equal numbers, and a relative error of 1e-3 in
#: Tau, M1 or M2 (png16-log) makes it anything (measured: Marschner-Lobb at L = 4, worst mean
#: 0.355 / 255 with M1, M2 in png16-log against 0.080 in this form and 0.077 in float32).
MOMENT_FORMS = {"optical_depth_moment1": "mean", "optical_depth_moment2": "sd"}


def moment_forms(Tau, M1, M2):
    """``{"mean": mu, "sd": sd}`` (float32, the shapes of Tau) of float32 Tau, M1, M2, in
    double: ``mu = M1 / Tau``, ``sd = sqrt(max(M2 / Tau - mu^2, 0))``; 0 where Tau is 0, +inf
    where Tau is +inf."""
    tau = np.asarray(Tau, np.float64)
    lit = np.isfinite(tau) & (tau > 0)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        mu = np.where(lit, np.asarray(M1, np.float64) / np.where(lit, tau, 1.0), 0.0)
        var = np.where(lit, np.asarray(M2, np.float64) / np.where(lit, tau, 1.0) - mu * mu, 0.0)
    sd = np.sqrt(np.maximum(var, 0.0))
    inf = np.isposinf(tau)
    return {"mean": np.where(inf, np.inf, mu).astype(np.float32),
            "sd": np.where(inf, np.inf, sd).astype(np.float32)}


def moments_from_forms(Tau, mean, sd):
    """M1, M2 (float32) back from decoded float32 Tau, mean and sd, in double:
    ``M1 = Tau mu``, ``M2 = Tau (sd^2 + mu^2)``; 0 where Tau is 0, +inf where it is +inf."""
    tau = np.asarray(Tau, np.float64)
    mu, s = np.asarray(mean, np.float64), np.asarray(sd, np.float64)
    lit = np.isfinite(tau) & (tau > 0)
    with np.errstate(invalid="ignore", over="ignore"):
        m1 = np.where(lit, tau * np.where(lit, mu, 0.0), 0.0)
        m2 = np.where(lit, tau * np.where(lit, s * s + mu * mu, 0.0), 0.0)
    inf = np.isposinf(tau)
    return (np.where(inf, np.inf, m1).astype(np.float32),
            np.where(inf, np.inf, m2).astype(np.float32))


class MomentPayload:
    """An optical-depth moment stored in its form (:data:`MOMENT_FORMS`): ``load()`` decodes the
    form's planes and those it needs (Tau, and the mean for M2) and gives M1 or M2."""

    def __init__(self, name, form_payload, tau_payload, mean_payload, where):
        self.name, self.form, self.tau, self.mean = name, form_payload, tau_payload, mean_payload
        self.paths, self.where = form_payload.paths, where

    def load(self):
        mean = self.mean.load()
        m1, m2 = moments_from_forms(self.tau.load(), mean,
                                    self.form.load() if self.name.endswith("2") else mean)
        out = m1 if self.name.endswith("1") else m2
        return _finite_result(out, "the moments of %s" % self.paths[0].parent, self.where,
                              allow_posinf=True)


def open_moments(files, records, where):
    """Replace the payloads of moments stored in their form (records with ``form``) in
    ``files`` (name -> payload) by :class:`MomentPayload`; refuse a form that is not the one of
    :data:`MOMENT_FORMS`, or one without the arrays it needs."""
    forms = {n: records[n].get("form") for n in MOMENT_FORMS if n in files}
    if not any(f is not None for f in forms.values()):
        return files
    for name, form in forms.items():
        if form != MOMENT_FORMS[name]:
            raise RafError("%s: arrays.%s.form must be %r (with the other moment in its form), "
                           "got %r" % (where, name, MOMENT_FORMS[name], form))
    if "optical_depth" not in files:
        raise RafError("%s: the moments' forms need arrays.optical_depth" % where)
    out = dict(files)
    mean = files["optical_depth_moment1"]
    for name in MOMENT_FORMS:
        out[name] = MomentPayload(name, files[name], files["optical_depth"], mean, where)
    return out


def _decoded_log(codes, offset, scale, posinf=False):
    """What a reader gets back from log codes: float32, then float64 for the methods."""
    return dequantize_log(codes, offset, scale, 16, posinf).astype(np.float32).astype(np.float64)


def _encode_ordered_depth(D, F, params, where):
    """The depth moment in png16-log, its codes chosen so that the mean depths a reader gets,
    ``D^ / F^`` with both decoded, come in the same order as the true ``D / F`` in every pixel
    (``docs/format.md``, "png16-log"): the modulation methods sort the bins by mean depth, and
    two bins of nearly equal depth swapped by rounding can change a modulated pixel by tens of
    levels. Each bin is quantised as usual; then, in the true order, a bin whose decoded mean
    depth is not above its predecessor's gets the smallest larger code that puts it above (a
    step of ``step`` in ln D, so a mean depth moves by at most a few steps in a run of ties)."""
    step = params["step"]
    height, width, bins = D.shape
    quantised = pool_map(lambda k: quantize_log(D[..., k], 16, step), range(bins))
    offset = np.array([q[1] for q in quantised])
    scale = np.array([q[2] for q in quantised])
    qf = log_levels(16, False)
    width_k = np.where(scale > 0, scale / qf, step)
    codes = np.stack([q[0].reshape(-1) for q in quantised], axis=1).astype(np.int64)
    # F as the reader decodes it (the same quantisation as the attenuation's planes).
    fq = [quantize_log(F[..., k], 16, step) for k in range(bins)]
    Fh = np.stack([_decoded_log(c, o, s).reshape(-1) for c, o, s in fq], axis=1)
    Ft = F.reshape(-1, bins).astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(Ft > 0, D.reshape(-1, bins).astype(np.float64) / Ft, np.inf)
    order = np.argsort(z, axis=1, kind="stable")
    rows = np.arange(z.shape[0])

    def decoded_z(k):
        d = dequantize_log(codes[rows, k], offset[k], scale[k], 16)
        d = d.astype(np.float32).astype(np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(Fh[rows, k] > 0, d / Fh[rows, k], np.inf)

    prev = decoded_z(order[:, 0])
    for i in range(1, bins):
        k = order[:, i]
        lit = np.isfinite(z[rows, k])
        for _ in range(64):
            cur = decoded_z(k)
            bad = lit & ~(cur > prev * (1.0 + 1e-6)) & (codes[rows, k] <= qf)
            if not bad.any():
                break
            target = prev[bad] * (1.0 + 1e-6) * Fh[rows[bad], k[bad]]
            with np.errstate(divide="ignore"):
                need = np.where(target > 0, np.floor((np.log(np.maximum(target, 1e-300))
                                                      - offset[k[bad]]) / width_k[k[bad]]) + 2, 1)
            codes[rows[bad], k[bad]] = np.clip(np.maximum(codes[rows[bad], k[bad]] + 1, need),
                                               1, qf + 1)
        prev = np.where(lit, decoded_z(k), prev)
    # A plane whose values were all 0 gets offset and scale from its bumped codes' needs.
    planes = [codes[:, k].reshape(height, width).astype(np.uint16) for k in range(bins)]
    rec, files = encode_codes(planes, offset, scale, 16, plane_files("depth_moment", bins),
                              level=params.get("level", DEFAULT_LEVEL),
                              what="%s: depth_moment" % where, transform="log")
    return {"encoding": LOG, "shape": list(D.shape), **rec}, files


# --------------------------------------------------------------------------- reading

def _finite_result(out, path_hint, where, allow_posinf=False):
    """Refuse a decoded array holding NaN or infinities (corrupt numbers in the metadata)."""
    bad = ~np.isfinite(out)
    if allow_posinf:
        bad &= ~np.isposinf(out)
    if bad.any():
        y, x = np.unravel_index(int(np.argmax(bad.reshape(out.shape[0], out.shape[1], -1)
                                             .any(axis=2))), out.shape[:2])
        raise RafError("%s: %s decodes to NaN or infinity (first at pixel (%d, %d))"
                       % (where, path_hint, x, y))
    return out


class Float32Payload:
    """A raw little-endian float32 file (``docs/format.md``, encoding float32)."""

    def __init__(self, directory, record, shape, name, where, allow_posinf):
        key = "arrays.%s" % name
        layout.require_keys(record, ("file", "dtype", "shape"), "%s: %s" % (where, key))
        if record["dtype"] != layout.DTYPE:
            raise RafError("%s: %s.dtype must be %r, got %r"
                           % (where, key, layout.DTYPE, record["dtype"]))
        self.directory = directory
        self.rel = layout.plain_relative(record["file"], key + ".file", where)
        self.path = directory / self.rel
        self.shape, self.where, self.allow_posinf = tuple(shape), where, allow_posinf
        expected = 4 * math.prod(shape)
        got = storefiles.size(directory, self.rel, "%s: %s" % (where, key))
        if got != expected:
            raise RafError("%s: %s is %d bytes, expected %d (float32, shape %r)%s"
                           % (where, self.path, got, expected, list(shape),
                              " - truncated?" if got < expected else ""))
        self.paths = [self.path]

    def load(self):
        data = np.frombuffer(storefiles.read_bytes(self.directory, self.rel, self.where,
                                                   limit=4 * math.prod(self.shape)),
                             dtype=layout.DTYPE)
        if data.size != math.prod(self.shape):
            raise RafError("%s: %s holds %d float32 values, expected %d (changed since it was "
                           "opened?)" % (self.where, self.path, data.size, math.prod(self.shape)))
        data = data.reshape(self.shape)
        bad = ~np.isfinite(data)
        if self.allow_posinf:
            bad &= ~np.isposinf(data)
        if bad.any():
            flat = bad.reshape(self.shape[0], self.shape[1], -1).any(axis=2)
            y, x = np.unravel_index(int(np.argmax(flat)), flat.shape)
            raise RafError("%s: %s holds %s (first at pixel (%d, %d))"
                           % (self.where, self.path,
                              "NaN or -inf" if self.allow_posinf else "NaN or infinity", x, y))
        return data


class PlanesPayload:
    """png16 / png8: one quantised gray PNG per bin (or one for T)."""

    def __init__(self, directory, record, shape, name, where, allow_posinf, encoding):
        self.shape = tuple(shape)
        planes = 1 if len(shape) == 2 else shape[2]
        self.planes = PlaneSet(directory, record, planes, shape[1], shape[0], where,
                               "arrays.%s" % name, allow_posinf, BITS.get(encoding, 16),
                               allow_log=encoding == LOG)
        if encoding == LOG and self.planes.transform != "log":
            raise RafError("%s: arrays.%s: encoding %s needs \"transform\": \"log\""
                           % (where, name, LOG))
        self.paths, self.where = self.planes.paths, where

    def load(self):
        out = self.planes.stack()
        return out.reshape(self.shape)


class GmmPayload:
    """gmm / gmm-fixed: a count image and K slots of parameter planes."""

    def __init__(self, directory, record, shape, name, where, encoding):
        key = "arrays.%s" % name
        need = ("components", "count", "weight", "mean", "sigma")
        layout.require_keys(record, need, "%s: %s" % (where, key))
        if len(shape) != 3:
            raise RafError("%s: %s: encoding %s is for (H, W, N) arrays" % (where, key, encoding))
        self.shape, self.where = tuple(shape), where
        height, width, _ = shape
        self.k = layout.check_int(record["components"], key + ".components", where, 1,
                                  MAX_COMPONENTS)
        self.directory = directory
        self.count_rel = layout.plain_relative(record["count"], key + ".count", where)
        self.count_path = directory / self.count_rel
        w, h, depth, color_type = storefiles.png_header(directory, self.count_rel,
                                                        "%s: %s.count" % (where, key))
        if (w, h, depth, color_type) != (width, height, 8, 0):
            raise RafError("%s: %s must be an 8-bit gray PNG of %dx%d, it is %d-bit colour type "
                           "%d, %dx%d" % (where, self.count_path, width, height, depth,
                                          color_type, w, h))
        self.weight = PlaneSet(directory, record["weight"], self.k, width, height, where,
                               key + ".weight")
        self.mean = PlaneSet(directory, record["mean"], self.k, width, height, where,
                             key + ".mean")
        if min(self.weight.offset) < 0:
            raise RafError("%s: %s.weight: offsets must be >= 0 (weights are light), got %r"
                           % (where, key, self.weight.offset))
        if encoding == "gmm":
            self.sigma = PlaneSet(directory, record["sigma"], self.k, width, height, where,
                                  key + ".sigma")
            if min(self.sigma.offset) <= 0:
                raise RafError("%s: %s.sigma: offsets must be > 0 (every decoded sigma is at "
                               "least its offset), got %r" % (where, key, self.sigma.offset))
            sets = (self.weight, self.mean, self.sigma)
        else:
            s = record["sigma"]
            if not layout.is_number(s) or not s > 0:
                raise RafError("%s: %s.sigma must be a number > 0 in gmm-fixed, got %r"
                               % (where, key, s))
            self.sigma = float(s)
            sets = (self.weight, self.mean)
        self.paths = [self.count_path] + [p for s in sets for p in s.paths]

    def load(self):
        height, width, bins = self.shape
        data = storefiles.read_bytes(self.directory, self.count_rel, self.where)
        try:
            count = decode_png(data, str(self.count_path))
        except RafError as exc:
            raise RafError("%s: %s" % (self.where, exc)) from None
        if count.shape != (height, width):
            raise RafError("%s: %s changed since the entry was opened" % (self.where,
                                                                           self.count_path))
        _gmm.check_counts(count, self.k, self.count_path, self.where)
        sets = [self.weight, self.mean] + ([self.sigma] if isinstance(self.sigma, PlaneSet)
                                           else [])
        jobs = [(s, j) for s in sets for j in range(self.k)]
        planes = pool_map(lambda job: job[0].plane(job[1]).reshape(-1), jobs)
        per = [np.stack(planes[i * self.k:(i + 1) * self.k], axis=1) for i in range(len(sets))]
        sigma = per[2] if len(per) == 3 else self.sigma
        out = _gmm.evaluate(count.reshape(-1), per[0], per[1], sigma, bins)
        out = out.astype(np.float32).reshape(self.shape)
        return _finite_result(out, "the mixture of %s" % self.count_path.parent, self.where)


class KdePayload:
    """kde: M quantised estimate planes and the bandwidth."""

    def __init__(self, directory, record, shape, name, where):
        key = "arrays.%s" % name
        layout.require_keys(record, ("bandwidth", "estimates"), "%s: %s" % (where, key))
        if len(shape) != 3:
            raise RafError("%s: %s: encoding kde is for (H, W, N) arrays" % (where, key))
        self.shape, self.where = tuple(shape), where
        h = record["bandwidth"]
        if not layout.is_number(h) or not h > 0:
            raise RafError("%s: %s.bandwidth must be a number > 0, got %r" % (where, key, h))
        self.bandwidth = float(h)
        self.estimates = PlaneSet(directory, record["estimates"], None, shape[1], shape[0],
                                  where, key + ".estimates")
        if len(self.estimates) > shape[2]:
            raise RafError("%s: %s.estimates: %d estimates for %d bins; at most one per bin"
                           % (where, key, len(self.estimates), shape[2]))
        self.paths = self.estimates.paths

    def load(self):
        height, width, bins = self.shape
        m = len(self.estimates)
        est = self.estimates.stack(np.float64).reshape(-1, m)
        out = (est @ _kde.decode_matrix(bins, m, self.bandwidth).T).astype(np.float32)
        return _finite_result(out.reshape(self.shape), "the estimates in %s"
                              % self.paths[0].parent, self.where)


def open_array(directory, record, shape, name, where, version):
    """Validate the record of array ``name`` (its files and their headers included); return a
    payload whose ``load()`` gives the float32 array of ``shape``.

    In format version 1 a record has no ``encoding`` key and is float32.
    """
    key = "arrays.%s" % name
    if not isinstance(record, dict):
        raise RafError("%s: %r must be an object, got %r" % (where, key, record))
    encoding = record.get("encoding", "float32" if version == 1 else None)
    if version == 1 and encoding != "float32":
        raise RafError("%s: %s.encoding %r needs format version 2; format version 1 stores "
                       "float32 only" % (where, key, encoding))
    if encoding not in ENCODINGS:
        raise RafError("%s: %s.encoding: unknown encoding %r; this raf package reads %s"
                       % (where, key, encoding, ", ".join(ENCODINGS)))
    if "shape" not in record:
        raise RafError("%s: %s: missing required key 'shape'" % (where, key))
    if record["shape"] != list(shape):
        raise RafError("%s: %s.shape is %r, expected %r from size and bins"
                       % (where, key, record["shape"], list(shape)))
    allow_posinf = name in layout.POSINF_PAYLOADS
    directory = Path(directory)
    if encoding == "float32":
        if "form" in record:
            raise RafError("%s: %s.form: float32 stores the moments themselves, not a form"
                           % (where, key))
        return Float32Payload(directory, record, shape, name, where, allow_posinf)
    if encoding in BITS or encoding == LOG:
        return PlanesPayload(directory, record, shape, name, where, allow_posinf, encoding)
    if encoding == LIGHT:
        return _light.LightPayload(directory, record, shape, name, where)
    if encoding == DEPTH:
        return _depth.DepthPayload(directory, record, shape, name, where)
    if encoding == "kde":
        return KdePayload(directory, record, shape, name, where)
    return GmmPayload(directory, record, shape, name, where, encoding)
