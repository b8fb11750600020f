"""Synthetic RAF stores for the web viewer's tests and benchmarks.

The RAF is computed from the contract's definitions (section 6) on made-up rays: S samples per
pixel of a smooth scalar field that varies across the image and along the ray, so that bins
are met in every order (the depth-aware methods then differ from the baseline) and neighbouring
pixels look alike (the PNG planes compress like real ones). Vectorised over pixels.
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "Python"))

import raf  # noqa: E402

#: The two arrays of the optical-depth moments channel (per entry and per depth layer).
MOMENTS = ("optical_depth_moment1", "optical_depth_moment2")


def synthetic_raf(width, height, bins, samples=40, phase=0.0, view=0, layers=None,
                  moments=False, opaque=False):
    """F, T, D, Tau (float64) of a width x height image with ``bins`` bins over [0, 1], and
    with ``moments`` the optical-depth moments M1, M2 too (sums of tau_i t_i and tau_i t_i^2:
    the depth t in [0, 1] is the view depth less a moment origin of 0).

    With ``layers`` = L, the list of the L interval RAFs (F, T, D, Tau[, M1, M2]) of equal slabs
    of the ray's depth t in [0, 1] instead (docs/format.md, "Depth layers": each T counted from
    its slab's first sample, depths from the ray origin); composed front to back they give the
    RAF. With ``opaque`` the middle sample of pixel (0, 0) has opacity 1 (Tau and the moments
    +inf there).
    """
    if layers:
        out = []
        for l in range(layers):
            out.append(_rays(width, height, bins, samples, phase, view,
                             lambda t, l=l: int(t * layers) == l, moments, opaque))
        return out
    return _rays(width, height, bins, samples, phase, view, lambda t: True, moments, opaque)


def _rays(width, height, bins, samples, phase, view, keep, moments=False, opaque=False):
    """The RAF of the samples whose depth t satisfies ``keep(t)``."""
    y, x = np.mgrid[0:height, 0:width]
    x = (x + 0.5) / width
    y = (y + 0.5) / height
    F = np.zeros((height, width, bins))
    D = np.zeros_like(F)
    Tau = np.zeros_like(F)
    T = np.ones((height, width))
    M1 = np.zeros_like(F)
    M2 = np.zeros_like(F)
    dt = 1.0 / samples
    rows = np.arange(height)[:, None]
    cols = np.arange(width)[None, :]
    a0 = 0.6 + 0.3 * view
    for i in range(samples):
        t = (i + 0.5) * dt
        if not keep(t):
            continue
        r2 = (x - 0.5) ** 2 + (y - 0.5) ** 2 + (t - 0.5) ** 2
        v = (0.95 * np.exp(-r2 / 0.06) + 0.25 * np.sin(6 * x + 4 * t + phase) * np.cos(5 * y - 3 * t)
             + 0.2)
        v = np.clip(v, 0.0, 1.0)
        a = np.clip(a0 * v ** 2 * (0.5 + 0.5 * np.sin(9 * v + phase) ** 2), 0.0, 0.98)
        alpha = 1.0 - (1.0 - a) ** (dt / 0.05)
        if opaque and i == samples // 2:
            alpha[0, 0] = 1.0
        k = np.clip(np.floor(v * bins).astype(int), 0, bins - 1)
        w = alpha * T
        np.add.at(F, (rows, cols, k), w)
        np.add.at(D, (rows, cols, k), w * t)
        with np.errstate(divide="ignore"):
            tau = -np.log1p(-alpha)
        np.add.at(Tau, (rows, cols, k), tau)
        if moments:
            np.add.at(M1, (rows, cols, k), tau * t)
            np.add.at(M2, (rows, cols, k), tau * t * t)
        T = T * (1.0 - alpha)
    return (F, T, D, Tau, M1, M2) if moments else (F, T, D, Tau)


def meta():
    return {
        "array": "density", "component": 0, "range": [0.0, 1.0], "range_mode": "custom",
        "opacity": [[0.0, 0.0], [1.0, 0.6]], "sample_distance": 0.025, "unit_distance": 0.05,
        "camera": {"position": [0.0, 0.0, 5.0], "focal_point": [0.0, 0.0, 0.0],
                   "view_up": [0.0, 1.0, 0.0], "view_angle": 30.0,
                   "parallel_projection": False, "parallel_scale": 1.0},
        "source": {"input": "synthetic (Testing/web/webstore.py)", "dims": [2, 2, 2],
                   "origin": [0, 0, 0], "spacing": [1, 1, 1]},
    }


def write(path, width=64, height=48, bins=16, steps=1, views=1, encoding="png16",
          channels=True, samples=40, layers=None, cameras=None, opacity=None, moments=False,
          opaque=False):
    """Write a synthetic store at ``path``; returns the opened raf.Store. ``layers`` = L > 1
    writes depth-layered entries, with ``moments`` the optical-depth moments in every layer
    too (needs ``channels``), with ``opaque`` an opaque sample in pixel (0, 0); ``cameras`` (one meta "camera" dict per view) replaces the
    default camera; ``opacity`` the meta's opacity points."""
    if moments and not (layers and channels):
        raise ValueError("moments are written with layers and channels only")
    entries = []
    for ts in range(steps):
        for v in range(views):
            m = meta()
            if opacity is not None:
                m["opacity"] = opacity
            if cameras:
                m["camera"] = cameras[v]
            if layers:
                parts = synthetic_raf(width, height, bins, samples, phase=0.7 * ts, view=v,
                                      layers=layers, moments=moments, opaque=opaque)
                names = ("attenuation", "transmittance") + (
                    ("depth_moment", "optical_depth") if channels else ())
                if moments:
                    m["moment_origin"] = 0.0
                    names += MOMENTS
                e = dict(time_step=ts, time=0.5 * ts, view=v, meta=m,
                         layers=[dict(zip(names, p)) for p in parts],
                         layer_boundaries=[l / layers for l in range(layers + 1)])
                entries.append(e)
                continue
            F, T, D, Tau = synthetic_raf(width, height, bins, samples, phase=0.7 * ts, view=v)
            e = dict(time_step=ts, time=0.5 * ts, view=v, attenuation=F, transmittance=T,
                     meta=m)
            if channels:
                e.update(depth_moment=D, optical_depth=Tau)
            entries.append(e)
    return raf.write_store(path, entries, encoding=encoding)


if __name__ == "__main__":
    import argparse
    p = argparse.ArgumentParser(description="write a synthetic RAF store")
    p.add_argument("output")
    p.add_argument("--size", nargs=2, type=int, default=(64, 48))
    p.add_argument("--bins", type=int, default=16)
    p.add_argument("--steps", type=int, default=1)
    p.add_argument("--views", type=int, default=1)
    p.add_argument("--encoding", default="png16")
    p.add_argument("--no-channels", action="store_true")
    a = p.parse_args()
    write(a.output, a.size[0], a.size[1], a.bins, a.steps, a.views, a.encoding,
          not a.no_channels)
    print("wrote", a.output)
