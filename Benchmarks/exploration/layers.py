"""Depth layers on the exploration cases: error of every modulation method against ground truth
as the number of depth layers L grows, and against the bytes per pixel of each encoding.

    xvfb-run -a pvbatch Benchmarks/exploration/layers.py [--size 256] [--datasets a,b,...]
                                                         [--layers 1,2,4,8] [-o DIR]

Runs in pvbatch (:mod:`pvscene`: the RAF filter renders each RAF with ``DepthLayers`` L and
every ground truth, in one process). The cases are the opacity changes that the single-interval
methods get most wrong (issue 14): all bins x0.5 and x2, the high half of the bins x0.2, the low
half x3, and the four middle bins removed (s = 0); 16 bins, colours constant per bin (ground truth
with ``PerBinColors``, so the error is the modulation's alone), the volumes' own views and
opacity functions (``datasets.py``). The real volumes are used when the test-data folder is
present, the closed-form Marschner-Lobb volume always.

The layers are the renderer's per-pixel intervals closed by accumulated opacity (conventions
item 16: 8 L fine view-depth slabs merged at each pixel into L intervals of about 1 / L of its
opacity each). For every L the methods the RAF supports are compared (``layered`` from L = 2); "best" is the
method with the smallest worst case over all cases. The stores are then written in every
encoding (``--encodings``) with their layers, read back and reconstructed with ``auto``, which
gives error against bytes per pixel (all arrays of the entry and of its layers).

Writes ``layers.json`` (every number), ``layers.md`` (the tables and the targets of issue 14
stated as met or not), ``figure_layers_vs_L.png`` and ``figure_layers_vs_bytes.png`` in the
output folder (default ``results/``).
"""

import argparse
import json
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
from raf import depthlayers, modulation  # noqa: E402
from raf.depthlayers import fine_slab_count  # noqa: E402
from raf.tf import bin_centers, color_function  # noqa: E402
from datasets import DATASETS  # noqa: E402
from figures import ArrayRaf  # noqa: E402
from layerbench import (BINS, TARGET_MAX, TARGET_MEAN, cases, error, plot_vs_bytes,  # noqa: E402
                        plot_vs_layers, worst, write_results)

ENCODINGS = ("float32", "png16", "png16-log", "png8", "gmm", "gmm-fixed", "kde")


class Layer:
    def __init__(self, arrays):
        for name in depthlayers.ARRAYS:
            setattr(self, name, arrays.get(name))


class LayeredRaf(ArrayRaf):
    """A RAF in memory with its depth layers, with the attributes :func:`raf.reconstruct`
    reads from a store entry."""

    def __init__(self, result, opacity):
        super().__init__(result, opacity)
        self.layers = [Layer(l) for l in result.get("layers", [])]


def methods_for(r):
    chans = modulation.channels_of(r)
    out = []
    for m in modulation.METHODS:
        try:
            modulation.check_method(m, chans)
        except raf.RafError:
            continue
        out.append(m)
    return out


def entry_bytes(e):
    total = sum(e.payload_bytes().values())
    return total + sum(sum(l.payload_bytes().values()) for l in e.layers)


def measure_dataset(ds, size, counts, encodings, tmp):
    from pvscene import Scene

    scene = Scene(ds, size=(size, size), bins=BINS)
    factors = cases(BINS)
    gts, rafs = {}, {}
    out = {"cases": {k: v.tolist() for k, v in factors.items()}, "layers": {}}
    for L in counts:
        scene.settings.depth_layers = L
        t0 = time.perf_counter()
        res = scene.raf()
        render_s = time.perf_counter() - t0
        r = LayeredRaf(res, ds.opacity)
        rafs[L] = (res, r)
        out["channels"] = [n for n in raf.layout.OPTIONAL_PAYLOADS
                           if getattr(r, n, None) is not None]
        colors = color_function(ds.colors)(bin_centers(r.bins, r.range))
        if not gts:
            for name, s in factors.items():
                gts[name] = scene.dvr(s, per_bin=True)
        per_method = {}
        for m in methods_for(r):
            errs = {}
            for name, s in factors.items():
                # ground truth over black, as raf.reconstruct composes by default
                errs[name] = error(raf.reconstruct(r, colors, opacity_scale=s, method=m),
                                   gts[name][0])
            per_method[m] = {"cases": errs, "worst": worst(list(errs.values()))}
        best = min(per_method, key=lambda m: (per_method[m]["worst"]["max"],
                                              per_method[m]["worst"]["mean"]))
        out["layers"][str(L)] = {"methods": per_method, "best": best,
                                 "render_s": render_s}
        print("layers: %s L=%d best %s worst mean %.3f max %d" % (
            ds.name, L, best, per_method[best]["worst"]["mean"],
            per_method[best]["worst"]["max"]), flush=True)
    # error against bytes per pixel: every encoding of every L, read back, method auto
    out["encodings"] = {}
    pixels = size * size
    for enc in encodings:
        rows = []
        for L in counts:
            res, r = rafs[L]
            meta = dict(res["meta"])
            for k in ("size", "bins", "layer_boundaries"):
                meta.pop(k, None)
            entry = dict(time_step=0, time=0.0, view=0, meta=meta, encoding=enc,
                         attenuation=res["attenuation"], transmittance=res["transmittance"],
                         **{c: res.get(c) for c in raf.layout.OPTIONAL_PAYLOADS})
            if L > 1:
                entry.update(layers=res["layers"], layer_boundaries=res["meta"]["layer_boundaries"])
            path = os.path.join(tmp, "s.raf")
            t0 = time.perf_counter()
            e = raf.write_store(path, entry).single()
            write_s = time.perf_counter() - t0
            colors = color_function(ds.colors)(bin_centers(e.bins, e.range))
            errs = {name: error(raf.reconstruct(e, colors, opacity_scale=s), gts[name][0])
                    for name, s in factors.items()}
            rows.append({"L": L, "bytes_per_pixel": entry_bytes(e) / pixels,
                         "method": modulation.check_method("auto", modulation.channels_of(e)),
                         "cases": errs, "worst": worst(list(errs.values())),
                         "write_s": write_s})
            shutil.rmtree(path)
            print("layers: %s %s L=%d %.1f B/px worst mean %.3f max %d" % (
                ds.name, enc, L, rows[-1]["bytes_per_pixel"], rows[-1]["worst"]["mean"],
                rows[-1]["worst"]["max"]), flush=True)
        out["encodings"][enc] = rows
    return out


def plot_figures(directory, doc):
    """figure_layers_vs_L.png (every method's worst case by L) and figure_layers_vs_bytes.png
    (each encoding, method auto)."""
    series = {}
    for name, d in doc["datasets"].items():
        by = {}
        for L, x in d["layers"].items():
            for m, v in x["methods"].items():
                by.setdefault(m, {})[int(L)] = v["worst"]
        series[name] = by
    plot_vs_layers(os.path.join(directory, "figure_layers_vs_L.png"), series,
                   "Error against ground truth over the opacity-change cases, by depth layers "
                   "(dashed: issue 14 target at L = 4)")
    plot_vs_bytes(os.path.join(directory, "figure_layers_vs_bytes.png"),
                  {name: d["encodings"] for name, d in doc["datasets"].items()},
                  "Error against bytes per pixel, each encoding at L = 1, 2, 4, 8 (labels), "
                  "method auto")


def report(doc):
    lines = ["# Depth layers on the exploration cases", "",
             "Generated by `%s` (%s; %dx%d, %d bins, channels %s)." % (
                 doc["command"], time.strftime("%Y-%m-%d", time.gmtime()), doc["size"],
                 doc["size"], BINS, ", ".join(doc.get("channels", ["depth", "tau"]))),
             "Errors are 8-bit (0..255) differences from ground truth with per-bin colours, "
             "worst case over the cases %s." % ", ".join("`%s`" % c for c in doc["cases"]), ""]
    all_L = sorted({int(L) for d in doc["datasets"].values() for L in d["layers"]})
    lines += ["## Best method's worst case by depth layers L (mean / max)", "",
              "| dataset | " + " | ".join("L = %d" % L for L in all_L) + " |",
              "|---" * (len(all_L) + 1) + "|"]
    for name, d in doc["datasets"].items():
        cells = []
        for L in all_L:
            x = d["layers"].get(str(L))
            cells.append("—" if x is None else "%s %.3f / %d" % (
                x["best"], x["methods"][x["best"]]["worst"]["mean"],
                x["methods"][x["best"]]["worst"]["max"]))
        lines.append("| %s | %s |" % (name, " | ".join(cells)))
    lines += ["", "## What a layered render holds (16 bins, F, T, D and Tau; conventions item 16)", "",
              "A render keeps the RAF, K = 8 L fine slabs and the L layers at once; the store "
              "and the output keep the RAF and the L layers. Render seconds: one process, "
              "loaded machine, indicative only.", "",
              "| L | fine slabs K | working bytes/px | output bytes/px | composited images | "
              "render s (per dataset) |", "|---|---|---|---|---|---|"]
    per_image = 4 * ((1 + len(doc.get("channels", [0, 0]))) * BINS + 1)
    for L in all_L:
        K = fine_slab_count(L)
        working = (1 + (K + L if L > 1 else 0)) * per_image
        output = (1 + (L if L > 1 else 0)) * per_image
        secs = ", ".join("%.2f" % d["layers"][str(L)]["render_s"] for d in doc["datasets"].values()
                         if str(L) in d["layers"])
        lines.append("| %d | %s | %d | %d | %d | %s |" % (
            L, K if L > 1 else "—", working, output, 1 + (K if L > 1 else 0), secs))
    lines += ["", "## Every method's worst case (mean / max)", ""]
    for name, d in doc["datasets"].items():
        methods = list(modulation.METHODS)
        lines += ["**%s**" % name, "", "| L | " + " | ".join(methods) + " |",
                  "|---" * (len(methods) + 1) + "|"]
        for L in sorted(int(x) for x in d["layers"]):
            ms = d["layers"][str(L)]["methods"]
            lines.append("| %d | %s |" % (L, " | ".join(
                "%.3f / %d" % (ms[m]["worst"]["mean"], ms[m]["worst"]["max"]) if m in ms else "—"
                for m in methods)))
        lines.append("")
    lines += ["## Error against bytes per pixel (method auto; mean / max; B/px)", ""]
    for name, d in doc["datasets"].items():
        lines += ["**%s**" % name, "", "| encoding | " + " | ".join(
            "L = %d" % L for L in all_L) + " |", "|---" * (len(all_L) + 1) + "|"]
        for enc, rows in d["encodings"].items():
            by = {r["L"]: r for r in rows}
            lines.append("| %s | %s |" % (enc, " | ".join(
                "%.3f / %d; %.0f B" % (by[L]["worst"]["mean"], by[L]["worst"]["max"],
                                       by[L]["bytes_per_pixel"]) if L in by else "—"
                for L in all_L)))
        lines.append("")
    t = doc.get("target")
    if t:
        lines += ["## Target (issue 14 item 2)", "",
                  "At L = 4 the worst case over all cases and datasets of the best method "
                  "(float32) is mean **%.3f**/255 (target <= %.1f) and max **%d**/255 "
                  "(target <= %d): mean %s, max %s; worst dataset for the max: %s." % (
                      t["mean"], TARGET_MEAN, t["max"], TARGET_MAX,
                      "met" if t["mean_met"] else "NOT met", "met" if t["max_met"] else "NOT met",
                      t["worst_dataset"]), ""]
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--datasets", default="marschner_lobb,neghip,hcci_oh,csafe_heptane")
    p.add_argument("--layers", default="1,2,4,8")
    p.add_argument("--encodings", default=",".join(ENCODINGS))
    p.add_argument("-o", "--output", default=os.path.join(HERE, "results"))
    a = p.parse_args()
    counts = [int(x) for x in a.layers.split(",")]
    encodings = [x for x in a.encodings.split(",") if x]
    os.makedirs(a.output, exist_ok=True)
    start = time.perf_counter()
    doc = {"command": "xvfb-run -a pvbatch Benchmarks/exploration/layers.py " + " ".join(
        sys.argv[1:]), "size": a.size, "bins": BINS, "cases": list(cases(BINS)),
        "datasets": {}, "skipped": []}
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.datasets.split(","):
            ds = DATASETS[name]
            if not ds.analytic and not ds.path.is_file():
                print("layers: skipping %s: test data missing (%s)" % (name, ds.path), flush=True)
                doc["skipped"].append(name)
                continue
            t0 = time.perf_counter()
            doc["datasets"][name] = measure_dataset(ds, a.size, counts, encodings, tmp)
            doc["datasets"][name]["seconds"] = time.perf_counter() - t0
    if doc["datasets"]:
        doc["channels"] = next(iter(doc["datasets"].values()))["channels"]
    if all("4" in d["layers"] for d in doc["datasets"].values()) and doc["datasets"]:
        # the best method over all datasets at L = 4: smallest worst case over every case
        methods = set.intersection(*(set(d["layers"]["4"]["methods"])
                                     for d in doc["datasets"].values()))
        def overall(m):
            ws = [d["layers"]["4"]["methods"][m]["worst"] for d in doc["datasets"].values()]
            return worst(ws)
        best = min(methods, key=lambda m: (overall(m)["max"], overall(m)["mean"]))
        w = overall(best)
        worst_ds = max(doc["datasets"], key=lambda n: doc["datasets"][n]["layers"]["4"][
            "methods"][best]["worst"]["max"])
        doc["target"] = {"L": 4, "method": best, "mean": w["mean"], "max": w["max"],
                         "mean_met": w["mean"] <= TARGET_MEAN, "max_met": w["max"] <= TARGET_MAX,
                         "worst_dataset": worst_ds}
    doc["seconds"] = time.perf_counter() - start
    plot_figures(a.output, doc)
    write_results(a.output, {"layers.json": json.dumps(doc, indent=1),
                             "layers.md": report(doc)})
    print("layers: done in %.1f s; wrote %s" % (doc["seconds"], a.output), flush=True)


if __name__ == "__main__":
    main()
