"""Which per-interval quantity makes opacity modulation near-exact: a per-sample replay.

    /usr/bin/python3 Benchmarks/exploration/layers_channels.py [--size 128] [--layers 1,2,4,8]
                                                             [--encodings a,b,...]
                                                             [--datasets a,b,...] [-o DIR]

``layers.py`` measures what the renderer's stores give. This script asks what they would give
with other data, without changing the renderer: it replays the renderer's rays in numpy (the
contract's sampler: the volumes' default views, trilinear interpolation, opacity correction,
16 bins), so it knows every sample of every ray, and builds from the samples

- the intervals of conventions item 16 (K = 8 L fine view-depth slabs) closed at 1 / L of the
  pixel's accumulated *opacity* ``1 - exp(-C)``, C the optical depth from the front (the rule
  before the moments channel), and closed at 1 / L of ``log(1 + C)`` (the rule now, decided by
  :func:`raf.depthlayers.assign_intervals` from the fixed-point slab depths as the renderer
  does: opaque stretches no longer end up in one interval);
- per interval the RAF (F, T, D, Tau) and the per-bin moments of the position of the optical
  depth, ``M1 = sum tau_i w_i`` and ``M2 = sum tau_i w_i^2`` (w the sample's view depth minus
  the box's nearest view depth, the store's ``moment_origin``), sums like Tau that compose
  exactly over intervals and processes;

and reconstructs the five opacity changes of ``layers.py`` plus s = 1 with ``consistent`` on
each interval (what the stores give today; its L = 1 and L = 4 opacity-rule numbers must equal
``layers.md``'s, which checks the replay) and with :mod:`raf.spread` (which needs M1 and M2).
Ground truth is the DVR of the same samples with the modulated opacities. Errors as in
``layers.md``: 8-bit, mean over pixels and channels, and max; worst over the cases.

Then the stores: the log-rule intervals with every channel (D, Tau, M1, M2) are written with
:func:`raf.write_store` in every encoding (``--encodings``) at every L, read back and
reconstructed with :func:`raf.reconstruct`, method ``auto`` (``layered`` with the spread model
from L = 2), which gives error against bytes per pixel (all arrays of the entry and its layers).

Writes ``layers_channels.json``, ``layers_channels.md``, ``figure_channels_vs_L.png`` and
``figure_channels_vs_bytes.png`` in the output folder (default ``results/``). Plain numpy (and
matplotlib for the figures); the real volumes are used when the test-data folder is present.
"""

import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import numpy as np  # noqa: E402

import raf  # noqa: E402
from raf import consistent, depthlayers, spread  # noqa: E402
from raf.tf import bin_centers, color_function  # noqa: E402
from datasets import DATASETS  # noqa: E402
from layerbench import (BINS, TARGET_MAX, TARGET_MEAN, cases, error, plot_vs_bytes,  # noqa: E402
                        plot_vs_layers, rgb8, target_met, worst, write_results)

RULES = ("opacity", "log optical depth")
METHODS = ("consistent", "spread")
ENCODINGS = ("float32", "png16", "png16-log", "png8", "png-depth", "gmm", "kde")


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
    holding its middle value of ``rule(C)`` over the pixel's ``rule(C_total)``: the log rule by
    :func:`raf.depthlayers.assign_intervals` on the fixed-point slab depths (what the renderer
    does), the opacity rule (the previous one) on float sums."""
    K = depthlayers.fine_slab_count(L)
    z0, z1 = rays["z_range"]
    slab = np.clip(np.floor((rays["z"] - z0) / (z1 - z0) * K), 0, K - 1).astype(np.int64)
    P = slab.shape[0]
    rows = np.repeat(np.arange(P), slab.shape[1])
    with np.errstate(divide="ignore"):
        tau = -np.log1p(-rays["alpha"])
    if rule == "log optical depth":
        Q = np.zeros((P, K), np.uint64)
        np.add.at(Q, (rows, slab.ravel()), depthlayers.fixed_optical_depth(tau).ravel())
        of_slab = depthlayers.assign_intervals(Q, L)
        return np.take_along_axis(of_slab, slab, axis=1)
    Q = np.zeros((P, K))
    np.add.at(Q, (rows, slab.ravel()), tau.ravel())
    C = np.cumsum(Q, axis=1)
    g = lambda c: -np.expm1(-c)  # noqa: E731
    with np.errstate(invalid="ignore", divide="ignore"):
        of_slab = np.floor(L * (g(C - Q) + g(C)) / (2 * g(C[:, -1:])))
    of_slab = np.clip(np.nan_to_num(of_slab), 0, L - 1).astype(np.int64)
    return np.take_along_axis(of_slab, slab, axis=1)


def interval_data(rays, keep):
    """F, T, D, Tau, M1, M2 (float64) of the samples where ``keep``, T_i from the first; D, M1
    and M2 with the view depth measured from the box's nearest (the store's moment origin)."""
    a = np.where(keep, rays["alpha"], 0.0)
    P = a.shape[0]
    Ti = np.cumprod(np.concatenate([np.ones((P, 1)), 1 - a[:, :-1]], axis=1), axis=1)
    with np.errstate(divide="ignore"):
        tau = -np.log1p(-a)
    light, w = a * Ti, rays["z"] - rays["z_range"][0]
    rows = (np.repeat(np.arange(P), a.shape[1]), rays["bin"].ravel())
    out = []
    with np.errstate(invalid="ignore"):
        weights = (light, light * w, tau, np.where(tau > 0, tau * w, 0.0),
                   np.where(tau > 0, tau * w * w, 0.0))
    for x in weights:
        acc = np.zeros((P, BINS))
        np.add.at(acc, rows, x.ravel())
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


def store_errors(rays, blocks, size, L, encoding, factors, truth, tmp):
    """Write the intervals (log rule, every channel) as a store in ``encoding``, read it back,
    reconstruct every case with method auto: worst error, bytes per pixel, the method."""
    def img(a):
        return np.asarray(a, np.float32).reshape((size, size) + np.shape(a)[1:])
    layers = [dict(zip(depthlayers.ARRAYS, (img(x) for x in b))) for b in blocks]
    composed = depthlayers.compose(layers)
    entry = dict(time_step=0, time=0.0, view=0, encoding=encoding,
                 meta={"range": [0.0, 1.0], "moment_origin": float(rays["z_range"][0])},
                 **{n: composed[n].astype(np.float32) for n in depthlayers.ARRAYS})
    if L > 1:
        entry.update(layers=layers, layer_boundaries=depthlayers.interval_fractions(L))
    path = os.path.join(tmp, "s.raf")
    e = raf.write_store(path, entry).single()
    colors = rays["colors"]
    errs = {name: error(raf.reconstruct(e, colors, opacity_scale=s),
                        truth[name].reshape(size, size, 3))
            for name, s in factors.items()}
    nbytes = sum(e.payload_bytes().values()) + sum(sum(l.payload_bytes().values())
                                                  for l in e.layers)
    method = raf.modulation.check_method("auto", raf.modulation.channels_of(e))
    shutil.rmtree(path)
    return {"L": L, "bytes_per_pixel": nbytes / (size * size), "method": method,
            "cases": errs, "worst": worst(v for k, v in errs.items() if k != "s = 1")}


def measure(ds, size, counts, encodings, tmp):
    rays = replay(ds, size)
    factors = {"s = 1": np.ones(BINS), **cases(BINS)}
    truth = {name: ground_truth(rays, s) for name, s in factors.items()}
    out = {"layers": {}, "encodings": {e: [] for e in encodings}}
    for L in counts:
        for rule in RULES:
            iv = intervals(rays, L, rule)
            blocks = [interval_data(rays, iv == l) for l in range(L)]
            for method in METHODS:
                errs = {}
                for name, s in factors.items():
                    errs[name] = error(reconstruct(blocks, method, s) @ rays["colors"],
                                       truth[name])
                w = worst(e for n, e in errs.items() if n != "s = 1")
                out["layers"].setdefault(str(L), {}).setdefault(rule, {})[method] = {
                    "cases": errs, "worst": w}
                print("layers_channels: %s L=%d %s %s worst %.3f / %d (s = 1: %.3f / %d)" % (
                    ds.name, L, rule, method, w["mean"], w["max"],
                    errs["s = 1"]["mean"], errs["s = 1"]["max"]), flush=True)
            if rule != "log optical depth":
                continue
            for enc in encodings:
                t0 = time.perf_counter()
                row = store_errors(rays, blocks, size, L, enc, factors, truth, tmp)
                out["encodings"][enc].append(row)
                print("layers_channels: %s L=%d store %s (%s) %.0f B/px worst %.3f / %d "
                      "(s = 1: %.3f / %d) %.1f s" % (
                          ds.name, L, enc, row["method"], row["bytes_per_pixel"],
                          row["worst"]["mean"], row["worst"]["max"],
                          row["cases"]["s = 1"]["mean"], row["cases"]["s = 1"]["max"],
                          time.perf_counter() - t0), flush=True)
    return out


def report(doc):
    lines = ["# Which per-interval data makes opacity modulation near-exact", "",
             "Generated by `%s` (%s; %dx%d, %d bins; per-sample replay of the renderer's rays, "
             "see the script's docstring)." % (doc["command"], time.strftime("%Y-%m-%d",
                                                                            time.gmtime()),
                                               doc["size"], doc["size"], BINS),
             "Worst case (mean / max, 8-bit) over the cases of `layers.md`; in brackets the "
             "error at s = 1 (no modulation). `consistent` uses F, T, D, Tau per interval (what "
             "a store held before the moments); `spread` (`raf.spread`) uses F, T, Tau and the "
             "per-bin moments M1, M2 of the position of the optical depth.", ""]
    counts = sorted({int(L) for d in doc["datasets"].values() for L in d["layers"]})
    cols = [(rule, m) for rule in RULES for m in METHODS]
    for name, d in doc["datasets"].items():
        lines += ["**%s**" % name, "", "| L | " + " | ".join(
            "%s, %s" % (m, "intervals by " + rule) for rule, m in cols) + " |",
            "|---" * (len(cols) + 1) + "|"]
        for L in counts:
            cells = []
            for rule, m in cols:
                x = d["layers"][str(L)][rule][m]
                cells.append("%.3f / %d (%.3f / %d)" % (
                    x["worst"]["mean"], x["worst"]["max"], x["cases"]["s = 1"]["mean"],
                    x["cases"]["s = 1"]["max"]))
            lines.append("| %d | %s |" % (L, " | ".join(cells)))
        lines.append("")
    lines += ["## At L = 4, worst over every dataset", ""]
    for rule, m in cols:
        ws = [d["layers"]["4"][rule][m]["worst"] for d in doc["datasets"].values()
              if "4" in d["layers"]]
        if ws:
            w = worst(ws)
            lines.append("- %s, intervals by %s: mean %.3f / max %d: target (mean <= %.1f, "
                         "max <= %d) %s" % (m, rule, w["mean"], w["max"], TARGET_MEAN,
                                            TARGET_MAX, target_met(w)))
    lines += ["", "## The stores: error against bytes per pixel", "",
              "The log-rule intervals with D, Tau, M1 and M2 written by `raf.write_store` in "
              "each encoding, read back, `raf.reconstruct` with method auto (`layered` with "
              "the spread model from L = 2; `consistent` at L = 1, where the entry has no "
              "layers). Worst case mean / max; in brackets s = 1; then bytes per pixel of the "
              "entry and its layers.", ""]
    for name, d in doc["datasets"].items():
        if not any(d["encodings"].values()):
            continue
        lines += ["**%s**" % name, "", "| encoding | " + " | ".join(
            "L = %d" % L for L in counts) + " |", "|---" * (len(counts) + 1) + "|"]
        for enc, rows in d["encodings"].items():
            by = {r["L"]: r for r in rows}
            lines.append("| %s | %s |" % (enc, " | ".join(
                "%.3f / %d (%.3f / %d); %.0f B" % (
                    by[L]["worst"]["mean"], by[L]["worst"]["max"],
                    by[L]["cases"]["s = 1"]["mean"], by[L]["cases"]["s = 1"]["max"],
                    by[L]["bytes_per_pixel"]) if L in by else "—" for L in counts)))
        lines.append("")
    encs = list(dict.fromkeys(e for d in doc["datasets"].values() for e in d["encodings"]))
    if encs:
        lines += ["## Target at L = 4 from the stores, worst over every dataset", ""]
        for enc in encs:
            ws = [r["worst"] for d in doc["datasets"].values()
                  for r in d["encodings"].get(enc, []) if r["L"] == 4]
            if ws:
                w = worst(ws)
                lines.append("- %s: mean %.3f / max %d: %s" % (enc, w["mean"], w["max"],
                                                                target_met(w)))
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--datasets", default="marschner_lobb,neghip,hcci_oh,csafe_heptane")
    p.add_argument("--layers", default="1,2,4,8")
    p.add_argument("--encodings", default=",".join(ENCODINGS),
                   help="encodings of the store sweep (empty: none)")
    p.add_argument("-o", "--output", default=os.path.join(HERE, "results"))
    a = p.parse_args()
    doc = {"command": "/usr/bin/python3 Benchmarks/exploration/layers_channels.py " + " ".join(
        sys.argv[1:]), "size": a.size, "datasets": {}, "skipped": []}
    counts = [int(x) for x in a.layers.split(",")]
    encodings = [x for x in a.encodings.split(",") if x]
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.datasets.split(","):
            ds = DATASETS[name]
            if not ds.analytic and not ds.path.is_file():
                print("layers_channels: skipping %s: test data missing (%s)" % (name, ds.path))
                doc["skipped"].append(name)
                continue
            doc["datasets"][name] = measure(ds, a.size, counts, encodings, tmp)
    write_results(a.output, {"layers_channels.json": json.dumps(doc, indent=1),
                             "layers_channels.md": report(doc)})
    series = {name: {"%s, %s rule" % (m, rule.split()[0]): {
        int(L): x[rule][m]["worst"] for L, x in d["layers"].items()}
        for rule in RULES for m in METHODS} for name, d in doc["datasets"].items()}
    plot_vs_layers(os.path.join(a.output, "figure_channels_vs_L.png"), series,
                   "Per-sample replay: worst case over the opacity changes by depth layers L "
                   "(dashed: issue 14 targets at L = 4)")
    if encodings:
        plot_vs_bytes(os.path.join(a.output, "figure_channels_vs_bytes.png"),
                      {name: d["encodings"] for name, d in doc["datasets"].items()},
                      "Stores with the moments (log rule), each encoding at L = 1, 2, 4, 8 "
                      "(labels), method auto")


if __name__ == "__main__":
    main()
