"""The quantiser prototypes that ``Benchmarks/exploration/compact.py`` measures as candidates for
the compact default encoding (``compact_prototypes.py``), checked against the layer model they
are built for, on random rays (plain numpy, no test data).

``optical-depth`` promises: every code step moves a pixel modulated by any factors in [0.2, 2]
(method ``layers``, any bin colours in [0, 1]) by at most ``step`` to first order, each bin
being off by at most one code (half a code of rounding, half a code of the carried error), so
a pixel is within ``step`` times its number of non-empty bins; empty bins decode to exactly 0,
an opaque bin to no light behind it, and the decoded light adds up to 1.
"""

import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Benchmarks", "exploration"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import compact_prototypes as cp  # noqa: E402

BINS = 16


def random_rays(rng, count):
    """F (count, 1, BINS) and T of rays through layers of random optical depth, some bins empty,
    some rays with an opaque bin: F_k = L_k (1 - exp(-tau_k)), the layer model exactly."""
    tau = rng.exponential(0.4, (count, BINS)) * (rng.random((count, BINS)) < 0.6)
    tau[rng.random(count) < 0.05, rng.integers(0, BINS)] = np.inf
    reach = np.exp(-np.concatenate([np.zeros((count, 1)), np.cumsum(tau, axis=1)], axis=1))
    F = reach[:, :-1] * -np.expm1(-tau)
    return F[:, None, :], reach[:, -1][:, None], tau


def modulated_colour(F, T, s, colours, background):
    """The layer model (bins as layers in bin order) under factors s, computed from scratch."""
    reach = T[:, None] + np.cumsum(F[:, ::-1], axis=1)[:, ::-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        A = np.clip(np.where(reach > 0, F / reach, 0.0), 0.0, 1.0)
        tau = -np.log1p(-A)
        scaled = np.where(np.isinf(tau), np.inf, s * tau)
    front = np.concatenate([np.zeros((F.shape[0], 1)), np.cumsum(scaled, axis=1)], axis=1)
    light = np.exp(-front)
    Fp = light[:, :-1] * -np.expm1(-scaled)
    return Fp @ colours + light[:, -1] * background


def test_curve_is_increasing_and_inverted():
    t = np.concatenate([np.linspace(0, 0.5, 50), np.linspace(0.5, 5, 50), np.linspace(5, 60, 50)])
    u = cp.phi(t)
    assert np.all(np.diff(u) >= 0) and u[0] == 0 and u[-1] < cp.PHI_INF
    assert np.allclose(cp.phi_inverse(u), t, rtol=1e-9, atol=1e-12)
    assert cp.phi(np.inf) == pytest.approx(cp.PHI_INF)


@pytest.mark.parametrize("step", [0.004, 0.008])
def test_optical_depth_error_bound(step):
    rng = np.random.default_rng(7)
    F, T, tau = random_rays(rng, 4000)
    codes, Fd, Td = cp.optical_depth(F, T[:, 0][:, None], step)
    F, Fd, Td = F[:, 0], Fd[:, 0].astype(np.float64), Td[:, 0].astype(np.float64)
    T = T[:, 0]
    assert np.all(Fd[F == 0] == 0)
    opaque = np.isinf(tau).any(axis=1)
    assert np.all(Td[opaque] == 0)
    assert np.allclose(Fd.sum(axis=1) + Td, 1.0, atol=1e-6)
    nonempty = (F > 0).sum(axis=1)
    for _ in range(20):
        s = rng.uniform(0.2, 2.0, BINS)
        colours = rng.random(BINS)
        background = rng.random()
        err = np.abs(modulated_colour(Fd, Td, s, colours, background)
                     - modulated_colour(F, T, s, colours, background))
        assert np.all(err <= 1.1 * step * nonempty + 1e-6), err.max()
    # and the bound is not empty: the error reaches a good part of it somewhere
    assert err.max() > 0.2 * step


@pytest.mark.parametrize("step", [0.004, 0.008])
def test_one_layer_is_within_half_a_step(step):
    """A ray with one non-empty bin is off by its rounding alone: within step / 2 for every
    factor in [0.2, 2], and that much is reached (the step is what the record says it is)."""
    rng = np.random.default_rng(11)
    count = 3000
    tau = np.zeros((count, BINS))
    tau[np.arange(count), rng.integers(0, BINS, count)] = np.concatenate(
        [rng.uniform(0, 0.5, count // 3), rng.uniform(0.5, 5, count // 3),
         rng.uniform(5, 12, count - 2 * (count // 3))])
    F = -np.expm1(-tau)
    T = np.exp(-tau.sum(axis=1))
    codes, Fd, Td = cp.optical_depth(F[:, None, :], T[:, None], step)
    Fd, Td = Fd[:, 0].astype(np.float64), Td[:, 0].astype(np.float64)
    worst = 0.0
    for s in np.linspace(0.2, 2.0, 10):
        for colour, background in ((1.0, 0.0), (0.0, 1.0)):
            sv = np.full(BINS, s)
            err = np.abs(modulated_colour(Fd, Td, sv, np.full(BINS, colour), background)
                         - modulated_colour(F, T, sv, np.full(BINS, colour), background))
            worst = max(worst, err.max())
    assert 0.3 * step < worst <= 0.5 * step * 1.02 + 1e-6
