"""Depth-layered RAFs: L interval attenuation functions per pixel, and their exact composition.

A layered entry keeps, for every pixel, the interval attenuation function (F, T, and D and Tau
when the entry has those channels) of each of L depth intervals of the ray instead of one RAF
(``docs/format.md``, "Depth layers"; the intervals are chosen per pixel, each holding about 1 / L
of ``ln(1 + C)``, C the optical depth accumulated from the front, made of whole fine view-depth
slabs, ``docs/conventions.md`` item 16; :func:`assign_intervals` mirrors the renderer's rule). Each interval is a RAF of its own samples, with ``T_i`` counted from the
interval's first sample, so the intervals compose front to back with the contract's operator
(section 7):

    F = F_f + T_f F_b      D = D_f + T_f D_b      T = T_f T_b      Tau = Tau_f + Tau_b

and the composition of all L is the pixel's RAF, exactly (up to float rounding). That is what
lets every reader and method work on a layered entry (its plain arrays are the composed RAF),
and what the ``layered`` modulation method uses: it modulates each interval with the best
single-interval method and composes the modulated intervals exactly. Inside an interval the
sample order is as unknown as in a plain RAF, but a bin met twice along the ray (the front and
the back of a shell) usually falls into two intervals, whose order is then known.
"""

import numpy as np

from . import options
from .errors import RafError

#: Most depth layers an entry may hold.
MAX_LAYERS = options.LIMITS["depth_layers"]["max"]

#: The arrays of an interval, in the order of the format.
ARRAYS = ("attenuation", "transmittance", "depth_moment", "optical_depth",
          "optical_depth_moment1", "optical_depth_moment2")
#: The arrays that compose by plain addition (sums over samples of the optical depth).
SUMS = ("optical_depth", "optical_depth_moment1", "optical_depth_moment2")


#: Fine view-depth slabs rendered per depth layer, and the most of one render
#: (``Library/Core/rafDepthIntervals.h``: FineSlabsPerLayer, MaxFineSlabs).
FINE_SLABS_PER_LAYER = 8
MAX_FINE_SLABS = 256
#: Units of the fixed-point optical depth (2^-24), and the cap of one sample's optical depth.
FIXED_DEPTH_SCALE = float(1 << 24)
MAX_SAMPLE_DEPTH = 64.0


def fine_slab_count(layers):
    """K, the fine slabs of a render with ``layers`` depth layers: 8 per layer, at most 256 (a
    multiple of L); 1 for L = 1 (``fineSlabCount``)."""
    if layers <= 1:
        return 1
    return layers * max(1, min(FINE_SLABS_PER_LAYER, MAX_FINE_SLABS // layers))


def fixed_optical_depth(tau):
    """Samples' optical depths ``-ln(1 - alpha)`` in fixed point (``fixedOpticalDepth``):
    ``round(min(tau, 64) 2^24)`` as uint64, 0 for NaN and tau <= 0. Their sums are exact."""
    t = np.asarray(tau, np.float64)
    with np.errstate(invalid="ignore"):
        ok = t > 0
    t = np.where(ok, np.minimum(np.where(ok, t, 0.0), MAX_SAMPLE_DEPTH), 0.0)
    # llround: halves away from zero (np.round would round them to even)
    return np.floor(t * FIXED_DEPTH_SCALE + 0.5).astype(np.uint64)


def assign_intervals(depth, L):
    """The interval of each fine slab of each pixel (``assignIntervals``, conventions item 16):
    ``depth`` (P, K) uint64 holds the slabs' fixed-point optical depths ``q_j``, front first.
    With ``C_j = q_0 + ... + q_j`` (``C_-1 = 0``) and ``g(c) = ln(1 + c 2^-24)``, slab j goes to
    interval ``min(L - 1, floor(L (g(C_{j-1}) + g(C_j)) / 2 / g(C_{K-1})))``: the interval closes
    at equal steps of the logarithm of one plus the optical depth accumulated from the front, so
    a stretch that is nearly opaque is still cut into several intervals. All 0 for an empty
    pixel or L = 1. Returns int64 (P, K), non-decreasing along each row."""
    q = np.asarray(depth, np.uint64)
    if q.ndim == 1:
        return assign_intervals(q[None, :], L)[0]
    C = np.cumsum(q, axis=1, dtype=np.uint64)   # exact integers
    total = C[:, -1:]
    if L <= 1:
        return np.zeros(q.shape, np.int64)
    g_after = np.log1p(C.astype(np.float64) / FIXED_DEPTH_SCALE)
    g_before = np.concatenate([np.zeros((q.shape[0], 1)), g_after[:, :-1]], axis=1)
    g_all = g_after[:, -1:]
    with np.errstate(invalid="ignore", divide="ignore"):
        l = np.floor(L * (0.5 * (g_before + g_after)) / g_all)
    l = np.where(total > 0, l, 0.0)
    return np.clip(np.nan_to_num(l), 0, L - 1).astype(np.int64)


def interval_fractions(L):
    """The L + 1 fractions ``0, 1/L, ..., 1`` of ``ln(1 + C)`` (C the pixel's optical depth from
    the front, relative to the whole ray's) at which the intervals close: a layered store's
    ``boundaries`` (``intervalFractions``)."""
    return [l / L for l in range(L + 1)]


def compose(layers):
    """Front-to-back composition of interval RAFs (contract section 7).

    ``layers`` is a sequence of objects or mappings with ``attenuation`` (..., N) and
    ``transmittance`` (...), and optionally ``depth_moment``, ``optical_depth`` and the moments
    ``optical_depth_moment1/2`` (each present in every layer or in none), front first:
    ``F = F_f + T_f F_b``, ``D = D_f + T_f D_b``, ``T = T_f T_b``, and Tau, M1, M2 add. Returns a
    dict of float64 arrays with the keys of ``ARRAYS`` (None for a channel the layers lack).
    """
    layers = list(layers)
    if not layers:
        raise RafError("compose: no layers")

    def get(layer, name):
        if isinstance(layer, dict):
            return layer.get(name)
        return getattr(layer, name, None)

    first = layers[0]
    out = {}
    for name in ARRAYS:
        v = get(first, name)
        out[name] = None if v is None else np.array(v, dtype=np.float64)
    F, T, D = out["attenuation"], out["transmittance"], out["depth_moment"]
    for layer in layers[1:]:
        front = T[..., None]
        F += front * np.asarray(get(layer, "attenuation"), np.float64)
        if D is not None:
            D += front * np.asarray(get(layer, "depth_moment"), np.float64)
        for name in SUMS:
            if out[name] is not None:
                out[name] += np.asarray(get(layer, name), np.float64)
        T *= np.asarray(get(layer, "transmittance"), np.float64)
    return out


def slab_boundaries(camera, lo, hi, count):
    """The ``count`` + 1 view depths bounding equal view-depth slabs of a box: the renderer's fine
    slabs with ``count`` = K (``docs/conventions.md`` item 16).

    View depth is ``z(p) = (p - position) . f`` with f the unit view direction: the distance of
    a point from the plane through the eye perpendicular to the view. The slabs divide
    ``[z_min, z_max]``, the depths of the box's 8 corners (``z_min`` no less than 0: samples
    lie in front of the eye), into ``count`` equal parts. A camera dict has VTK's
    ``position`` and ``focal_point``.
    """
    p = np.asarray(camera["position"], np.float64)
    f = np.asarray(camera["focal_point"], np.float64) - p
    n = np.linalg.norm(f)
    if not n > 0:
        raise RafError("slab_boundaries: position and focal point coincide")
    f /= n
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])], np.float64)
    z = (corners - p) @ f
    z0, z1 = max(0.0, float(z.min())), max(0.0, float(z.max()))
    return [z0 + (z1 - z0) * l / count for l in range(count)] + [z1]


def layer_of_depth(z, boundaries):
    """Layer index of view depths ``z``: ``clamp(floor((z - z_0) / (z_L - z_0) * L), 0, L - 1)``
    (all 0 when the slabs have no thickness)."""
    count = len(boundaries) - 1
    z0, z1 = boundaries[0], boundaries[-1]
    z = np.asarray(z, np.float64)
    if not z1 > z0:
        return np.zeros(z.shape, dtype=np.int64)
    return np.clip(np.floor((z - z0) / (z1 - z0) * count), 0, count - 1).astype(np.int64)


def check_boundaries(boundaries, count, where):
    """Validate L + 1 finite, non-decreasing depths; return them as floats."""
    if (not isinstance(boundaries, (list, tuple)) or len(boundaries) != count + 1
            or not all(isinstance(b, (int, float)) and not isinstance(b, bool)
                       and np.isfinite(b) for b in boundaries)):
        raise RafError("%s: 'boundaries' must be a list of %d finite numbers (one more than the "
                       "layers), got %r" % (where, count + 1, boundaries))
    b = [float(x) for x in boundaries]
    if any(b1 < b0 for b0, b1 in zip(b, b[1:])):
        raise RafError("%s: 'boundaries' must not decrease, got %r" % (where, boundaries))
    return b


def modulate_blocks(blocks, s, inner):
    """Method ``layered`` on float64 pixel blocks: ``blocks`` is one tuple of arrays per
    interval, front first (``(F, T, D, Tau)``, D and Tau None when absent, or any tuple that
    ``inner`` takes), ``inner`` a single-interval method ``(*block, s) -> (F', T')``. Each
    interval is modulated on its own and the results are composed exactly; returns
    ``(F', T')``."""
    Fp = Tp = None
    for block in blocks:
        f, t = inner(*block, s)
        if Fp is None:
            Fp, Tp = np.array(f, dtype=np.float64), np.array(t, dtype=np.float64)
        else:
            Fp += Tp[:, None] * f
            Tp *= t
    return Fp, Tp
