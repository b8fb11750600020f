"""What the depth-layer benchmarks share (``layers.py``, ``layers_channels.py``,
``layers_worst.py``): the cases and targets of issue 14, the error figures, the two plots (error
against L, error against bytes per pixel) and the atomic writing of the result files."""

import os

import numpy as np

BINS = 16
#: Issue 14, target of item 2: the worst case of the best method at L = 4 (8-bit units).
TARGET_MEAN, TARGET_MAX = 0.1, 16


def cases(bins):
    """name -> per-bin opacity factors (N,)."""
    k = np.arange(bins)
    mid = (k >= bins // 2 - 2) & (k < bins // 2 + 2)
    return {"all x0.5": np.full(bins, 0.5), "all x2": np.full(bins, 2.0),
            "high x0.2": np.where(k >= bins // 2, 0.2, 1.0),
            "low x3": np.where(k < bins // 2, 3.0, 1.0),
            "middle 4 removed": np.where(mid, 0.0, 1.0)}


def rgb8(c):
    """Colours in [0, 1] as 8-bit levels (float64), rounded as raf.to_uint8 rounds them."""
    return np.floor(np.clip(np.asarray(c, np.float64), 0.0, 1.0) * 255.0 + 0.5)


def error(img, gt):
    """Mean (over pixels and channels) and max 8-bit difference of two images in [0, 1]."""
    e = np.abs(rgb8(img) - rgb8(gt))
    return {"mean": float(e.mean()), "max": int(e.max())}


def worst(errors):
    """Worst mean and worst max over a list of error dicts."""
    errors = list(errors)
    return {"mean": max(e["mean"] for e in errors), "max": max(e["max"] for e in errors)}


def target_met(w):
    """The target stated: ``"met"`` or ``"not met"`` for a worst case ``w``."""
    return "met" if w["mean"] <= TARGET_MEAN and w["max"] <= TARGET_MAX else "not met"


def write_results(directory, files):
    """Write ``{file name: text}`` into ``directory`` atomically (temporary name, rename)."""
    os.makedirs(directory, exist_ok=True)
    for fname, text in files.items():
        tmp = os.path.join(directory, fname + ".partial")
        with open(tmp, "w") as fh:
            fh.write(text)
        os.replace(tmp, os.path.join(directory, fname))


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _plain_minor_ticks(ax):
    """No labels on the minor ticks of log axes (they overlap at these sizes)."""
    from matplotlib.ticker import NullFormatter
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())


def _error_axis(ax, key, xlabel, row, name):
    """A log-log error axis of the mean (row 0) or max (row 1) figure: the issue's target
    dashed, labels, grid, and the dataset's name over the top row."""
    ax.axhline(TARGET_MEAN if key == "mean" else TARGET_MAX, color="gray", ls="--", lw=0.8)
    ax.set_yscale("log")
    _plain_minor_ticks(ax)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel("worst-case %s error (0..255)" % key, fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)
    if row == 0:
        ax.set_title(name, fontsize=8)


def _save(fig, axes, title, path):
    axes[0][0].legend(fontsize=6)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    _pyplot().close(fig)


def plot_vs_layers(path, series, title):
    """Worst-case mean and max error against L, one column per dataset.

    ``series`` is ``{dataset: {label: {L: worst}}}`` (worst a dict with mean and max); the
    issue's targets are drawn dashed."""
    plt = _pyplot()
    names = list(series)
    fig, axes = plt.subplots(2, len(names), figsize=(3.0 * len(names), 5.2), dpi=110,
                             squeeze=False)
    cmap = plt.get_cmap("tab10")
    labels = list(dict.fromkeys(lab for d in series.values() for lab in d))
    for j, name in enumerate(names):
        for row, key in enumerate(("mean", "max")):
            ax = axes[row][j]
            Ls = sorted({L for by in series[name].values() for L in by})
            for i, label in enumerate(labels):
                by = series[name].get(label, {})
                xs = sorted(by)
                if xs:
                    ax.plot(xs, [max(by[L][key], 1e-3) for L in xs], color=cmap(i),
                            marker="os^Dv<>p*h"[i % 10], ms=3, lw=1, label=label)
            ax.set_xscale("log", base=2)
            ax.set_xticks(Ls)
            ax.set_xticklabels([str(L) for L in Ls])
            _error_axis(ax, key, "depth layers L", row, name)
    _save(fig, axes, title, path)


def plot_vs_bytes(path, series, title):
    """Worst-case mean and max error against bytes per pixel, one column per dataset.

    ``series`` is ``{dataset: {encoding: [row, ...]}}``, each row a dict with ``L``,
    ``bytes_per_pixel`` and ``worst``; each point is labelled with its L."""
    plt = _pyplot()
    names = list(series)
    fig, axes = plt.subplots(2, len(names), figsize=(3.0 * len(names), 5.2), dpi=110,
                             squeeze=False)
    cmap = plt.get_cmap("tab10")
    for j, name in enumerate(names):
        for row, key in enumerate(("mean", "max")):
            ax = axes[row][j]
            for i, (enc, rows) in enumerate(series[name].items()):
                xs = [r["bytes_per_pixel"] for r in rows]
                ys = [max(r["worst"][key], 1e-3) for r in rows]
                ax.plot(xs, ys, color=cmap(i), marker="o", ms=3, lw=1, label=enc)
                for x, y, r in zip(xs, ys, rows):
                    ax.annotate(str(r["L"]), (x, y), fontsize=5, xytext=(2, 2),
                                textcoords="offset points")
            ax.set_xscale("log")
            _error_axis(ax, key, "bytes per pixel (entry + layers)", row, name)
    _save(fig, axes, title, path)
