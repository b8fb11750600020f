"""Encoding ``png-depth``: each bin's optical depth as a layer in bin order, coded front to back
with a step that follows how far opacity modulation can move a pixel (``docs/format.md``,
"png-depth").

Per pixel, bin k is taken as a layer reached by the light ``L_k`` the bins in front of it leave
(bin 0 in front, ``L_0 = 1``), of optical depth ``tau_k = -ln(1 - F_k / L_k)`` (what method
``layers`` reads). Scaling its opacity by s in [0.2, 2] moves a modulated colour by at most
``s L'_k exp(-s tau_k)`` per unit of ``tau_k``, where the modulated light reaching it, ``L'_k``,
is at most ``L_k^0.2``. So ``tau_k`` is coded uniformly in ``u = phi(tau_k) L^_k^0.2 / step``
(``L^_k`` the light the *decoded* bins in front leave, which the reader knows too), with
``phi' = max_{s in [0.2, 2]} s exp(-s tau)``: one code moves any modulated pixel by at most
``step``. T is not stored: it is the light the decoded bins leave, ``L^_N``.

The rounding error of each bin's optical depth is carried into the next non-empty bin (a
sigma-delta quantiser: the optical depth in front of every bin stays within about a code of
the true one instead of the errors adding up along the ray), moving a code by at most half a
code, since a bin scaled by 2 behind one scaled by 0.2 must not take on its neighbour's error.
An empty bin is code 0 (decoded exactly 0), an opaque one the top code ``ceil(PHI_INF scale)``.

The coding assumes an attenuation function, ``T + sum_k F_k = 1`` in every pixel (what a
renderer makes). An entry whose pixels stray further than ``SUM_TOLERANCE`` stores F and T in
``png-light`` instead (:func:`applies`).

Codes are stored as png-light stores its planes: 8-bit gray PNGs, W x H when every code of the
plane is below 256, else W x 2H (low bytes, then high bytes).
"""

import math

import numpy as np

from .. import layout, storefiles
from ..errors import RafError
from ..layers import layer_optical_depths
from ..png import decode_png
from .light import joined_codes, plane_png
from .planes import pool_map

ENCODING = "png-depth"
#: Default step (largest move of a modulated colour per code) and its allowed range.
DEFAULT_STEP = 0.006
STEP_RANGE = (1e-4, 0.1)
#: Default zlib level: planes 1.8-3.3 % larger than at level 9 on the real volumes, and the C++
#: writer 1.5-3x faster (docs/format.md, "png-depth").
DEFAULT_LEVEL = 6
#: L^POWER: the most light a bin can receive when every bin in front is scaled by 0.2.
POWER = 0.2
#: How far ``T + sum F`` may be from 1 for the coding to apply (float32 renderers: ~1e-6).
SUM_TOLERANCE = 1e-3
#: The carried rounding error moves a code by at most this much.
CARRY_LIMIT = 0.5
MAX_CODE = 65535
#: phi at the ends of its three pieces: 1 - exp(-2 t) up to t = 0.5, then ln(t / 0.5) / e up to
#: t = 5, then exp(-1) - exp(-0.2 t) more (each piece's slope is the largest s exp(-s t) there).
#: (math's correctly rounded constants, as the C++ and TypeScript readers write them)
E1 = math.exp(-1.0)
PHI_1 = 1.0 - E1
PHI_2 = PHI_1 + math.log(10.0) / math.e
PHI_INF = PHI_2 + E1
TINY = 1e-300


def phi(t):
    """The code curve of an optical depth, increasing from phi(0) = 0 to PHI_INF (float64)."""
    t = np.asarray(t, np.float64)
    with np.errstate(over="ignore"):
        near = -np.expm1(-2.0 * np.minimum(t, 0.5))
        middle = PHI_1 + np.log(np.clip(t, 0.5, 5.0) / 0.5) / math.e
        far = PHI_2 + E1 - np.exp(-0.2 * np.maximum(t, 5.0))
    return np.where(t <= 0.5, near, np.where(t <= 5.0, middle, far))


def phi_inverse(u):
    """phi^-1 (float64); +inf at and above PHI_INF."""
    u = np.asarray(u, np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        near = -0.5 * np.log1p(-np.minimum(u, PHI_1))
        middle = 0.5 * np.exp((np.clip(u, PHI_1, PHI_2) - PHI_1) * math.e)
        far = -5.0 * np.log(np.maximum(PHI_2 + E1 - u, TINY))
    return np.where(u <= PHI_1, near, np.where(u <= PHI_2, middle, far))


def scale_of(reach, step):
    """Codes per unit of phi for a bin reached by light ``reach``."""
    return np.maximum(reach, TINY) ** POWER / step


def applies(F, T):
    """Whether every pixel is an attenuation function (``T + sum F`` within SUM_TOLERANCE of 1)."""
    total = np.asarray(T, np.float64) + np.asarray(F, np.float64).sum(axis=2)
    return bool(np.all(np.abs(total - 1.0) <= SUM_TOLERANCE))


def bin_major_optical_depths(F, T):
    """F (H, W, N) and each bin's optical depth as a layer in bin order
    (:func:`raf.layers.layer_optical_depths`), both float64 (N, H W), each bin's pixels
    contiguous."""
    bins = F.shape[-1]
    f = np.asarray(F, np.float64).reshape(-1, bins)
    tau = layer_optical_depths(f, np.asarray(T, np.float64).reshape(-1))
    return np.ascontiguousarray(f.T), np.ascontiguousarray(tau.T)


def quantize(F, T, step):
    """Codes (H, W, N) uint16 of F and T (an attenuation function) at ``step``.

    Bin-major (each bin's pixels contiguous), with the light reaching each bin summed from the
    back in the order of :func:`raf.layers.light_reaching` (the C++ writer's too)."""
    height, width, bins = F.shape
    f, tau = bin_major_optical_depths(F, T)
    reach = np.ones(f.shape[1])
    carry = np.zeros(f.shape[1])
    codes = np.zeros(f.shape, np.uint16)
    for k in range(bins):
        lit = f[k] > 0.0
        t = tau[k]
        scale = scale_of(reach, step)
        top = np.ceil(PHI_INF * scale)
        opaque = np.isinf(t)
        t0 = np.where(opaque, 0.0, t)
        u = phi(t0) * scale
        u = np.clip(phi(np.maximum(t0 + carry, 0.0)) * scale, u - CARRY_LIMIT, u + CARRY_LIMIT)
        q = np.where(opaque, top, np.minimum(np.floor(u + 0.5), top - 1))
        q[~lit] = 0
        q = np.minimum(q, MAX_CODE)
        t_hat = decode_tau(q, scale, top)
        used = lit & ~opaque
        with np.errstate(invalid="ignore"):
            carry = np.where(used, carry + t - t_hat, carry)
        codes[k] = q
        reach = reach * np.exp(-t_hat)
    return np.ascontiguousarray(codes.T).reshape(height, width, bins)


def decode_tau(q, scale, top):
    """The optical depth of codes ``q`` at ``scale`` (top code and above: opaque)."""
    q = np.asarray(q, np.float64)
    return np.where(q >= top, np.inf, phi_inverse(q / scale))


def decode(planes, step):
    """F^ (H, W, N) and T^ (H, W), float64, of the bins' code planes (front to back)."""
    height, width = planes[0].shape
    reach = np.ones(height * width)
    F = np.empty((height * width, len(planes)))
    for k, plane in enumerate(planes):
        scale = scale_of(reach, step)
        t_hat = decode_tau(plane.reshape(-1), scale, np.ceil(PHI_INF * scale))
        F[:, k] = reach * -np.expm1(-t_hat)
        reach = reach * np.exp(-t_hat)
    return F.reshape(height, width, len(planes)), reach.reshape(height, width)


def encode(F, T, params, where, f_files):
    """Records and files of F and T in png-depth: ``(record_F, record_T, files)``."""
    step = params["step"]
    codes = quantize(F, T, step)
    level = params.get("level", DEFAULT_LEVEL)
    done = pool_map(lambda k: plane_png(codes[..., k], level, "%s: %s" % (where, f_files[k])),
                    range(codes.shape[2]))
    common = {"encoding": ENCODING, "step": step, "files": list(f_files)}
    return ({**common, "shape": list(F.shape)}, {**common, "shape": list(T.shape)},
            dict(zip(f_files, done)))


def decoded(F, T, params):
    """What a reader gets back for F and T (float32 rounded, as float64)."""
    codes = quantize(F, T, params["step"])
    Fh, Th = decode([codes[..., k] for k in range(codes.shape[2])], params["step"])
    return Fh.astype(np.float32).astype(np.float64), Th.astype(np.float32).astype(np.float64)


class DepthPayload:
    """A png-depth array: F (the bins' planes decoded front to back) or T (the light they
    leave; its record lists the same planes, which belong to F for sizes and copies)."""

    def __init__(self, directory, record, shape, name, where):
        key = "arrays.%s" % name
        self.where = "%s: %s" % (where, key)
        if name not in ("attenuation", "transmittance"):
            raise RafError("%s: png-depth holds only attenuation and transmittance" % self.where)
        if len(shape) != (3 if name == "attenuation" else 2):
            raise RafError("%s: png-depth's %s must be %s" % (self.where, name,
                                                              "(H, W, N)" if name == "attenuation"
                                                              else "(H, W)"))
        layout.require_keys(record, ("files", "step"), self.where)
        self.shape, self.directory = tuple(shape), directory
        st = record["step"]
        if not layout.is_number(st) or not STEP_RANGE[0] <= st <= STEP_RANGE[1]:
            raise RafError("%s: 'step' must be a number in [%g, %g], got %r"
                           % (self.where, STEP_RANGE[0], STEP_RANGE[1], st))
        self.step = float(st)
        files = record["files"]
        if not isinstance(files, list) or not files or (len(shape) == 3
                                                        and len(files) != shape[2]):
            raise RafError("%s: 'files' must list %s file names, one per bin"
                           % (self.where, shape[2] if len(shape) == 3 else "the bins'"))
        if len(files) > layout.MAX_BINS:
            raise RafError("%s: 'files' lists %d planes, more than %d bins"
                           % (self.where, len(files), layout.MAX_BINS))
        self.files, paths = [], []
        height, width = shape[0], shape[1]
        for i, f in enumerate(files):
            rel = layout.plain_relative(f, "%s.files[%d]" % (key, i), where)
            storefiles.code_plane_header(directory, rel, self.where, width, height)
            self.files.append(rel)
            paths.append(directory / rel)
        self.paths = paths if name == "attenuation" else []

    def codes(self, i):
        path = self.directory / self.files[i]
        data = storefiles.read_bytes(self.directory, self.files[i], self.where)
        try:
            image = decode_png(data, str(path))
        except RafError as exc:
            raise RafError("%s: %s" % (self.where, exc)) from None
        return joined_codes(image, self.shape[0], "%s: %s" % (self.where, path))

    def load(self):
        planes = pool_map(self.codes, range(len(self.files)))
        F, T = decode(planes, self.step)
        out = F if len(self.shape) == 3 else T
        if not np.isfinite(out).all():
            raise RafError("%s: codes decode to NaN or infinity" % self.where)
        return out.astype(np.float32)


__all__ = ["ENCODING", "DEFAULT_STEP", "DEFAULT_LEVEL", "STEP_RANGE", "applies", "quantize", "decode", "encode",
           "decoded", "DepthPayload"]
