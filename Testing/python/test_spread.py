"""The spread model of one interval (``raf.spread``) against rays whose samples are known.

Truth is the contract's DVR of explicit sample sequences with the modulated opacities
(``alpha' = 1 - (1 - alpha)^s``), per bin, in loops.
"""

import numpy as np

from raf import spread


def ray_truth(alpha, bins, n_bins, s):
    """Per-bin light F' and T' of one ray with every sample's opacity modulated."""
    F = np.zeros(n_bins)
    t = 1.0
    for a, k in zip(alpha, bins):
        a = 1.0 - (1.0 - a) ** s[k]
        F[k] += a * t
        t *= 1.0 - a
    return F, t


def channels(alpha, bins, n_bins, pos):
    """F, T, Tau, M1, M2 of one ray (positions ``pos`` of its samples)."""
    F, T = ray_truth(alpha, bins, n_bins, np.ones(n_bins))
    Tau, M1, M2 = (np.zeros(n_bins) for _ in range(3))
    for a, k, w in zip(alpha, bins, pos):
        tau = -np.log1p(-a) if a < 1.0 else np.inf
        Tau[k] += tau
        M1[k] += tau * w
        M2[k] += tau * w * w
    return F, T, Tau, M1, M2


def batch(rays, n_bins):
    cols = [np.array([channels(a, b, n_bins, w)[i] for a, b, w in rays]) for i in range(5)]
    return cols


def run_rays(rng, count, n_bins, samples_per_run):
    """Rays where every bin present is one contiguous run of samples, the runs in random
    order: the layer model in the true order is exact there."""
    rays = []
    for _ in range(count):
        present = rng.permutation(n_bins)[:rng.integers(1, n_bins + 1)]
        bins = np.repeat(present, samples_per_run)
        alpha = np.repeat(rng.uniform(0.01, 0.3, present.size), samples_per_run)
        rays.append((alpha, bins, 2.0 + 0.5 * np.arange(bins.size)))
    return rays


def test_runs_in_any_order_are_exact():
    rng = np.random.default_rng(3)
    n = 6
    rays = run_rays(rng, 30, n, 5)
    F, T, Tau, M1, M2 = batch(rays, n)
    for s in (np.full(n, 0.5), np.full(n, 2.0), rng.uniform(0.0, 3.0, n),
              np.array([0.0, 1.0, 0.2, 3.0, 1.0, 0.0])):
        Fp, Tp = spread.modulate(F, T, Tau, M1, M2, s)
        for p, (a, b, _) in enumerate(rays):
            f, t = ray_truth(a, b, n, s)
            np.testing.assert_allclose(Fp[p], f, atol=1e-9)
            np.testing.assert_allclose(Tp[p], t, rtol=1e-12)


def test_fine_interleaving_is_a_mixture():
    """Two bins alternating sample by sample, with small opacities: the ray is a homogeneous
    mixture, which is what the model makes of two bins with the same extent."""
    n, samples = 2, 2000
    bins = np.arange(samples) % 2
    alpha = np.where(bins == 0, 0.002, 0.004)
    F, T, Tau, M1, M2 = (x[None] for x in channels(alpha, bins, n, 0.5 * np.arange(samples)))
    for s in (np.array([0.0, 1.0]), np.array([3.0, 0.2]), np.array([0.5, 0.5])):
        Fp, Tp = spread.modulate(F, T, Tau, M1, M2, s)
        f, t = ray_truth(alpha, bins, n, s)
        np.testing.assert_allclose(Fp[0], f, atol=2e-3)
        np.testing.assert_allclose(Tp[0], t, rtol=1e-12)


def test_unmodulated_is_the_raf_and_light_is_conserved():
    rng = np.random.default_rng(5)
    n = 8
    rays = []
    for _ in range(40):
        m = rng.integers(1, 60)
        rays.append((rng.uniform(0.0, 0.4, m), rng.integers(0, n, m), 0.25 * np.arange(m)))
    F, T, Tau, M1, M2 = batch(rays, n)
    Fp, Tp = spread.modulate(F, T, Tau, M1, M2, np.ones(n))
    np.testing.assert_allclose(Fp, F, atol=1e-12)
    np.testing.assert_allclose(Tp, T, rtol=1e-12)
    s = rng.uniform(0.0, 3.0, n)
    s[2] = 0.0
    Fp, Tp = spread.modulate(F, T, Tau, M1, M2, s)
    np.testing.assert_allclose(Fp.sum(axis=1) + Tp, 1.0, atol=1e-12)
    np.testing.assert_allclose(Tp, np.exp(-(Tau * s).sum(axis=1)), rtol=1e-12)
    assert np.all(Fp[:, 2] == 0.0) and np.all(Fp >= 0.0)


def test_opaque_sample_gives_finite_light():
    alpha = np.array([0.1, 1.0, 0.2])
    bins = np.array([0, 1, 0])
    F, T, Tau, M1, M2 = (x[None] for x in channels(alpha, bins, 2, np.arange(3.0)))
    Fp, Tp = spread.modulate(F, T, Tau, M1, M2, np.array([0.5, 1.0]))
    assert np.all(np.isfinite(Fp)) and Tp[0] == 0.0
    np.testing.assert_allclose(Fp.sum(), 1.0, atol=1e-12)
