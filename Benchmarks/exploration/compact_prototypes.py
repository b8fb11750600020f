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
"""

import numpy as np

from raf import layers

E1 = np.exp(-1.0)
#: phi at the ends of its three pieces: 2 exp(-2 t) up to t = 0.5, 1 / (e t) up to t = 5,
#: 0.2 exp(-0.2 t) beyond.
PHI_1 = 1.0 - E1
PHI_2 = PHI_1 + np.log(10.0) / np.e
PHI_INF = PHI_2 + E1
POWER = 0.2


def phi(t):
    """The code curve of an optical depth, increasing from phi(0) = 0 to PHI_INF."""
    t = np.asarray(t, np.float64)
    with np.errstate(over="ignore"):
        near = -np.expm1(-2.0 * np.minimum(t, 0.5))
        middle = PHI_1 + np.log(np.clip(t, 0.5, 5.0) / 0.5) / np.e
        far = PHI_2 + E1 - np.exp(-0.2 * np.maximum(t, 5.0))
    return np.where(t <= 0.5, near, np.where(t <= 5.0, middle, far))


def phi_inverse(u):
    u = np.asarray(u, np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        near = -0.5 * np.log1p(-np.minimum(u, PHI_1))
        middle = 0.5 * np.exp((np.clip(u, PHI_1, PHI_2) - PHI_1) * np.e)
        far = -5.0 * np.log(np.maximum(PHI_2 + E1 - u, 1e-300))
    return np.where(u <= PHI_1, near, np.where(u <= PHI_2, middle, far))


def optical_depth(F, T, step=0.004, feedback=True, carry_limit=0.5):
    """Codes (H, W, N) uint16 and the decoded ``(F^, T^)`` (float32) of the ``optical-depth``
    quantiser."""
    height, width, bins = F.shape
    f = np.asarray(F, np.float64).reshape(-1, bins)
    tau = layers.layer_optical_depths(f, np.asarray(T, np.float64).reshape(-1))
    reach = np.ones(f.shape[0])
    carry = np.zeros(f.shape[0])
    codes = np.zeros(f.shape, np.int64)
    decoded = np.zeros(f.shape)
    for k in range(bins):
        scale = np.maximum(reach, 1e-300) ** POWER / step
        top = np.ceil(PHI_INF * scale)
        t = tau[:, k]
        opaque = np.isinf(t)
        t0 = np.where(opaque, 0.0, t)
        u = phi(t0) * scale
        if feedback:
            u_target = phi(np.maximum(t0 + carry, 0.0)) * scale
            u = np.clip(u_target, u - carry_limit, u + carry_limit)
        q = np.where(opaque, top, np.minimum(np.floor(u + 0.5), top - 1))
        q[f[:, k] <= 0.0] = 0
        q = np.minimum(q, 65535)
        t_hat = np.where(q >= top, np.inf, phi_inverse(q / scale))
        if feedback:
            used = (f[:, k] > 0.0) & ~opaque
            with np.errstate(invalid="ignore"):
                carry = np.where(used, carry + t - t_hat, carry)
        codes[:, k] = q
        decoded[:, k] = reach * -np.expm1(-t_hat)
        reach = reach * np.exp(-t_hat)
    return (codes.reshape(height, width, bins).astype(np.uint16),
            decoded.reshape(height, width, bins).astype(np.float32),
            reach.reshape(height, width).astype(np.float32))


PROTOTYPES = {"optical-depth": optical_depth}
