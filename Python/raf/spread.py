"""Opacity modulation of one interval from where each bin's optical depth lies: the spread model.

The methods of :mod:`raf.layers` and :mod:`raf.consistent` take every bin of an interval as one
run of samples (a layer) in some order. On rays that cross many thin structures (the rings of
the Marschner-Lobb signal) the bins of an interval are interleaved, and no order of whole runs
is right: that, not the modulation rule, is what their error on such volumes is. (The contract
scales a sample's *optical depth*, ``alpha' = 1 - (1 - alpha)^s``, so ``Tau' = s Tau`` is exact
per bin and per interval; nothing is lost there.)

This model needs, per bin k and interval, besides ``Tau_k``, the first two moments of the
position of its optical depth along the ray:

    M1_k = sum_{i in k} tau_i w_i,   M2_k = sum_{i in k} tau_i w_i^2     (tau_i = -ln(1 - alpha_i))

with ``w_i`` any coordinate affine in the ray parameter (the renderer would use the sample's
view depth; the model does not depend on the choice). Both are sums over samples, so they
compose over intervals and processes by addition, exactly like Tau. Bin k's optical depth is
then spread uniformly over ``[mu_k - sqrt(3) sd_k, mu_k + sqrt(3) sd_k]`` (the uniform density
with that mean and standard deviation, ``mu = M1 / Tau``, ``sd^2 = M2 / Tau - mu^2``). Where
several bins overlap they are mixed, and the light of a segment of the ray where the modulated
extinction is constant goes to its bins in proportion to their modulated optical depth:

    F'_k = sum_segments exp(-front) (1 - exp(-S)) s_k tau_k,seg / S,   T' = exp(-sum_k s_k Tau_k)

(S the segment's modulated optical depth, front the modulated optical depth in front of it).
Disjoint runs give the layer model of :mod:`raf.layers` in their true order; bins spread over
the same stretch give a homogeneous mixture; everything in between is interpolated. T' is
exact, and ``sum_k F'_k + T' = 1``.

A model is not the data: at s = 1 it gives ``M_k(1)``, not F_k. The ratio ``F_k / M_k(1)`` is
carried over to the modulated image with the weight ``min(s_k, 1 / s_k)`` (1 at s_k = 1, fading
as the bin's opacity moves away from the one the RAF was rendered with, 0 when it is removed),
and the light is rescaled to the exact ``1 - T'``: so s = 1 gives F exactly (up to rounding).

Measured (``Benchmarks/exploration/layers_channels.py``, per-sample replay of the renderer's
rays, 4 intervals closed by accumulated optical depth): see ``results/layers_channels.md``.
"""

import numpy as np

#: Smallest half-width of a bin's spread, relative to the largest |position| of the pixel's bins
#: (a bin of one sample, sd = 0, becomes a thin uniform slab; much thinner would make the
#: sweep's running sum of extinctions lose the thin slab's neighbours to rounding).
MIN_HALF_WIDTH = 1e-7


def moments_to_extent(Tau, M1, M2):
    """Mean and half-width (``sqrt(3)`` sd, at least ``MIN_HALF_WIDTH`` of the pixel's scale) of
    each bin's optical depth (float64, same shape as Tau; mean 0 where Tau is 0)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = np.where(Tau > 0, M1 / Tau, 0.0)
        var = np.where(Tau > 0, M2 / Tau - mu * mu, 0.0)
    half = np.sqrt(3.0 * np.maximum(np.nan_to_num(var), 0.0))
    scale = np.max(np.abs(mu) + half, axis=-1, keepdims=True)
    return mu, np.maximum(half, MIN_HALF_WIDTH * np.where(scale > 0, scale, 1.0))


def model_attenuation(Tau, mu, half, s):
    """Per-bin light ``M_k(s)`` of the spread model (float64 (P, N)) for factors s (N,).

    A sweep over the 2N sorted ends of the bins' extents: on segment j the modulated extinction
    is constant, ``e_j = sum_{k active} s_k Tau_k / (2 half_k)``, so its optical depth is
    ``S_j = e_j len_j``; bin k collects ``s_k Tau_k / (2 half_k) * sum_{j in k} G_j`` with
    ``G_j = exp(-front_j) (1 - exp(-S_j)) / e_j`` (``exp(-front_j) len_j`` where e_j = 0).
    """
    P, N = Tau.shape
    dens = np.where(Tau > 0, s[None, :] * Tau / (2.0 * half), 0.0)  # modulated extinction
    ends = np.concatenate([mu - half, mu + half], axis=1)           # (P, 2N)
    order = np.argsort(ends, axis=1, kind="stable")
    pos = np.take_along_axis(ends, order, axis=1)
    delta = np.take_along_axis(np.concatenate([dens, -dens], axis=1), order, axis=1)
    lit = (dens > 0).astype(np.int64)
    live = np.take_along_axis(np.concatenate([lit, -lit], axis=1), order, axis=1)
    e = np.cumsum(delta, axis=1)[:, :-1]                            # extinction per segment
    active = np.cumsum(live, axis=1)[:, :-1] > 0
    e = np.where(active, np.maximum(e, 0.0), 0.0)                   # no rounding residue
    length = np.diff(pos, axis=1)
    S = e * length
    front = np.concatenate([np.zeros((P, 1)), np.cumsum(S, axis=1)[:, :-1]], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        G = np.where(e > 0, np.exp(-front) * -np.expm1(-S) / e, np.exp(-front) * length)
    cumG = np.concatenate([np.zeros((P, 1)), np.cumsum(G, axis=1)], axis=1)  # (P, 2N)
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.arange(2 * N)[None, :].repeat(P, axis=0), axis=1)
    start, stop = rank[:, :N], rank[:, N:]
    collected = np.take_along_axis(cumG, stop, axis=1) - np.take_along_axis(cumG, start, axis=1)
    return np.maximum(dens * collected, 0.0)


def modulate(F, T, Tau, M1, M2, s):
    """The spread model of one interval: float64 blocks F, Tau, M1, M2 (P, N), T (P,), factors
    s (N,); returns ``(F', T')`` (see the module docstring). Pixels whose Tau or moments are not
    finite (an opaque sample, alpha = 1) keep the light of the RAF's bins scaled to 1 - T'."""
    F, Tau, M1, M2 = (np.asarray(a, np.float64) for a in (F, Tau, M1, M2))
    s = np.asarray(s, np.float64)
    with np.errstate(invalid="ignore"):
        scaled_tau = np.where(s[None, :] == 0.0, 0.0, s[None, :] * Tau)
    Tp = np.exp(-np.sum(scaled_tau, axis=1))
    finite = np.all(np.isfinite(Tau) & np.isfinite(M1) & np.isfinite(M2), axis=1)
    Tau_f = np.where(finite[:, None], Tau, 0.0)
    mu, half = moments_to_extent(Tau_f, np.where(finite[:, None], M1, 0.0),
                                 np.where(finite[:, None], M2, 0.0))
    Ms = model_attenuation(Tau_f, mu, half, s)
    M1_ = model_attenuation(Tau_f, mu, half, np.ones_like(s))
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where((M1_ > 0) & (F > 0), F / M1_, 1.0)
        weight = np.where(s > 0, np.minimum(s, 1.0 / s), 0.0)
        Fp = np.where(finite[:, None], Ms * ratio ** weight[None, :],
                      np.where(s[None, :] > 0, F, 0.0))
    total = Fp.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        Fp *= np.where(total > 0, (1.0 - Tp) / total, 0.0)[:, None]
    return Fp, Tp
