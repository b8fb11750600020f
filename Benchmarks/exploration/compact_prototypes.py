"""Quantisers measured by ``compact.py`` before they become store encodings: each turns F and T
into integer code planes (stored as the 8-bit PNG planes of ``png-light``) and gives back what a
reader would decode, so that their size and their error under opacity modulation are measured
exactly as an encoding's would be, without a reader in three languages first.

``optical-depth``: per pixel, the optical depth ``tau_k = -ln(1 - F_k / L_k)`` of each bin taken
as a layer in bin order (``L_k = T + sum_{j >= k} F_j``, the light reaching it: what method
``layers`` reads), coded front to back. The step follows how much an error in ``tau_k`` can
move a modulated pixel for any factors s in [0.2, 2]: the derivative of the pixel's colour by
``tau_k`` is at most ``s_k L'_k exp(-s_k tau_k)``, where ``L'_k``, the modulated light reaching
bin k, is at most ``L_k^0.2`` (every bin in front scaled by 0.2). So the code of ``tau_k`` is
uniform in ``phi(tau_k) L^_k^0.2`` (``L^_k`` the light the decoded bins in front leave), with
``phi' = max_{s in [0.2, 2]} s exp(-s tau)``: every code step moves any modulated colour by at
most ``step``. T is not stored: it is what the decoded bins leave, ``L^_N``. With ``feedback``
the rounding error of each bin's optical depth is carried into the next non-empty bin, so the
decoded optical depth in front of every bin stays within one step of the true one (a sigma-delta
quantiser: errors do not add up along the ray for factors that change little between bins);
the carried error moves a code by at most ``carry_limit`` (half a code), since a bin scaled by 2
behind one scaled by 0.2 must not take on its coarse neighbour's error.
Empty bins (F_k = 0) stay exactly empty; an opaque bin (tau = inf) gets the top code.

The prototype became encoding ``png-depth`` (``raf/encodings/depth.py``): with feedback and a
carry limit of half a code it is that encoder's quantiser and decoder, called here. What the
encoder does not have stays here as variants of its loop (:func:`quantize_variant`): no
feedback, other carry limits, and the snapping and dead zone that ``compact_variants.py``
measures.
"""

import numpy as np

from raf.encodings import depth
from raf.encodings.depth import PHI_INF, phi, phi_inverse  # noqa: F401  (the curve, for the tests)


def quantize_variant(F, T, step, feedback=True, carry_limit=depth.CARRY_LIMIT, snap=0.5,
                     dead=0.5):
    """Codes (H, W, N) uint16 of :func:`raf.encodings.depth.quantize` with variants it does not
    have: without ``feedback`` no rounding error is carried; ``carry_limit`` caps how far the
    carried error moves a code; ``snap`` > 0.5 snaps a code to the one above it (PNG's Up
    predictor) within that many codes; ``dead`` > 0.5 zeroes codes up to that value (an empty
    bin), their optical depth carried. With the defaults it is the encoder's quantiser, and
    that is what runs."""
    if feedback and carry_limit == depth.CARRY_LIMIT and snap <= 0.5 and dead <= 0.5:
        return depth.quantize(F, T, step)
    height, width, bins = F.shape
    f, tau = depth.bin_major_optical_depths(F, T)
    reach, carry = np.ones(f.shape[1]), np.zeros(f.shape[1])
    codes = np.zeros(f.shape, np.uint16)
    for k in range(bins):
        lit = f[k] > 0.0
        t = tau[k]
        scale = depth.scale_of(reach, step)
        top = np.ceil(depth.PHI_INF * scale)
        opaque = np.isinf(t)
        t0 = np.where(opaque, 0.0, t)
        u = depth.phi(t0) * scale
        if feedback:
            u = np.clip(depth.phi(np.maximum(t0 + carry, 0.0)) * scale, u - carry_limit,
                        u + carry_limit)
        q = np.where(opaque, top, np.minimum(np.floor(u + 0.5), top - 1))
        q[~lit] = 0
        if dead > 0.5:
            q[(u <= dead) & ~opaque] = 0
        q = np.minimum(q, depth.MAX_CODE)
        if snap > 0.5:
            q2, u2 = q.reshape(height, width), u.reshape(height, width)
            ok, top2 = (lit & ~opaque).reshape(height, width), top.reshape(height, width)
            for y in range(1, height):
                p = q2[y - 1]
                m = ok[y] & (np.abs(p - u2[y]) <= snap) & (p < top2[y]) & (p > 0)
                q2[y] = np.where(m, p, q2[y])
        t_hat = depth.decode_tau(q, scale, top)
        if feedback:
            with np.errstate(invalid="ignore"):
                carry = np.where(lit & ~opaque, carry + t - t_hat, carry)
        codes[k] = q
        reach = reach * np.exp(-t_hat)
    return np.ascontiguousarray(codes.T).reshape(height, width, bins)


def optical_depth(F, T, step=0.004, feedback=True, carry_limit=depth.CARRY_LIMIT):
    """Codes (H, W, N) uint16 and the decoded ``(F^, T^)`` (float32) of the ``optical-depth``
    quantiser: png-depth's codes (or a variant's, :func:`quantize_variant`) decoded by its
    decoder."""
    codes = quantize_variant(F, T, step, feedback, carry_limit)
    Fh, Th = depth.decode([codes[..., k] for k in range(codes.shape[2])], step)
    return codes, Fh.astype(np.float32), Th.astype(np.float32)


PROTOTYPES = {"optical-depth": optical_depth}
