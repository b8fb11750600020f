"""The paper's exploration figures on real volumes: Figure 3 (recolouring and opacity modulation
from the RAF alone, next to ground truth) and Figure 5(a) (error against ground truth as the
opacity is scaled), for every modulation method, plus the occluded-feature case.

    xvfb-run -a pvbatch Benchmarks/exploration/figures.py [--size 256] [--datasets a,b,...]
                                                          [-o Benchmarks/exploration/results]

Runs in pvbatch (it renders the RAFs and every ground-truth DVR through the RAF filter, in one
process: :mod:`pvscene`) and plots with matplotlib. Writes, in the output folder:

- ``figure3_<dataset>.png``: ground truth and reconstruction with the original transfer
  function, with an opacity modulation (every method), and recoloured with another colour map;
  the mean 8-bit pixel error against the ground truth under each reconstruction;
- ``figure5a_<dataset>.png``: mean pixel error against ground truth for factors 0..2 applied to
  all bins, and to single bins, one curve per method;
- ``occluded.png``: opaque shells made transparent: what the ground truth shows and the RAF
  cannot;
- ``results.json``: every number plotted, the settings and the run time.

Figure 3 uses ground truth with each sample's own colour (what ParaView shows), so its errors
include the binning error of the colours; Figure 5(a) uses ground truth with the colour of each
sample's bin (``--ground-truth-per-bin``), so that its curves are the error of the modulation
method alone (zero at factor 1 for every method).
"""

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import numpy as np  # noqa: E402

import raf  # noqa: E402
from raf import layout, modulation  # noqa: E402
from raf.tf import bin_centers, color_function, colormap  # noqa: E402
from datasets import DATASETS  # noqa: E402

METHODS = list(modulation.METHODS)
SCALES = np.round(np.linspace(0.0, 2.0, 11), 3)


class ArrayRaf:
    """A RAF held in memory with the attributes :func:`raf.reconstruct` reads from an entry."""

    def __init__(self, result, opacity):
        self.attenuation = result["attenuation"]
        self.transmittance = result["transmittance"]
        for name in layout.OPTIONAL_PAYLOADS:
            setattr(self, name, result.get(name))
        self.bins = self.attenuation.shape[-1]
        self.range = tuple(result["meta"]["range"])
        self.channels = tuple(c for c in layout.CHANNELS
                              if all(result.get(n) is not None for n in layout.CHANNEL_ARRAYS[c]))
        self.meta = {"opacity": [list(p) for p in opacity]}


def rgb8(img):
    return raf.to_uint8(np.clip(img, 0.0, 1.0))


def error(img, gt):
    f = raf.compare_images(rgb8(img), rgb8(gt))
    return {"mean_abs": f["mean_abs"], "max_abs": f["max_abs"],
            "psnr": None if not np.isfinite(f["psnr"]) else f["psnr"]}


def over(rgb_t, background=(0.0, 0.0, 0.0)):
    rgb, t = rgb_t
    return rgb + t[..., None] * np.asarray(background)


def rescaled_colormap(name, rng):
    s0, s1 = rng
    return [(s0 + x * (s1 - s0), r, g, b) for x, r, g, b in colormap(name)]


def figure3(ds, scene, r):
    """Images and errors of Figure 3 for one dataset."""
    colors = color_function(ds.colors)(bin_centers(r.bins, r.range))
    s = ds.factors()
    gt = over(scene.dvr(per_bin=False))
    gt_mod = over(scene.dvr(s, per_bin=False))
    points = rescaled_colormap(ds.recolor, r.range)
    gt_rec = over(scene.dvr(colors=points, per_bin=False))
    rec = raf.reconstruct(r, colors)
    rec_mod = {m: raf.reconstruct(r, colors, opacity_scale=s, method=m) for m in METHODS}
    rec_rec = raf.reconstruct(r, ds.recolor)
    panels = [("ground truth", gt, None), ("RAF, original TF", rec, error(rec, gt)),
              ("ground truth, opacity x s", gt_mod, None)]
    panels += [("RAF, %s" % m, rec_mod[m], error(rec_mod[m], gt_mod)) for m in METHODS]
    panels += [("ground truth, %s" % ds.recolor, gt_rec, None),
               ("RAF, %s" % ds.recolor, rec_rec, error(rec_rec, gt_rec))]
    return panels, s


def figure5a(ds, scene, r):
    """Error curves: {curve label: {method: [mean_abs per scale]}}."""
    colors = color_function(ds.colors)(bin_centers(r.bins, r.range))
    curves = {}
    targets = [("all bins", None)] + [("bin %d" % k, k) for k in ds.single_bins]
    for label, k in targets:
        curves[label] = {m: [] for m in METHODS}
        for sv in SCALES:
            s = np.full(r.bins, sv) if k is None else np.where(np.arange(r.bins) == k, sv, 1.0)
            gt = over(scene.dvr(s, per_bin=True))
            for m in METHODS:
                img = raf.reconstruct(r, colors, opacity_scale=s, method=m)
                curves[label][m].append(error(img, gt)["mean_abs"])
    return curves


def plot_panels(path, title, panels, s=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(panels)
    fig, axes = plt.subplots(1, n, figsize=(2.1 * n, 2.6), dpi=110)
    for ax, (label, img, err) in zip(np.atleast_1d(axes), panels):
        ax.imshow(rgb8(img))
        ax.set_title(label, fontsize=7)
        ax.set_xticks([])
        ax.set_yticks([])
        if err is not None:
            ax.set_xlabel("mean %.3f  max %d" % (err["mean_abs"], err["max_abs"]), fontsize=7)
    if s is not None:
        title += "   (opacity factors: %s)" % ", ".join(
            "bins %d-%d x%g" % (a, b - 1, f) for a, b, f in s)
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_curves(path, title, curves):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = {"layers": ("tab:red", "o"), "depth": ("tab:blue", "s"),
              "consistent": ("tab:green", "^")}
    fig, axes = plt.subplots(1, len(curves), figsize=(3.0 * len(curves), 2.8), dpi=110)
    for ax, (label, per_method) in zip(np.atleast_1d(axes), curves.items()):
        for m, values in per_method.items():
            color, marker = styles.get(m, ("k", "."))
            ax.plot(SCALES, values, color=color, marker=marker, ms=3, lw=1, label=m)
        ax.set_title("opacity of %s scaled" % label, fontsize=8)
        ax.set_xlabel("opacity factor s", fontsize=8)
        ax.set_ylabel("mean pixel error (0..255)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def occluded(ds, scene, r, out):
    """The case no method can fix: opaque shells hide the cores, the RAF never sees them."""
    colors = color_function(ds.colors)(bin_centers(r.bins, r.range))
    s = ds.factors(ds.occluders)
    gt = over(scene.dvr(per_bin=True))
    gt_mod = over(scene.dvr(s, per_bin=True))
    rec = {m: raf.reconstruct(r, colors, opacity_scale=s, method=m) for m in METHODS}
    panels = [("ground truth", gt, None), ("ground truth, shells removed", gt_mod, None)]
    panels += [("RAF, %s" % m, rec[m], error(rec[m], gt_mod)) for m in METHODS]
    plot_panels(out, ds.title + ": shell bins set to s = 0", panels, ds.occluders)
    # How much of the revealed light the RAF holds at all: the F of the bins behind the shells.
    hidden = float(np.mean(r.transmittance))
    return {"errors": {m: error(rec[m], gt_mod) for m in METHODS},
            "factors": ds.factors(ds.occluders).tolist(), "mean_transmittance": hidden}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--datasets", default="neghip,hcci_oh,csafe_heptane")
    p.add_argument("-o", "--output", default=os.path.join(HERE, "results"))
    a = p.parse_args()
    from pvscene import Scene

    os.makedirs(a.output, exist_ok=True)
    start = time.perf_counter()
    doc = {"size": [a.size, a.size], "scales": SCALES.tolist(), "methods": METHODS,
           "datasets": {}}
    renders = 0
    for name in a.datasets.split(","):
        ds = DATASETS[name]
        t0 = time.perf_counter()
        scene = Scene(ds, size=(a.size, a.size))
        res = scene.raf()
        r = ArrayRaf(res, ds.opacity)
        panels, _ = figure3(ds, scene, r)
        plot_panels(os.path.join(a.output, "figure3_%s.png" % name), ds.title, panels,
                    ds.modulation)
        curves = figure5a(ds, scene, r)
        plot_curves(os.path.join(a.output, "figure5a_%s.png" % name),
                    ds.title + ": error vs opacity factor (ground truth with per-bin colours)",
                    curves)
        doc["datasets"][name] = {
            "title": ds.title, "bins": ds.bins, "range": list(r.range), "view": ds.view,
            "opacity": [list(q) for q in ds.opacity], "colors": [list(q) for q in ds.colors],
            "recolor": ds.recolor, "modulation": [list(m) for m in ds.modulation],
            "figure3": {label: err for label, _, err in panels if err is not None},
            "figure5a": curves, "seconds": time.perf_counter() - t0}
        renders += scene.rendered
        print("figures: %s done in %.1f s" % (name, time.perf_counter() - t0), flush=True)
    ds = DATASETS["neghip_shell"]
    scene = Scene(ds, size=(a.size, a.size))
    r = ArrayRaf(scene.raf(), ds.opacity)
    doc["occluded"] = occluded(ds, scene, r, os.path.join(a.output, "occluded.png"))
    renders += scene.rendered
    doc["renders"] = renders
    doc["seconds"] = time.perf_counter() - start
    tmp = os.path.join(a.output, "results.json.partial")
    with open(tmp, "w") as fh:
        json.dump(doc, fh, indent=1)
    os.replace(tmp, os.path.join(a.output, "results.json"))
    print("figures: %d renders, %.1f s; wrote %s" % (renders, doc["seconds"], a.output),
          flush=True)


if __name__ == "__main__":
    main()
