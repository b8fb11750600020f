"""Shared helpers for the tests of the ``raf`` Python package.

The tests import the package from the source tree (``Python/``), so they test this checkout
whether or not a ``raf`` is installed. Synthetic RAFs are built here straight from the
contract's definitions (section 6): random samples along each ray, each with an opacity and a
bin, so that the tests have an independent truth (F, T, D, Tau and the DVR colour) to check the
package against.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

PYTHON_DIR = Path(__file__).resolve().parents[2] / "Python"
sys.path.insert(0, str(PYTHON_DIR))

import raf  # noqa: E402


def synthetic_raf(height=4, width=5, bins=3, samples=6, seed=0, dt=0.5):
    """Ray samples and the RAF they make, by the contract's formulas (loops, not vector tricks).

    Returns a dict with ``alpha`` and ``bin`` (H, W, S) of the samples, and ``F``, ``T``,
    ``D``, ``Tau`` as float64.
    """
    rng = np.random.default_rng(seed)
    alpha = rng.uniform(0.0, 0.4, size=(height, width, samples))
    bin_ = rng.integers(0, bins, size=(height, width, samples))
    F = np.zeros((height, width, bins))
    D = np.zeros((height, width, bins))
    Tau = np.zeros((height, width, bins))
    T = np.ones((height, width))
    for y in range(height):
        for x in range(width):
            t = 1.0
            for i in range(samples):
                a, k = alpha[y, x, i], bin_[y, x, i]
                F[y, x, k] += a * t
                D[y, x, k] += a * t * (i * dt)
                Tau[y, x, k] += -np.log1p(-a)
                t *= 1.0 - a
            T[y, x] = t
    return {"alpha": alpha, "bin": bin_, "F": F, "T": T, "D": D, "Tau": Tau}


def base_meta(s0=0.0, s1=1.0, **extra):
    """The descriptive metadata a generator would give, with bin range [s0, s1]."""
    meta = {
        "array": "density", "component": 0, "range": [s0, s1], "range_mode": "custom",
        "camera": {"position": [0.0, 0.0, 5.0], "focal_point": [0.0, 0.0, 0.0],
                   "view_up": [0.0, 1.0, 0.0], "view_angle": 30.0,
                   "parallel_projection": False, "parallel_scale": 1.0},
        "opacity": [[s0, 0.0], [s1, 0.5]],
        "sample_distance": 0.5, "unit_distance": 1.0,
        "source": {"input": "synthetic", "dims": [8, 8, 8], "origin": [0, 0, 0],
                   "spacing": [1, 1, 1]},
    }
    meta.update(extra)
    return meta


def entry_fields(time_step=0, view=0, time=None, seed=None, channels=True, ground_truth=False,
                 height=4, width=5, bins=3, s0=0.0, s1=1.0):
    """Keyword fields for :class:`raf.EntryData` of a synthetic entry."""
    s = synthetic_raf(height, width, bins, seed=seed if seed is not None else 7 * time_step + view)
    fields = {
        "time_step": time_step, "view": view,
        "time": float(time_step) / 10 if time is None else time,
        "attenuation": s["F"], "transmittance": s["T"],
        "meta": base_meta(s0, s1),
    }
    if channels:
        fields.update(depth_moment=s["D"], optical_depth=s["Tau"])
    if ground_truth:
        colors = bin_colors(bins)
        rgb = np.einsum("yxk,kc->yxc", s["F"], colors)
        fields["ground_truth"] = {
            "rgb": rgb, "transmittance": s["T"],
            "color": [[s0, 0.0, 0.0, 0.0], [s1, 1.0, 0.5, 0.25]],
            "opacity": [[s0, 0.0], [s1, 0.5]], "background": [1.0, 1.0, 1.0],
        }
    return fields


def write_entry(tmp_path, F, T, encoding, name="s.raf", **extra):
    """Write one entry of F and T (and the ``extra`` fields) to ``tmp_path / name`` in
    ``encoding``; return it read back by :func:`raf.open`."""
    fields = dict(time_step=0, time=0.0, view=0, attenuation=F, transmittance=T,
                  meta=base_meta(0.0, 1.0), encoding=encoding, **extra)
    raf.write_store(tmp_path / name, [fields])
    return raf.open(tmp_path / name).single()


def write_with_depth_channels(tmp_path, encoding):
    """A RAF (6 x 7 pixels, 4 bins) written in ``encoding`` with its depth moment and optical
    depth; return the RAF and the entry read back."""
    s = synthetic_raf(6, 7, 4, seed=3)
    return s, write_entry(tmp_path, s["F"], s["T"], encoding,
                          depth_moment=s["D"], optical_depth=s["Tau"])


def write_two_layers(tmp_path, encoding, name="l.raf"):
    """Two depth layers (RAFs of 5 x 6 pixels, 3 bins) in one entry written in ``encoding``;
    return the two layers' RAFs and the entry read back."""
    s1, s2 = synthetic_raf(5, 6, 3, seed=5), synthetic_raf(5, 6, 3, seed=6)
    layers = [{"attenuation": s["F"], "transmittance": s["T"]} for s in (s1, s2)]
    raf.write_store(tmp_path / name, [dict(time_step=0, time=0.0, view=0, layers=layers,
                                           layer_boundaries=[0.0, 1.0, 2.0],
                                           meta=base_meta(0.0, 1.0), encoding=encoding)])
    return s1, s2, raf.open(tmp_path / name).single()


def float32_and_encoded(tmp_path, encoding, bins=16):
    """One RAF (40 x 40 pixels) written twice, in float32 and in ``encoding``; return the two
    entries read back."""
    s = synthetic_raf(40, 40, bins, samples=24, seed=1)
    return (write_entry(tmp_path, s["F"], s["T"], "float32", name="f.raf"),
            write_entry(tmp_path, s["F"], s["T"], encoding))


def modulation_cases(bins=16):
    """(background, opacity_scale) pairs to compare images under: black and white backgrounds,
    no factor, uniform factors 0.2, 0.5 and 2, and 0.2 on half the bins with 2 on the other
    half, both ways round."""
    half = np.arange(bins) < bins // 2
    scales = [None, 0.2, 0.5, 2.0, np.where(half, 0.2, 2.0), np.where(half, 2.0, 0.2)]
    return [(bg, c) for bg in ((0, 0, 0), (1, 1, 1)) for c in scales]


def bin_colors(bins):
    """A fixed table of distinct bin colours in [0, 1]."""
    k = np.arange(bins) / max(bins - 1, 1)
    return np.stack([k, 1.0 - k, 0.5 + 0.25 * k], axis=1)


def listing(directory):
    """Every name in ``directory``, sorted (to check that a failure left nothing behind)."""
    return sorted(os.listdir(directory))


def run_cli(*args, cwd=None):
    """Run ``python -m raf ARGS`` in a fresh interpreter; return the CompletedProcess."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(PYTHON_DIR) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "raf", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


@pytest.fixture
def store_path(tmp_path):
    """A one-entry store with channels and ground truth, 4 x 5 pixels, 3 bins over [0, 1]."""
    path = tmp_path / "one.raf"
    raf.write_store(path, [entry_fields(ground_truth=True)])
    return path


@pytest.fixture
def series_path(tmp_path):
    """A store of 2 time steps x 2 views, appended out of order."""
    path = tmp_path / "series.raf"
    for ts, view in ((1, 1), (0, 1), (1, 0), (0, 0)):
        raf.append_entry(path, **entry_fields(ts, view))
    return path
