"""The viewer's port of the spread model (Web/src/spread.ts, used by method layered in every
depth interval that carries the optical-depth moments) against raf.spread, without a browser:
the TypeScript is bundled with the viewer's esbuild and run in node on pixels that reach every
branch of the model (empty bins, bins of one sample, overlapping and disjoint extents, an
opaque sample with infinite optical depth, factors 0, below 1 and above 1), one interval and
three composed front to back. Both are float64, so they agree to rounding (1e-12)."""

import json
import subprocess

import numpy as np
import pytest

from webtest import NODE, ROOT

import raf  # noqa: F401  (webtest puts the package on the path)
from raf import spread

ESBUILD = ROOT / "Web" / "node_modules" / ".bin" / "esbuild"
RUNNER = ROOT / "Testing" / "web" / "spread_runner.ts"
N = 12


@pytest.fixture(scope="module")
def runner(tmp_path_factory):
    if not ESBUILD.exists():
        pytest.fail("%s is missing: run `cd Web && npm ci` (the web.build test does)" % ESBUILD)
    out = tmp_path_factory.mktemp("spread") / "runner.js"
    subprocess.run([str(ESBUILD), str(RUNNER), "--bundle", "--platform=node",
                    "--outfile=%s" % out, "--log-level=warning"], check=True)
    return out


def intervals(rng, pixels, layers):
    """Random interval RAFs (F, T, Tau, M1, M2 per layer, float64 from float32 as a reader
    gives them) whose moments are those of real runs of samples."""
    out = []
    for l in range(layers):
        Tau = rng.exponential(0.4, (pixels, N)) * (rng.random((pixels, N)) > 0.35)
        mu = l + rng.random((pixels, N))
        sd = rng.random((pixels, N)) * 0.3 * (rng.random((pixels, N)) > 0.25)  # some one-sample bins
        M1, M2 = Tau * mu, Tau * (mu ** 2 + sd ** 2)
        T = np.exp(-Tau.sum(axis=1))
        F = (1.0 - T)[:, None] * Tau / np.maximum(Tau.sum(axis=1, keepdims=True), 1e-300)
        F *= 0.8 + 0.4 * rng.random((pixels, N))  # a RAF is not the model: F / M(1) != 1
        if l == min(1, layers - 1):  # an opaque sample
            Tau[3, 5] = M1[3, 5] = M2[3, 5] = np.inf
            T[3] = 0.0
        out.append(tuple(np.asarray(a, np.float32).astype(np.float64) for a in (F, T, Tau, M1, M2)))
    return out


def python_layered(blocks, s):
    Fp = Tp = None
    for F, T, Tau, M1, M2 in blocks:
        f, t = spread.modulate(F, T, Tau, M1, M2, s)
        Fp, Tp = (f, t) if Fp is None else (Fp + Tp[:, None] * f, Tp * t)
    return Fp, Tp


def run(runner, tmp_path, blocks, s):
    j = lambda a: ["inf" if v == np.inf else "-inf" if v == -np.inf else float(v) for v in a]  # noqa: E731
    pixels = [[{"F": j(F[i]), "T": float(T[i]), "Tau": j(Tau[i]), "M1": j(M1[i]), "M2": j(M2[i])}
               for F, T, Tau, M1, M2 in blocks] for i in range(blocks[0][0].shape[0])]
    path = tmp_path / "pixels.json"
    path.write_text(json.dumps({"s": [float(v) for v in s], "pixels": pixels}))
    r = json.loads(subprocess.run([NODE, str(runner), str(path)], check=True,
                                  capture_output=True, text=True).stdout)
    return np.array(r["F"]), np.array(r["T"])


@pytest.mark.parametrize("layers", [1, 3])
def test_spread_port_equals_raf_spread(runner, tmp_path, layers):
    rng = np.random.default_rng(7 + layers)
    blocks = intervals(rng, 300, layers)
    graded = np.linspace(0.0, 3.0, N)
    removed = np.ones(N)
    removed[4:8] = 0.0
    for s in (np.ones(N), np.full(N, 0.5), np.full(N, 2.0), graded, removed):
        want_F, want_T = python_layered(blocks, s)
        got_F, got_T = run(runner, tmp_path, blocks, s)
        assert np.isfinite(got_F).all() and np.isfinite(got_T).all()
        dF, dT = np.abs(got_F - want_F).max(), np.abs(got_T - want_T).max()
        print("L=%d s=%s: max |dF'| %.2g, |dT'| %.2g" % (layers, s[:3], dF, dT))
        assert dF < 1e-12 and dT < 1e-12, (s, dF, dT)
    # the model is not trivial on these pixels: halving and doubling change the light
    assert np.abs(python_layered(blocks, np.full(N, 2.0))[0] - blocks[0][0]).max() > 0.01
