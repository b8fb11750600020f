"""Encoding ``png-light``: F and T quantised on a curve of the light they leave reaching the
bins behind, with steps as fine as opacity modulation needs there (``docs/format.md``,
"png-light").

Scaling the opacity of the samples by s changes the light reaching a layer from L to about
L^s, so an error e in L becomes about ``s L^(s-1) e``: for factors 0.2..2 an error counts most
(x2) where L is near 1 and grows like ``0.2 L^-0.8`` where little light is left. A value x = T,
or x = F_k + T (the least light that can reach bin k, whatever the order of the layers), is
therefore stored as the code of ``G(x)``, uniform in

    G(x) = x^a                             x <= x0
    G(x) = x0^a + a x0^(a-1) (x - x0)      x > x0        (a = 0.2, x0 = 0.1^(1/(1-a)))

whose slope follows ``max(0.2 x^-0.8, 2)`` (the knee x0 is where the two meet). T's code is
``qT = round(G(T) / w)``; F_k's code is ``round((G(F_k + T^) - qT w) / w)``, relative to the
decoded T^ of the same pixel, so that zero light is code 0 and ``F^_k = G^-1((qT + q) w) - T^``.

Codes are stored as 8-bit gray PNGs: W x H when every code of the plane is below 256, else
W x 2H with the low bytes in the first H rows and the high bytes in the last H (deflate codes the
two halves apart, which the interleaved bytes of a 16-bit PNG do not let it do).
"""

import numpy as np

from .. import layout, storefiles
from ..errors import RafError
from ..png import decode_png, encode_png
from .planes import DEFAULT_LEVEL, PNG_OPTIONS, pool_map

ENCODING = "png-light"
#: The exponent a of the curve and its knee x0 (slope 2 there).
POWER = 0.2
KNEE = 0.1 ** (1.0 / (1.0 - POWER))
#: Default step w of G per code, and its allowed range.
DEFAULT_STEP = 0.003
STEP_RANGE = (1e-4, 0.1)
MAX_CODE = 65535


def curve(x, a, knee):
    """G(x), float64."""
    x = np.maximum(np.asarray(x, np.float64), 0.0)
    g0, slope = knee ** a, a * knee ** (a - 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(x <= knee, x ** a, g0 + slope * (x - knee))


def inverse(y, a, knee):
    """G^-1(y), float64."""
    y = np.maximum(np.asarray(y, np.float64), 0.0)
    g0, slope = knee ** a, a * knee ** (a - 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(y <= g0, y ** (1.0 / a), knee + (y - g0) / slope)


def effective_step(step, largest, a=POWER, knee=KNEE):
    """The step actually used: ``step``, or larger when the largest x would need more codes."""
    need = float(curve(largest, a, knee)) / MAX_CODE
    return max(step, need)


def quantize(F, T, step, a=POWER, knee=KNEE):
    """Codes of F (H, W, N) and T (H, W) and the step used: ``(codes_F, codes_T, w)``."""
    T = np.asarray(T, np.float64)
    F = np.asarray(F, np.float64)
    largest = float(max(T.max(initial=0.0), (F + T[..., None]).max(initial=0.0)))
    w = effective_step(step, largest, a, knee)
    qT = np.clip(np.floor(curve(T, a, knee) / w + 0.5), 0, MAX_CODE)
    That = inverse(qT * w, a, knee)
    base = qT * w
    q = np.floor((curve(F + That[..., None], a, knee) - base[..., None]) / w + 0.5)
    q = np.clip(q, 0, MAX_CODE - qT[..., None])
    q[F <= 0] = 0
    return q.astype(np.uint16), qT.astype(np.uint16), w


def decode_t(qT, w, a=POWER, knee=KNEE):
    """T^ (float64) of T's codes."""
    return inverse(np.asarray(qT, np.float64) * w, a, knee)


def decode_f(q, qT, w, a=POWER, knee=KNEE):
    """F^ (float64) of one bin's codes ``q`` (H, W) (or all bins, (H, W, N)) and T's codes."""
    qT = np.asarray(qT, np.float64)
    q = np.asarray(q, np.float64)
    if q.ndim == qT.ndim + 1:
        qT = qT[..., None]
    That = inverse(qT * w, a, knee)
    out = np.maximum(inverse((qT + q) * w, a, knee) - That, 0.0)
    out[q == 0] = 0.0
    return out


def split_image(codes):
    """The 8-bit image of a plane of codes: W x H, or W x 2H (low bytes, then high bytes)."""
    c = np.asarray(codes, np.uint16)
    if int(c.max(initial=0)) < 256:
        return c.astype(np.uint8)
    return np.concatenate([(c & 0xFF).astype(np.uint8), (c >> 8).astype(np.uint8)], axis=0)


def joined_codes(image, height, where):
    """The codes of a plane's 8-bit image (see :func:`split_image`)."""
    if image.shape[0] == height:
        return image.astype(np.uint16)
    if image.shape[0] == 2 * height:
        return image[:height].astype(np.uint16) | (image[height:].astype(np.uint16) << 8)
    raise RafError("%s: must be %d or %d rows high, it has %d" % (where, height, 2 * height,
                                                                  image.shape[0]))


def plane_png(codes, level, what):
    return encode_png(split_image(codes), what, level=level, **PNG_OPTIONS)


def encode(F, T, params, where, f_files, t_file):
    """Records and files of F and T in png-light: ``(record_F, record_T, files)``."""
    qF, qT, w = quantize(F, T, params["step"])
    level = params.get("level", DEFAULT_LEVEL)
    common = {"encoding": ENCODING, "step": w, "power": POWER, "knee": KNEE}
    images = [qT] + [qF[..., k] for k in range(qF.shape[2])]
    names = [t_file] + list(f_files)
    done = pool_map(lambda i: plane_png(images[i], level, "%s: %s" % (where, names[i])),
                    range(len(images)))
    record_t = {**common, "shape": list(T.shape), "files": [t_file]}
    record_f = {**common, "shape": list(F.shape), "files": list(f_files),
                "transmittance": t_file}
    return record_f, record_t, dict(zip(names, done))


def decoded(F, T, params):
    """What a reader gets back for F and T (float32 rounded, as float64): for the encoders of
    the channels whose codes depend on the decoded F."""
    qF, qT, w = quantize(F, T, params["step"])
    return (decode_f(qF, qT, w).astype(np.float32).astype(np.float64),
            decode_t(qT, w).astype(np.float32).astype(np.float64))


def _number(record, key, lo, hi, where):
    v = record.get(key)
    if not layout.is_number(v) or not lo <= v <= hi:
        raise RafError("%s: %r must be a number in [%g, %g], got %r" % (where, key, lo, hi, v))
    return float(v)


class LightPayload:
    """A png-light array: T's plane, or F's N planes (decoded against T's)."""

    def __init__(self, directory, record, shape, name, where):
        key = "arrays.%s" % name
        self.where = "%s: %s" % (where, key)
        layout.require_keys(record, ("files", "step", "power", "knee"), self.where)
        self.shape, self.directory = tuple(shape), directory
        self.step = _number(record, "step", STEP_RANGE[0] / 2, 1.0, self.where)
        self.power = _number(record, "power", 0.01, 1.0, self.where)
        self.knee = _number(record, "knee", 1e-9, 1.0, self.where)
        planes = 1 if len(shape) == 2 else shape[2]
        files = record["files"]
        if not isinstance(files, list) or len(files) != planes:
            raise RafError("%s: 'files' must list %d file names" % (self.where, planes))
        if len(shape) == 3:
            if name != "attenuation":
                raise RafError("%s: png-light holds only attenuation and transmittance"
                               % self.where)
            layout.require_keys(record, ("transmittance",), self.where)
            files = files + [record["transmittance"]]
        elif name != "transmittance":
            raise RafError("%s: png-light holds only attenuation and transmittance" % self.where)
        self.files, self.paths = [], []
        height, width = shape[0], shape[1]
        for i, f in enumerate(files):
            rel = layout.plain_relative(f, "%s.files[%d]" % (key, i), where)
            storefiles.code_plane_header(directory, rel, self.where, width, height)
            self.files.append(rel)
            self.paths.append(directory / rel)
        if len(shape) == 3:
            self.paths.pop()  # T's plane belongs to the transmittance (sizes, copies)

    def codes(self, i):
        data = storefiles.read_bytes(self.directory, self.files[i], self.where)
        try:
            image = decode_png(data, str(self.directory / self.files[i]))
        except RafError as exc:
            raise RafError("%s: %s" % (self.where, exc)) from None
        return joined_codes(image, self.shape[0], "%s: %s" % (self.where, self.directory / self.files[i]))

    def load(self):
        a, knee, w = self.power, self.knee, self.step
        if len(self.shape) == 2:
            out = decode_t(self.codes(0), w, a, knee)
        else:
            qT = self.codes(len(self.files) - 1).astype(np.float64)
            out = np.empty(self.shape, np.float64)

            def one(k):
                out[..., k] = decode_f(self.codes(k), qT, w, a, knee)

            pool_map(one, range(self.shape[2]))
        if not np.isfinite(out).all() or out.max(initial=0.0) > 3.4e38:
            raise RafError("%s: codes decode beyond float32's range" % self.where)
        return out.astype(np.float32)


__all__ = ["ENCODING", "quantize", "decode_f", "decode_t", "encode", "decoded", "LightPayload"]
