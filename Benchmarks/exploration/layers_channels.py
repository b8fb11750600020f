"""Which per-interval quantity makes opacity modulation near-exact: a per-sample replay.

    /usr/bin/python3 Benchmarks/exploration/layers_channels.py [--size 128]
                                                             [--datasets a,b,...] [-o DIR]

``layers.py`` measures what the renderer's stores give. This script asks what they would give
with other data, without changing the renderer: it replays the renderer's rays in numpy (the
contract's sampler: the volumes' default views, trilinear interpolation, opacity correction,
16 bins), so it knows every sample of every ray, and builds from the samples

- the intervals of conventions item 16 (K = 8 L fine view-depth slabs, closed at 1 / L of the
  pixel's accumulated *opacity* ``1 - exp(-C)``, C the optical depth from the front), and the
  same slabs closed at 1 / L of ``log(1 + C)`` instead (the optical depth, compressed: opaque
  stretches no longer end up in one interval);
- per interval the RAF (F, T, D, Tau) and the per-bin moments of the position of the optical
  depth, ``M1 = sum tau_i w_i`` and ``M2 = sum tau_i w_i^2`` (w the sample's distance along the
  ray), which are sums like Tau and so would compose exactly over intervals and processes;

and reconstructs the five opacity changes of ``layers.py`` plus s = 1 with ``consistent`` on
each interval (what the stores give today; its L = 1 and L = 4 opacity-rule numbers must equal
``layers.md``'s, which checks the replay) and with :mod:`raf.spread` (which needs M1 and M2).
Ground truth is the DVR of the same samples with the modulated opacities. Errors as in
``layers.md``: 8-bit, mean over pixels and channels, and max; worst over the cases.

Writes ``layers_channels.json`` and ``layers_channels.md`` in the output folder (default
``results/``). Plain numpy; the real volumes are used when the test-data folder is present.
"""

import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import numpy as np  # noqa: E402

from raf import consistent, spread  # noqa: E402
from raf.tf import bin_centers, color_function  # noqa: E402
from datasets import DATASETS  # noqa: E402
from layers import BINS, TARGET_MAX, TARGET_MEAN, cases, fine_slab_count  # noqa: E402

RULES = {"opacity": lambda c: -np.expm1(-c), "log optical depth": np.log1p}
METHODS = ("consistent", "spread")


def _rotate(v, axis, degrees):
    axis = axis / np.linalg.norm(axis)
    a = math.radians(degrees)
    return (v * math.cos(a) + np.cross(axis, v) * math.sin(a)
            + axis * np.dot(axis, v) * (1.0 - math.cos(a)))


def camera(ds):
    """Conventions item 8: ParaView's reset camera, then azimuth, elevation, zoom."""
    lo = np.zeros(3)
    hi = (np.array(ds.dims) - 1) * np.array(ds.spacing, np.float64)
    c = (lo + hi) / 2
    dist = np.linalg.norm(hi - lo) / 2 / math.sin(math.radians(15.0))
    up = np.array([0.0, 1.0, 0.0])
    pos = c + _rotate(np.array([0.0, 0.0, dist]), up, ds.view.get("azimuth", 0.0))
    right = np.cross(c - pos, up)
    right /= np.linalg.norm(right)
    pos = c + _rotate(pos - c, right, ds.view.get("elevation", 0.0))
    f = (c - pos) / np.linalg.norm(c - pos)
    up = np.cross(right, f)
    pos = c - f * dist / ds.view.get("zoom", 1.0)
    return pos, f, up, lo, hi


def trilinear(vol, idx):
    """Values of ``vol`` (Z, Y, X) at grid-index positions ``idx`` (..., 3) in x, y, z."""
    n = np.array(vol.shape[::-1])
    i0 = np.clip(np.floor(idx).astype(np.int64), 0, n - 2)
    f = np.clip(idx - i0, 0.0, 1.0)
    out = np.zeros(idx.shape[:-1])
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                w = ((f[..., 0] if dx else 1 - f[..., 0]) * (f[..., 1] if dy else 1 - f[..., 1])
                     * (f[..., 2] if dz else 1 - f[..., 2]))
                out += w * vol[i0[..., 2] + dz, i0[..., 1] + dy, i0[..., 0] + dx]
    return out


def replay(ds, size):
    """Every sample of every ray (perspective, view angle 30 degrees, dt = half the spacing):
    dict of (P, M) arrays ``alpha``, ``bin``, ``t``, ``z`` (view depth) and the box's view-depth
    range, the bin colours."""
    vol = ds.load().astype(np.float64)
    s0, s1 = float(vol.min()), float(vol.max())
    P, f, u, lo, hi = camera(ds)
    r = np.cross(f, u)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    h = math.tan(math.radians(15.0))
    x, y = np.meshgrid(np.arange(size), np.arange(size))
    sx, sy = 2 * (x + 0.5) / size - 1, 1 - 2 * (y + 0.5) / size
    d = f + (sx * h)[..., None] * r + (sy * h)[..., None] * u
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)
    dt = 0.5 * min(ds.spacing)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (lo - P) / d, (hi - P) / d
    t_near = np.maximum(np.max(np.minimum(t0, t1), axis=1), 0.0)
    t_far = np.min(np.maximum(t0, t1), axis=1)
    m0 = np.ceil(t_near / dt).astype(np.int64)
    count = np.maximum(np.floor(t_far / dt).astype(np.int64) - m0 + 1, 0)
    m = m0[:, None] + np.arange(count.max())[None, :]
    t = m * dt
    p = P + t[..., None] * d[:, None, :]
    inside = (np.arange(count.max())[None, :] < count[:, None]) & np.all(
        (p >= lo - 1e-9) & (p <= hi + 1e-9), axis=-1)
    v = trilinear(vol, p / np.array(ds.spacing, np.float64))
    xs, ys = zip(*ds.opacity)
    a = np.interp(v, xs, ys)
    alpha = np.where(inside, 1.0 - (1.0 - a) ** dt, 0.0)
    b = np.clip(np.floor((v - s0) / (s1 - s0) * BINS), 0, BINS - 1).astype(np.int64)
    corners = np.array([[cx, cy, cz] for cx in (lo[0], hi[0]) for cy in (lo[1], hi[1])
                        for cz in (lo[2], hi[2])])
    zc = (corners - P) @ f
    return {"alpha": alpha, "bin": b, "t": t, "z": t * (d @ f)[:, None],
            "z_range": (max(0.0, zc.min()), zc.max()),
            "colors": np.asarray(color_function(ds.colors)(bin_centers(BINS, (s0, s1))))}


def intervals(rays, L, rule):
    """Interval of every sample: conventions item 16's fine slabs, each given to the interval
    holding its middle value of ``rule(C)`` over the pixel's ``rule(C_total)``."""
    K = fine_slab_count(L)
    z0, z1 = rays["z_range"]
    slab = np.clip(np.floor((rays["z"] - z0) / (z1 - z0) * K), 0, K - 1).astype(np.int64)
    tau = -np.log1p(-rays["alpha"])
    Q = np.zeros((tau.shape[0], K))
    np.add.at(Q, (np.repeat(np.arange(tau.shape[0]), tau.shape[1]), slab.ravel()), tau.ravel())
    C = np.cumsum(Q, axis=1)
    g = RULES[rule]
    with np.errstate(invalid="ignore", divide="ignore"):
        of_slab = np.floor(L * (g(C - Q) + g(C)) / (2 * g(C[:, -1:])))
    of_slab = np.clip(np.nan_to_num(of_slab), 0, L - 1).astype(np.int64)
    return np.take_along_axis(of_slab, slab, axis=1)


def interval_data(rays, keep):
    """F, T, D, Tau, M1, M2 (float64) of the samples where ``keep``, T_i from the first."""
    a = np.where(keep, rays["alpha"], 0.0)
    P = a.shape[0]
    Ti = np.cumprod(np.concatenate([np.ones((P, 1)), 1 - a[:, :-1]], axis=1), axis=1)
    light, tau, t = a * Ti, -np.log1p(-a), rays["t"]
    rows = (np.repeat(np.arange(P), a.shape[1]), rays["bin"].ravel())
    out = []
    for w in (light, light * t, tau, tau * t, tau * t * t):
        acc = np.zeros((P, BINS))
        np.add.at(acc, rows, w.ravel())
        out.append(acc)
    F, D, Tau, M1, M2 = out
    return F, np.prod(1 - a, axis=1), D, Tau, M1, M2


def reconstruct(blocks, method, s):
    Fp = Tp = None
    for F, T, D, Tau, M1, M2 in blocks:
        if method == "consistent":
            f, t = consistent.modulate(F, T, D, Tau, s)
        else:
            f, t = spread.modulate(F, T, Tau, M1, M2, s)
        if Fp is None:
            Fp, Tp = f.copy(), t.copy()
        else:
            Fp += Tp[:, None] * f
            Tp *= t
    return Fp


def ground_truth(rays, s):
    a = 1.0 - (1.0 - rays["alpha"]) ** s[rays["bin"]]
    Ti = np.cumprod(np.concatenate([np.ones((a.shape[0], 1)), 1 - a[:, :-1]], axis=1), axis=1)
    return np.einsum("pm,pmc->pc", a * Ti, rays["colors"][rays["bin"]])


def rgb8(c):
    return np.round(np.clip(c, 0.0, 1.0) * 255.0)


def measure(ds, size, counts):
    rays = replay(ds, size)
    factors = {"s = 1": np.ones(BINS), **cases(BINS)}
    truth = {name: rgb8(ground_truth(rays, s)) for name, s in factors.items()}
    out = {}
    for L in counts:
        for rule in RULES:
            iv = intervals(rays, L, rule)
            blocks = [interval_data(rays, iv == l) for l in range(L)]
            for method in METHODS:
                errs = {}
                for name, s in factors.items():
                    e = np.abs(rgb8(reconstruct(blocks, method, s) @ rays["colors"])
                               - truth[name])
                    errs[name] = {"mean": float(e.mean()), "max": int(e.max())}
                worst = {"mean": max(e["mean"] for n, e in errs.items() if n != "s = 1"),
                         "max": max(e["max"] for n, e in errs.items() if n != "s = 1")}
                out.setdefault(str(L), {}).setdefault(rule, {})[method] = {
                    "cases": errs, "worst": worst}
                print("layers_channels: %s L=%d %s %s worst %.3f / %d (s = 1: %.3f / %d)" % (
                    ds.name, L, rule, method, worst["mean"], worst["max"],
                    errs["s = 1"]["mean"], errs["s = 1"]["max"]), flush=True)
    return out


def report(doc):
    lines = ["# Which per-interval data makes opacity modulation near-exact", "",
             "Generated by `%s` (%s; %dx%d, %d bins; per-sample replay of the renderer's rays, "
             "see the script's docstring)." % (doc["command"], time.strftime("%Y-%m-%d",
                                                                            time.gmtime()),
                                               doc["size"], doc["size"], BINS),
             "Worst case (mean / max, 8-bit) over the cases of `layers.md`; in brackets the "
             "error at s = 1 (no modulation). `consistent` uses F, T, D, Tau per interval (what "
             "a store holds today); `spread` (`raf.spread`) uses F, T, Tau and the per-bin "
             "moments M1, M2 of the position of the optical depth.", ""]
    counts = sorted({int(L) for d in doc["datasets"].values() for L in d})
    cols = [(rule, m) for rule in RULES for m in METHODS]
    for name, d in doc["datasets"].items():
        lines += ["**%s**" % name, "", "| L | " + " | ".join(
            "%s, %s" % (m, "intervals by " + rule) for rule, m in cols) + " |",
            "|---" * (len(cols) + 1) + "|"]
        for L in counts:
            cells = []
            for rule, m in cols:
                x = d[str(L)][rule][m]
                cells.append("%.3f / %d (%.3f / %d)" % (
                    x["worst"]["mean"], x["worst"]["max"], x["cases"]["s = 1"]["mean"],
                    x["cases"]["s = 1"]["max"]))
            lines.append("| %d | %s |" % (L, " | ".join(cells)))
        lines.append("")
    lines += ["## At L = 4, worst over every dataset", ""]
    for rule, m in cols:
        ws = [d["4"][rule][m]["worst"] for d in doc["datasets"].values() if "4" in d]
        if ws:
            mean, mx = max(w["mean"] for w in ws), max(w["max"] for w in ws)
            lines.append("- %s, intervals by %s: mean %.3f / max %d: target (mean <= %.1f, "
                         "max <= %d) %s" % (m, rule, mean, mx, TARGET_MEAN, TARGET_MAX,
                                            "met" if mean <= TARGET_MEAN and mx <= TARGET_MAX
                                            else "not met"))
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--datasets", default="marschner_lobb,neghip,hcci_oh,csafe_heptane")
    p.add_argument("--layers", default="1,4,8")
    p.add_argument("-o", "--output", default=os.path.join(HERE, "results"))
    a = p.parse_args()
    doc = {"command": "/usr/bin/python3 Benchmarks/exploration/layers_channels.py " + " ".join(
        sys.argv[1:]), "size": a.size, "datasets": {}, "skipped": []}
    for name in a.datasets.split(","):
        ds = DATASETS[name]
        if not ds.analytic and not ds.path.is_file():
            print("layers_channels: skipping %s: test data missing (%s)" % (name, ds.path))
            doc["skipped"].append(name)
            continue
        doc["datasets"][name] = measure(ds, a.size, [int(x) for x in a.layers.split(",")])
    os.makedirs(a.output, exist_ok=True)
    for fname, text in (("layers_channels.json", json.dumps(doc, indent=1)),
                        ("layers_channels.md", report(doc))):
        tmp = os.path.join(a.output, fname + ".partial")
        with open(tmp, "w") as fh:
            fh.write(text)
        os.replace(tmp, os.path.join(a.output, fname))


if __name__ == "__main__":
    main()
