"""Images from a RAF: ``I = sum_k C(k) F(k) + T B`` (section 8 of the contract).

With colours constant inside each bin this equals direct volume rendering with the same
sampling, so recolouring a stored RAF needs no access to the volume. Changing the opacity
as well needs a model of the order of the samples along each ray, which the RAF does not keep:
:mod:`raf.modulation` holds those models, and :func:`reconstruct` applies one on request.
"""

import numpy as np

from .errors import RafError
from .tf import sample_colors

#: Pixels per block in :func:`reconstruct`: F is converted to float64 one block at a time so
#: that a 1024 x 1024 x 64 RAF needs 32 MiB of scratch rather than a 512 MiB float64 copy.
_BLOCK = 1 << 16


def background_color(value, name="background"):
    """Validate a background colour: three numbers in [0, 1]; return a float64 (3,) array."""
    try:
        b = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise RafError("%s must be three numbers r, g, b in [0, 1], got %r"
                       % (name, value)) from None
    if b.shape != (3,) or not np.all(np.isfinite(b)) or b.min() < 0.0 or b.max() > 1.0:
        raise RafError("%s must be three numbers r, g, b in [0, 1], got %r" % (name, value))
    return b


def composite(rgb, transmittance, background):
    """``rgb + T * background``: premultiplied colour over a background, float64 (H, W, 3)."""
    b = background_color(background)
    return np.asarray(rgb, dtype=np.float64) + np.asarray(transmittance, np.float64)[..., None] * b


def reconstruct(r, colors, background=(0.0, 0.0, 0.0), opacity_scale=None, method="auto",
                tf_range="bins"):
    """The image of RAF ``r`` (an :class:`~raf.Entry` or a one-entry :class:`~raf.Store`).

    ``colors`` is anything :func:`raf.sample_colors` takes: an (N, 3) array of bin colours in
    [0, 1], a :class:`~raf.TransferFunction` or ParaView preset file (points in data units), or
    a colour-map name (defined on [0, 1], rescaled to the RAF's range); functions are sampled
    at the bin centres. A preset is rescaled to the bin range as ParaView applies presets, or
    used with its own values with ``tf_range="preset"`` (a new opacity preset likewise).
    ``background`` is an RGB triple in [0, 1].

    ``opacity_scale`` modulates the opacity (contract section 9): a number for every bin, N
    numbers (one factor ``s_k >= 0`` per bin, ``alpha' = 1 - (1 - alpha)^s_k``), or a new opacity
    transfer function (preset path or :class:`~raf.TransferFunction`; the factors are derived
    as :func:`raf.modulation.opacity_scale_from_opacity` documents). The RAF does not keep the
    order of the samples, so the modulated image is a model; ``method`` chooses it: ``layers``
    (bins as layers in scalar order, the original baseline), ``depth`` (layers by mean depth,
    needs the ``depth_moment`` channel), ``consistent`` (needs ``depth_moment`` and
    ``optical_depth``), or ``auto`` (the best the entry holds). See :mod:`raf.modulation`.
    Factors all equal to 1 give exactly the unmodulated image, factors all 0 the background.

    Returns float64 (H, W, 3), row 0 at the top; values lie in [0, 1] up to float rounding
    (``sum_k F(k) + T = 1``). Colours, background, factors and method are validated before any
    payload is read.
    """
    from . import modulation

    try:
        bins, rng = r.bins, r.range
    except AttributeError:
        raise RafError("reconstruct: expected a raf.Entry or a one-entry raf.Store, got %s"
                       % type(r).__name__) from None
    c = sample_colors(colors, bins, rng, tf_range)
    b = background_color(background)
    s = modulation.opacity_scale(opacity_scale, r, tf_range=tf_range)
    method = modulation.check_method(method, modulation.channels_of(r) if s is not None else None)
    f = r.attenuation
    height, width, bins = f.shape
    if not modulation.is_identity(s):
        out = np.empty((height * width, 3))
        for start, stop, Fp, Tp in modulation.modulate(r, s, method):
            np.matmul(Fp, c, out=out[start:stop])
            out[start:stop] += Tp[:, None] * b
        return out.reshape(height, width, 3)
    flat = f.reshape(-1, bins)
    out = np.empty((flat.shape[0], 3))
    for start in range(0, flat.shape[0], _BLOCK):
        np.matmul(flat[start:start + _BLOCK].astype(np.float64), c, out=out[start:start + _BLOCK])
    out = out.reshape(height, width, 3)
    out += np.asarray(r.transmittance, np.float64)[..., None] * b
    return out
