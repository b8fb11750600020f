"""Depth-layered RAFs: L interval attenuation functions per pixel, and their exact composition.

A layered entry keeps, for every pixel, the interval attenuation function (F, T, and D and Tau
when the entry has those channels) of each of L depth intervals of the ray instead of one RAF
(``docs/format.md``, "Depth layers"; the intervals are chosen per pixel, each holding about 1 / L
of the pixel's accumulated opacity, made of whole fine view-depth slabs, ``docs/conventions.md``
item 16). Each interval is a RAF of its own samples, with ``T_i`` counted from the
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
ARRAYS = ("attenuation", "transmittance", "depth_moment", "optical_depth")


def compose(layers):
    """Front-to-back composition of interval RAFs (contract section 7).

    ``layers`` is a sequence of objects or mappings with ``attenuation`` (..., N) and
    ``transmittance`` (...), and optionally ``depth_moment`` and ``optical_depth`` (present in
    every layer or in none), front first. Returns a dict of float64 arrays with the same keys
    (None for a channel the layers lack).
    """
    layers = list(layers)
    if not layers:
        raise RafError("compose: no layers")

    def get(layer, name):
        if isinstance(layer, dict):
            return layer.get(name)
        return getattr(layer, name, None)

    first = layers[0]
    F = np.array(get(first, "attenuation"), dtype=np.float64)
    T = np.array(get(first, "transmittance"), dtype=np.float64)
    D = get(first, "depth_moment")
    Tau = get(first, "optical_depth")
    D = None if D is None else np.array(D, dtype=np.float64)
    Tau = None if Tau is None else np.array(Tau, dtype=np.float64)
    for layer in layers[1:]:
        front = T[..., None]
        F += front * np.asarray(get(layer, "attenuation"), np.float64)
        if D is not None:
            D += front * np.asarray(get(layer, "depth_moment"), np.float64)
        if Tau is not None:
            Tau += np.asarray(get(layer, "optical_depth"), np.float64)
        T *= np.asarray(get(layer, "transmittance"), np.float64)
    return {"attenuation": F, "transmittance": T, "depth_moment": D, "optical_depth": Tau}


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
    """Method ``layered`` on float64 pixel blocks: ``blocks`` is one ``(F, T, D, Tau)`` per
    interval, front first (D, Tau None when absent), ``inner`` a single-interval method
    ``(F, T, D, Tau, s) -> (F', T')``. Each interval is modulated on its own and the results
    are composed exactly; returns ``(F', T')``."""
    Fp = Tp = None
    for F, T, D, Tau in blocks:
        f, t = inner(F, T, D, Tau, s)
        if Fp is None:
            Fp, Tp = np.array(f, dtype=np.float64), np.array(t, dtype=np.float64)
        else:
            Fp += Tp[:, None] * f
            Tp *= t
    return Fp, Tp
