"""Turns the JSON of run_all.py into report.md and its plots (matplotlib, Agg).

    /usr/bin/python3 Benchmarks/peers/report.py Benchmarks/peers/results
"""
import json
import math
import os
import statistics
import sys


def load(d, name):
    p = os.path.join(d, name + ".json")
    if not os.path.exists(p):
        return None
    with open(p) as fh:
        return json.load(fh)


def fmt(x, digits=3):
    if x is None:
        return "-"
    if x == 0:
        return "0"
    if abs(x) >= 100:
        return "%.0f" % x
    return "%.*g" % (digits, x)


def mb(x):
    return "%.1f" % (x / 1e6)


def plt_or_none():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        return None


BASELINE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", "before-issue13")


def render_ratios(render):
    """Per row of the render table: (row, RAF16 / fixed point, RAF64 / fixed point, DVR / fixed
    point, RAF16 total_s / fixed point), times as the table has them (sampling_s)."""
    out = []
    if not render:
        return out
    for th in sorted(render["by_threads"], key=int):
        for r in render["by_threads"][th]["runs"]:
            fp = r.get("vtk_fixedpoint", {}).get("render_s")
            if not fp:
                continue
            q = lambda k, f="sampling_s": (r[k][f] / fp) if k in r else None  # noqa: E731
            out.append((r, q("raf16"), q("raf64"), q("dvr"), q("raf16", "total_s")))
    out.sort(key=lambda x: (x[0]["volume"], x[0]["image"], x[0]["threads"]))
    return out


def compositing_wins(comp):
    """(cases where 2-3 swap beats IceT's best strategy, cases)."""
    if not comp:
        return 0, 0
    wins = 0
    for r in comp["runs"]:
        pr = {x["strategy"]: x for x in r["project"]}
        best = min(x["seconds"] for x in r["icet"])
        wins += pr["2-3 swap"]["seconds"] < best
    return wins, len(comp["runs"])


# Cores of the machine the run was made on (run.json; main() sets it): with P ranks on fewer
# cores, every rank gets about cores / P of one, which the second, scaled bound allows for.
CORES = 2


def oversubscription(procs):
    """How many ranks share a core: P / cores when P exceeds the cores, else 1."""
    return max(1.0, procs / float(CORES))


def bandwidth_at(points, nbytes):
    """Bandwidth at a message size from measured (bytes, bytes_per_s) points, log-linear between
    them, the nearest point outside them."""
    pts = sorted((x["bytes"], x["bytes_per_s"]) for x in points)
    if nbytes <= pts[0][0]:
        return pts[0][1]
    for (b0, v0), (b1, v1) in zip(pts, pts[1:]):
        if nbytes <= b1:
            f = (math.log(nbytes) - math.log(b0)) / (math.log(b1) - math.log(b0))
            return v0 + f * (v1 - v0)
    return pts[-1][1]


def exchange_points(limits, procs):
    """The points of `rafLimits exchange` at P = procs (all ranks sending and receiving at
    once), or None where the limits part did not measure them."""
    ex = (limits or {}).get("exchange") or {}
    doc = ex.get(str(procs))
    return doc["points"] if doc else None


def transfer_bound_ratios(comp, limits, mode, scaled=False, exchange=False):
    """2-3 swap time over the transfer bound of the limits table, `mode` rows at the largest
    image size: the bytes the busiest rank sends at the ping-pong bandwidth of its mean transfer
    size (issue 13's bound). `scaled`: that bound times P / cores for P above the cores (ranks
    time-sliced). `exchange`: the same bytes moved by all P ranks at once, as timed in the same
    MPI job (`exchange_s` of rafIcetBench), or else at the bandwidth one rank got in `rafLimits
    exchange` (rows with neither are left out). Both are columns beside the target, not its
    definition."""
    if not comp or not limits:
        return []
    size = max(r["image"] for r in comp["runs"])
    out = []
    for r in comp["runs"]:
        if r["mode"] != mode or r["image"] != size:
            continue
        x = [p for p in r["project"] if p["strategy"] == "2-3 swap"][0]
        if x["bytes_sent_max_rank"] <= 0:
            continue
        if exchange and x.get("exchange_s"):
            out.append((r, x["seconds"] / x["exchange_s"]))
            continue
        msgs = max(1.0, x.get("messages", r["processes"]) / r["processes"])
        pts = exchange_points(limits, r["processes"]) if exchange else limits["pingpong"]["points"]
        if not pts:
            continue
        b = x["bytes_sent_max_rank"] / bandwidth_at(pts, x["bytes_sent_max_rank"] / msgs)
        if scaled:
            b *= oversubscription(r["processes"])
        out.append((r, x["seconds"] / b))
    return out


PREVIOUS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results-reduced-quiet")


def target_rows(render, comp, limits):
    """Issue 13's targets of one run: [(label, value text, met or None)], in a fixed order, a
    value of None where the run has no data for the row."""
    def rng(v):
        v = [x for x in v if x is not None]
        return ("%.2fx to %.2fx (median %.2fx, %d rows)" % (min(v), max(v), statistics.median(v), len(v))) if v else None
    rows = []
    now = render_ratios(render)
    for i, (name, limit) in enumerate((("RAF 16 bins / VTK fixed point <= 0.8 in every row", 0.8),
                                       ("RAF 64 bins / VTK fixed point <= 1.0 in every row", 1.0))):
        v = [x[1 + i] for x in now]
        met = bool(v) and all(x is not None and x <= limit for x in v)
        bad = len([x for x in v if x is None or x > limit])
        text = rng(v)
        rows.append((name, (text + ((", %d rows above" % bad) if bad else "")) if text else None,
                     met if v else None))
    rows.append(("(RAF 16 bins, whole RequestData `total_s` / fixed point)", rng([x[4] for x in now]), None))
    rows.append(("(DVR / fixed point)", rng([x[3] for x in now]), None))
    sn = {r["threads"]: r for r in limits["sampling"]["runs"]} if limits else {}
    rb = [r["raf_samples_per_s"] / r["trilinear_samples_per_s"] for r in sn.values()]
    ns = [r["raf_no_skip_samples_per_s"] / r["trilinear_samples_per_s"] for r in sn.values()
          if "raf_no_skip_samples_per_s" in r]
    rows.append(("marcher / bare trilinear sampling >= 0.8 (limits table; samples counted "
                 "include the skipped ones)", ", ".join("%.2f" % x for x in rb) or None,
                 all(x >= 0.8 for x in rb) if rb else None))
    rows.append(("(the same with an opacity nowhere 0: nothing to skip)",
                 ", ".join("%.2f" % x for x in ns) or None, None))
    sc = (sn[1]["raf_s"] / sn[2]["raf_s"]) if (1 in sn and 2 in sn) else None
    rows.append(("thread scaling of the marcher on 2 threads >= 1.8x (limits)",
                 ("%.2fx" % sc) if sc else None, (sc >= 1.8) if sc else None))
    scal = []
    if render:
        by = {}
        for th in render["by_threads"].values():
            for r in th["runs"]:
                by.setdefault((r["volume"], r["image"]), {})[r["threads"]] = r["raf16"]["sampling_s"]
        scal = [v[1] / v[2] for v in by.values() if 1 in v and 2 in v]
    rows.append(("(thread scaling of the filter, RAF 16, render rows)", rng(scal), None))
    w, n = compositing_wins(comp)
    need = int(math.ceil(0.9 * n)) if n else 0
    rows.append(("2-3 swap faster than IceT's best strategy in >= 36 of 40 cases",
                 ("%d of %d" % (w, n) + ("" if n == 40 else " (P = %s)" % ", ".join(
                     str(p) for p in sorted({r["processes"] for r in comp["runs"]})))) if n else None,
                 (w >= need) if n else None))
    tb = transfer_bound_ratios(comp, limits, "dense")
    rows.append(("dense compositing (2-3 swap) within 3x of the transfer bound",
                 rng([x[1] for x in tb]), all(x[1] <= 3 for x in tb) if tb else None))
    two = [x[1] for x in tb if x[0]["processes"] <= CORES]
    rows.append(("(the same, P <= %d cores only: no time slicing)" % CORES, rng(two), None))
    ts = transfer_bound_ratios(comp, limits, "dense", scaled=True)
    rows.append(("(the same over the bound scaled by P / %d cores for P > %d: ranks time-sliced)"
                 % (CORES, CORES), rng([x[1] for x in ts]), None))
    te = transfer_bound_ratios(comp, limits, "dense", exchange=True)
    rows.append(("(the same over the time of P ranks all moving the busiest rank's bytes at "
                 "once, timed in the same job: within 3x?)",
                 (rng([x[1] for x in te]) + (", all within 3x" if all(x[1] <= 3 for x in te)
                                              else ", not all within 3x")) if te else None, None))
    return rows


def section_targets(d, render, comp, limits, lines):
    """Issue 13's targets, each met or not, with this run's numbers beside the previous reduced
    run on a quiet machine (results-reduced-quiet, when it is not this run) and the run before
    the issue-13 changes (results/before-issue13, the committed figures of 2026-12-13)."""
    names = ("render", "compositing", "limits")
    cols = [("this run", (render, comp, limits))]
    if os.path.isdir(PREVIOUS) and os.path.abspath(d) != os.path.abspath(PREVIOUS):
        prev = load(PREVIOUS, "run") or {}
        cols.append(("previous (`results-reduced-quiet/`, %s)" % prev.get("started_utc", "?")[:16],
                     tuple(load(PREVIOUS, n) for n in names)))
    cols.append(("before", tuple(load(BASELINE, n) for n in names)))
    table = [target_rows(*c[1]) for c in cols]
    lines += ["## Issue 13 targets", "",
              "Each target as a ratio measured in this run, beside earlier runs (`before` = the "
              "committed run of 2026-12-13, before the ray-marcher and compositor changes, kept in "
              "`results/before-issue13/`). `met` is this run's.", "",
              "| target | " + " | ".join(c[0] for c in cols) + " | met |",
              "|---|" + "---|" * len(cols) + "---|"]
    for i, (label, _, met) in enumerate(table[0]):
        lines.append("| %s | %s | %s |" % (label, " | ".join(t[i][1] or "-" for t in table),
                                          "-" if met is None else ("yes" if met else "**no**")))
    lines += [""]
    tb = transfer_bound_ratios(comp, limits, "dense")
    if tb:
        above = [x for x in tb if x[1] > 3]
        ts = {id(x[0]): x[1] for x in transfer_bound_ratios(comp, limits, "dense", scaled=True)}
        lines += ["Dense compositing against the transfer bound: %d of %d rows within 3x%s. The "
                  "bound is what the busiest rank sends at the ping-pong bandwidth of two ranks on "
                  "two idle cores; what a stage adds to it is the over operator on the received "
                  "rows (memory-bound: F and T read twice and written once) and, for P > %d, "
                  "time slicing: P ranks on %d cores each get about %d / P of a core, while the "
                  "bound does not change. Over the bound scaled by P / %d the rows lie at %s." % (
                      len(tb) - len(above), len(tb),
                      (" (above: %s)" % ", ".join("%d bins P = %d %.2fx" % (
                          x[0]["bins"], x[0]["processes"], x[1]) for x in above)) if above else "",
                      CORES, CORES, CORES, CORES,
                      ", ".join("%d bins P = %d %.2fx" % (x[0]["bins"], x[0]["processes"],
                                                          ts[id(x[0])]) for x in tb)), ""]
    lines += ["In situ (Gray-Scott, 8 ranks, 64^3, 256^2, 16 bins, 4 entries per 1000 steps, "
              "native path): measured by `Benchmarks/insitu/run.py`, see its results.", ""]


def section_render(d, render, lines, plt, slower):
    lines += ["## 1. RAF construction vs ParaView/VTK volume rendering", ""]
    if not render:
        lines += ["(not run)", ""]
        return
    t1 = render["by_threads"].get("1") or next(iter(render["by_threads"].values()))
    over = [r[k]["total_s"] / r[k]["sampling_s"] for th in render["by_threads"].values()
            for r in th["runs"] for k in ("raf16", "raf64", "dvr") if k in r and r[k]["sampling_s"]]
    total_note = ("%.2fx to %.2fx" % (min(over), max(over))) if over else "-"
    repeat = t1.get("repeat", 1)  # runs before 2026-12-15 timed one run after the warm-up
    timed = ("one `Render()`", "one run") if repeat == 1 else (
        "the best of %d `Render()` calls" % repeat, "the best of %d runs" % repeat)
    lines += [
        "Same volume (Marschner-Lobb, float32, on [-1, 1]^3), camera (the filter's default view, "
        "azimuth 30, elevation 25, read back from the filter and given to VTK), image size, sample "
        "distance (half a voxel spacing), opacity function and unit distance (%g), trilinear "
        "interpolation, no shading, black background. One pvbatch process per thread count, "
        "offscreen under xvfb-run; VTK times %s after a warm-up render of the same "
        "mapper, the project's filter %s after a warm-up run per bin count and image size "
        "(it caches nothing between runs). RAF and DVR times are "
        "the filter's ray-marching phase (`sampling_s`); its whole `RequestData` (`total_s`: "
        "also the global range, checks and output arrays) is %s of it (JSON has both). `smart default` is vtkSmartVolumeMapper's own "
        "choice here: the GPU ray caster on Mesa llvmpipe (software OpenGL; LP_NUM_THREADS set "
        "to the thread count). 512^3 is rendered at 512^2 only (at 1024^2 one RAF run alone "
        "would take minutes here)." % (t1["unit_distance"], *timed, total_note), ""]
    cc = t1.get("crosscheck")
    if cc:
        lines += ["Same view, checked: the project's DVR image against each VTK image at %d^3, "
                  "%d^2 (8-bit RGB), mean |difference| %s (max %s; the differences sit on the "
                  "volume's silhouette and come from VTK's different sample placement and 8-bit "
                  "/ fixed-point colour). Images: `view_raf_dvr.png`, `view_vtk_*.png`." % (
                      cc["volume"], cc["image"],
                      ", ".join("%s %.2f" % (k.replace("vtk_", ""), v)
                                for k, v in cc["mean_abs_diff_8bit"].items()),
                      ", ".join("%d" % v for v in cc["max_abs_diff_8bit"].values())), ""]
    lines += ["| volume | image | threads | RAF 16 s | RAF 64 s | DVR s | VTK fixed point s | "
              "VTK smart ray cast s | VTK smart default s | RAF16 / fixed point | "
              "RAF64 / fixed point | DVR / fixed point | RAF16 / smart default |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for th in sorted(render["by_threads"], key=int):
        for r in render["by_threads"][th]["runs"]:
            rows.append(r)
    rows.sort(key=lambda r: (r["volume"], r["image"], r["threads"]))
    ratios = []
    for r in rows:
        fp = r.get("vtk_fixedpoint", {}).get("render_s")
        sd = r.get("vtk_smart_default", {}).get("render_s")
        sr = r.get("vtk_smart_raycast", {}).get("render_s")
        a16 = r.get("raf16", {}).get("sampling_s")
        a64 = r.get("raf64", {}).get("sampling_s")
        dv = r.get("dvr", {}).get("sampling_s")
        q = lambda x, y: (x / y) if (x and y) else None  # noqa: E731
        ratios.append((r, q(a16, fp), q(a64, fp), q(dv, fp), q(a16, sd)))
        lines.append("| %d^3 | %d^2 | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["volume"], r["image"], r["threads"], fmt(a16), fmt(a64), fmt(dv), fmt(fp), fmt(sr),
            fmt(sd), fmt(q(a16, fp)), fmt(q(a64, fp)), fmt(q(dv, fp)), fmt(q(a16, sd))))
    r16 = [x[1] for x in ratios if x[1]]
    r64 = [x[2] for x in ratios if x[2]]
    rsd = [x[4] for x in ratios if x[4]]
    rdv = [x[3] for x in ratios if x[3]]
    r16t = [x[0]["raf16"]["total_s"] / x[0]["vtk_fixedpoint"]["render_s"] for x in ratios
            if "raf16" in x[0] and x[0].get("vtk_fixedpoint", {}).get("render_s")]
    if r16:
        lines += ["", "RAF (16 bins) / VTK fixed point: %.2fx to %.2fx (median %.2fx); 64 bins: "
                  "%.2fx to %.2fx; with the filter's whole RequestData (`total_s`), RAF16 / fixed "
                  "point %.2fx to %.2fx; RAF16 / smart default (llvmpipe): %.2fx to %.2fx. The paper "
                  "(Cray XT5) found RAF construction plus compositing 1.9x to 3.3x the time of "
                  "volume rendering plus image compositing." % (
                      min(r16), max(r16), statistics.median(r16), min(r64), max(r64),
                      min(r16t), max(r16t), min(rsd) if rsd else 0, max(rsd) if rsd else 0), ""]
        above = [x for x in ratios if x[1] and x[1] > 1.0]
        if above:
            slower.append("**RAF construction (16 bins) is slower than VTK's fixed-point ray caster "
                          "in %d of %d rows** (worst %.2fx; median over all rows %.2fx). The "
                          "marcher classifies from tables, skips macro-cells of zero opacity and "
                          "takes each ray's samples as one index range (docs/conventions.md item "
                          "17), but it still visits every sample of every ray: a RAF needs them all "
                          "(Tau, and opacity modulation, which makes hidden samples visible), so "
                          "there is no early ray termination, while "
                          "vtkFixedPointVolumeRayCastMapper stops a ray once it is nearly opaque "
                          "and works in 15-bit fixed point. Changes to the sample loop measured "
                          "against it (A/B in one process, thread CPU time, 256^3, 256^2, 1 "
                          "thread, best of 12, 2026-12-15 on the loaded machine): runs of samples "
                          "of one bin summed in registers 1.17x its time (1.07x with D and Tau), "
                          "the optional channels as template parameters 1.08x, no prefetch 1.08x "
                          "(512^2), the DVR sample forced inline 1.00x: none is faster. What was "
                          "kept (A/B in one process, thread CPU time, best of 5-7, 512^2, 1 "
                          "thread, results bit for bit unchanged): samples located, interpolated, "
                          "classified and composited in batches, each stage a loop over the "
                          "batch, 0.73x (128^3) and 0.75x (256^3) for RAF and DVR, then batches "
                          "of 64 instead of 32 0.97x. Measured and rejected on top of it: the "
                          "x-pairs of corners interpolated as SSE2 pairs of doubles 1.04x-1.06x, "
                          "the batch's prefetches issued a whole batch ahead (two batches in "
                          "flight) 1.00x, no prefetch 1.00x (128^3) but 1.13x (256^3), batches "
                          "of 16 1.05x, larger row chunks per call (16 or 64 rows instead of 2) "
                          "1.00x. Early ray termination saves nothing here: the threshold that "
                          "keeps the light lost under opacity modulation below 1/255 for factors "
                          "down to 0.2 is T < 9e-13 (the modulated T behind the cut is at most "
                          "T^0.2), and no ray of the benchmark volumes gets that dark (0 samples "
                          "saved at 128^3 and 256^3; VTK's caster stops once its 15-bit remaining "
                          "opacity is below 255/32767, T < 0.0078, which would skip 25%% of our "
                          "owned samples). Float interpolation was not adopted: "
                          "a value rounded to "
                          "float can fall into the neighbouring bin at a bin edge, a whole "
                          "sample's weight in the wrong bin." % (
                              len(above), len(ratios), max(x[1] for x in above),
                              statistics.median(r16)))
    if plt:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        for i, th in enumerate(sorted(render["by_threads"], key=int)):
            sub = [x for x in ratios if x[0]["threads"] == int(th)]
            labels = ["%d^3\n%d^2" % (x[0]["volume"], x[0]["image"]) for x in sub]
            xs = range(len(sub))
            w = 0.27
            ax[i].bar([x - w for x in xs], [x[1] or 0 for x in sub], w, label="RAF 16 / VTK fixed point")
            ax[i].bar(list(xs), [x[2] or 0 for x in sub], w, label="RAF 64 / VTK fixed point")
            ax[i].bar([x + w for x in xs], [x[4] or 0 for x in sub], w, label="RAF 16 / VTK smart default")
            ax[i].axhline(1.0, color="k", lw=0.8)
            ax[i].axhspan(1.9, 3.3, color="orange", alpha=0.2, label="paper: 1.9x-3.3x", zorder=0)
            ax[i].set_xticks(list(xs))
            ax[i].set_xticklabels(labels, fontsize=8)
            ax[i].set_title("%s thread(s)" % th)
            ax[i].set_ylabel("time ratio (project / VTK)")
        ax[0].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(d, "render_ratios.png"), dpi=110)
        plt.close(fig)
        lines += ["![RAF / VTK time ratios](render_ratios.png)", ""]


def section_compositing(d, comp, limits, lines, plt, slower):
    lines += ["## 2. Compositing: the project's schedules vs IceT", ""]
    if not comp:
        lines += ["(not run)", ""]
        return
    runs = comp["runs"]
    lines += [
        "Each rank computes the IAF of its block (raf::Renderer, one thread), then the same "
        "IAFs are composited by the project's raf::MpiCompositor (2-3 swap, direct send, gather) "
        "and by IceT 2.1 (ParaView's, `ParaView::vtkIceTCore` + `vtkIceTMPI`): ceil(N/3) RGBA float "
        "images (R, G, B = three bins, A = 1 - T, the alpha shared), BLEND mode, ordered "
        "compositing in the project's visibility order, ICET_COLLECT_IMAGES off (each rank keeps "
        "a part, as the project leaves it), the block's footprint as IceT's valid-pixel viewport, "
        "single-image strategies radix-k (IceT's default) and binary swap. `dense`: P slabs "
        "across the view, every rank covers the whole image; `sparse`: a 3D block grid seen "
        "from far away (zoom 0.4): each block covers a few per cent of the image. Times: slowest "
        "rank, best of 3 (P <= 4) or 2 (P = 6, 8) runs, each after a barrier. `IceT+pack` adds packing the RGBA images from the IAF "
        "and copying the composited pixels out of IceT's buffer (which the next call reuses). "
        "P > 2 oversubscribes the 2 cores, so all of these include time slicing. The project's "
        "compositor: 2-3 swap hands out each group's new row spans in the order of the rows its "
        "members hold (for a power of two binary swap's 1/2 + 1/4 + ... of the image per rank, "
        "every stage in place); each transfer travels in chunks of about 2 MiB of rows, each "
        "composited as soon as it arrives (MPI_Waitany over a ring of chunk buffers per peer) "
        "while the next ones are on their way and while it is still in cache; whole rows go "
        "straight from the image, partial ones run-length encoded; a rank's last stage writes "
        "into fresh storage chunk by chunk when its rows do not start its storage (no final "
        "move of the result).", ""]
    bad = [(r, x) for r in runs for x in r["icet"]
           if max(x["max_abs_diff_F_vs_2-3_swap"], x["max_abs_diff_T_vs_2-3_swap"]) > 1e-5]
    maxdiff = max([max(x["max_abs_diff_F_vs_2-3_swap"], x["max_abs_diff_T_vs_2-3_swap"])
                   for r in runs for x in r["icet"]] + [0])
    maxproj = max([x["max_abs_diff_vs_2-3_swap"] for r in runs for x in r["project"]] + [0])
    lines += ["**Check:** IceT's composited F and T (collected on rank 0) equal the project's 2-3 "
              "swap result in every case: max |difference| %.2g over all %d cases (float "
              "rounding; %d cases above 1e-5). Direct send and gather against 2-3 swap: max %.2g."
              % (maxdiff, len(runs), len(bad), maxproj), ""]
    bw = limits["pingpong"]["bandwidth_bytes_per_s"] if limits else None
    lines += ["| mode | image | bins | P | 2-3 swap s | direct send s | gather s | IceT radix-k s "
              "| IceT bswap s | IceT+pack (best) s | 2-3 swap / best IceT | 2-3 swap / best "
              "IceT+pack | MB sent max rank: 2-3 swap / IceT | footprint % |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    ratios = []
    for r in sorted(runs, key=lambda r: (r["mode"], r["image"], r["bins"], r["processes"])):
        pr = {x["strategy"]: x for x in r["project"]}
        ic = {x["strategy"]: x for x in r["icet"]}
        best_ic = min(ic.values(), key=lambda x: x["seconds"])
        best_pack = min(x["seconds_with_packing"] for x in ic.values())
        ratio = pr["2-3 swap"]["seconds"] / best_ic["seconds"]
        ratios.append((r, ratio, pr, best_ic, pr["2-3 swap"]["seconds"] / best_pack))
        lines.append("| %s | %d^2 | %d | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %.1f |" % (
            r["mode"], r["image"], r["bins"], r["processes"], fmt(pr["2-3 swap"]["seconds"]),
            fmt(pr["direct send"]["seconds"]), fmt(pr["gather"]["seconds"]),
            fmt(ic.get("IceT radixk", {}).get("seconds")), fmt(ic.get("IceT bswap", {}).get("seconds")),
            fmt(best_pack), fmt(ratio), fmt(ratios[-1][4]), mb(pr["2-3 swap"]["bytes_sent_max_rank"]),
            mb(best_ic["bytes_sent_max_rank"]), 100 * r["mean_footprint_fraction"]))
    slow = [x for x in ratios if x[1] > 1.0]
    lines += [""]
    if ratios:
        med = statistics.median([x[1] for x in ratios])
        lines += ["2-3 swap / best IceT strategy: median %.2fx, %.2fx to %.2fx; 2-3 swap is slower "
                  "than IceT in %d of %d cases." % (
                      med, min(x[1] for x in ratios), max(x[1] for x in ratios), len(slow),
                      len(ratios)),
                  "Counting the packing of IceT's RGBA images (which using IceT for a RAF requires), "
                  "2-3 swap / IceT+pack: median %.2fx, %.2fx to %.2fx; slower in %d of %d cases." % (
                      statistics.median([x[4] for x in ratios]), min(x[4] for x in ratios),
                      max(x[4] for x in ratios), len([x for x in ratios if x[4] > 1.0]),
                      len(ratios)), ""]
        for mode in ("dense", "sparse"):
            sub = [x[1] for x in ratios if x[0]["mode"] == mode]
            if sub:
                lines += ["- %s: median %.2fx (%.2fx to %.2fx)" % (mode, statistics.median(sub),
                                                                 min(sub), max(sub))]
        lines += [""]
        if slow:
            sp = [x[1] for x in slow if x[0]["mode"] == "sparse"]
            de = [x[1] for x in slow if x[0]["mode"] == "dense"]
            slower.append(
                "**Compositing: 2-3 swap is slower than IceT in %d of %d cases** (dense: %d, "
                "sparse: %d; worst %.1fx). Both sides now run-length encode the identity "
                "(inactive) pixels and composite pieces as they arrive; IceT's radix-k can in "
                "addition interlace images to spread sparse work over the ranks, and with P > 2 "
                "ranks on 2 cores every time includes time slicing. "
                "In IceT's favour the project sends N + 1 floats per pixel against IceT's "
                "4 ceil(N/3) (1.41x more bytes at 16 bins, 1.35x at 64) in one message per peer "
                "instead of ceil(N/3) separate composites. Counting the packing of the RGBA "
                "images that using IceT for a RAF requires, 2-3 swap is slower in only %d of %d "
                "cases. On this 2-core machine the project's own direct send beats its 2-3 swap in "
                "%d of %d cases (one stage instead of ceil(log2 P), few ranks); the model below "
                "shows why that reverses at scale." % (
                    len(slow), len(ratios), len(de), len(sp), max(x[1] for x in slow),
                    len([x for x in ratios if x[4] > 1.0]), len(ratios),
                    len([x for x in ratios if x[2]["direct send"]["seconds"]
                         < x[2]["2-3 swap"]["seconds"]]), len(ratios)))
    if plt:
        fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
        size = max(r["image"] for r in runs)
        for i, mode in enumerate(("dense", "sparse")):
            for j, bins in enumerate(sorted(set(r["bins"] for r in runs))[:2]):
                ax = axes[i][j]
                sub = sorted([r for r in runs if r["mode"] == mode and r["bins"] == bins
                              and r["image"] == size], key=lambda r: r["processes"])
                if not sub:
                    continue
                ps = [r["processes"] for r in sub]
                for name in ("2-3 swap", "direct send", "gather"):
                    ax.plot(ps, [[x for x in r["project"] if x["strategy"] == name][0]["seconds"]
                                 for r in sub], "o-", label=name)
                for name in ("IceT radixk", "IceT bswap"):
                    ys = [[x for x in r["icet"] if x["strategy"] == name] for r in sub]
                    if all(ys):
                        ax.plot(ps, [y[0]["seconds"] for y in ys], "s--", label=name)
                ax.set_title("%s, %d^2, %d bins" % (mode, size, bins))
                ax.set_xlabel("P (2 cores: P > 2 oversubscribed)")
                ax.set_ylabel("seconds")
                ax.set_yscale("log")
                ax.grid(alpha=0.3)
        axes[0][0].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(d, "compositing.png"), dpi=110)
        plt.close(fig)
        lines += ["![compositing time vs P](compositing.png)", ""]


def section_limits(d, limits, comp, lines):
    lines += ["## 3. Limits of this machine", ""]
    if not limits:
        lines += ["(not run)", ""]
        return
    pp = limits["pingpong"]
    lines += ["**MPI point to point** (ping-pong between 2 ranks, shared memory, half round trip, "
              "best of 3): latency %.2f us (8 B), peak bandwidth %.2f GB/s." % (
                  pp["latency_s"] * 1e6, pp["bandwidth_bytes_per_s"] / 1e9), "",
              "| bytes | one way us | GB/s |", "|---|---|---|"]
    for x in pp["points"]:
        lines.append("| %d | %.2f | %.2f |" % (x["bytes"], x["one_way_s"] * 1e6,
                                              x["bytes_per_s"] / 1e9))
    st = limits["stream"]
    lines += ["", "**Memory** (stream-like, 256 MiB float arrays, bytes read + written): " +
              "; ".join("%d thread(s): copy %.1f GB/s, triad %.1f GB/s" % (
                  r["threads"], r["copy_bytes_per_s"] / 1e9, r["triad_bytes_per_s"] / 1e9)
                  for r in st["runs"]) + ".", ""]
    ov = limits["over"]
    lines += ["**The over operator** (raf::compositeOver, 1024^2, in cache-unfriendly full images): " +
              "; ".join("%d bins: %.2g pixels/s = %.2g floats/s (%.1f GB/s of F and T read twice "
                        "and written once)" % (r["bins"], r["pixels_per_s"], r["floats_per_s"],
                                                r["floats_per_s"] * 12 / 1e9)
                        for r in ov["runs"]) + ".", ""]
    cached = [r for r in ov["runs"] if r.get("in_cache_pixels_per_s")]
    if cached:
        lines += ["The same operator on one compositor chunk in cache (%s): %s. Out of cache it "
                  "runs at about the stream bandwidth above, so it waits for memory, not for "
                  "arithmetic (the loops over bins are vectorised by the compiler); in cache it "
                  "is several times faster, which is why the compositor receives and composites "
                  "in chunks of about 2 MiB rather than whole row spans." % (
                      ", ".join("%d pixels at %d bins" % (r["chunk_pixels"], r["bins"]) for r in cached),
                      "; ".join("%d bins: %.2g pixels/s (%.1f GB/s)" % (
                          r["bins"], r["in_cache_pixels_per_s"],
                          r["in_cache_pixels_per_s"] * (r["bins"] + 1) * 12 / 1e9) for r in cached)),
                  ""]
    ex = limits.get("exchange") or {}
    if ex:
        sizes = sorted({x["bytes"] for d in ex.values() for x in d["points"]})
        lines += ["**All ranks exchanging at once** (`mpiexec -np P rafLimits exchange`: every rank "
                  "sends to the next and receives from the one before at the same time, time of "
                  "the slowest rank, best of 3; GB/s that one rank moves). The ranks share the "
                  "memory bandwidth and, for P > %d, the %d cores, which the ping-pong (one message "
                  "in flight, two ranks on two idle cores) does not:" % (CORES, CORES), "",
                  "| P | " + " | ".join("%g MiB" % (b / 2.0 ** 20) for b in sizes) + " |",
                  "|---|" + "---|" * len(sizes)]
        for p in sorted(ex, key=int):
            at = {x["bytes"]: x["bytes_per_s"] for x in ex[p]["points"]}
            lines.append("| %s | %s |" % (p, " | ".join(("%.2f" % (at[b] / 1e9)) if b in at else "-"
                                                         for b in sizes)))
        lines += [""]
    if comp:
        def bound(x, procs, points=None):
            if x["bytes_sent_max_rank"] <= 0:
                return 0
            msgs = max(1.0, x.get("messages", procs) / procs)
            return x["bytes_sent_max_rank"] / bandwidth_at(points or pp["points"],
                                                           x["bytes_sent_max_rank"] / msgs)
        lines += ["**Compositing time over the transfer bound** (the bytes the busiest rank sends, "
                  "at the ping-pong bandwidth measured for its mean message size; 1 = the "
                  "schedule runs at wire speed; above 1 the rest is packing, compositing, waiting "
                  "and, for P > 2, time slicing on 2 cores). The last column divides 2-3 swap's "
                  "time by the same bound times P / %d for P > %d instead: P ranks on %d cores "
                  "each get about %d / P of a core, and the ping-pong that measured the bandwidth "
                  "ran two ranks on two idle cores. The column after it divides by the time all "
                  "P ranks take to move the busiest rank's bytes at once (each sends them, in "
                  "messages of its mean transfer size, to the next rank and receives as many: "
                  "bare MPI, no compositing), timed in the same MPI job as 2-3 swap (rafIcetBench "
                  "`exchange_s`; the exchange table above where a run lacks it): the bound of "
                  "moving the bytes with P ranks sharing the memory and the cores. The target "
                  "is the first column:" % (
                      CORES, CORES, CORES, CORES), "",
                  "| mode | image | bins | P | 2-3 swap | direct send | gather | best IceT "
                  "| 2-3 swap, bound x P / %d | 2-3 swap, P-rank exchange bound |" % CORES,
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in sorted(comp["runs"], key=lambda r: (r["mode"], r["image"], r["bins"], r["processes"])):
            if r["image"] != max(x["image"] for x in comp["runs"]):
                continue
            cells = []
            for x in r["project"]:
                b = bound(x, r["processes"])
                cells.append(fmt(x["seconds"] / b) if b > 0 else "-")
            ic = min(r["icet"], key=lambda x: x["seconds"])
            b = bound(dict(ic, messages=r["processes"] * ic["calls"]), r["processes"])
            cells.append(fmt(ic["seconds"] / b) if b > 0 else "-")
            sw = [x for x in r["project"] if x["strategy"] == "2-3 swap"][0]
            b = bound(sw, r["processes"]) * oversubscription(r["processes"])
            cells.append(fmt(sw["seconds"] / b) if b > 0 else "-")
            xp = exchange_points(limits, r["processes"])
            b = sw.get("exchange_s") or (bound(sw, r["processes"], xp) if xp else 0)
            cells.append(fmt(sw["seconds"] / b) if b > 0 else "-")
            lines.append("| %s | %d^2 | %d | %d | %s |" % (r["mode"], r["image"], r["bins"],
                                                         r["processes"], " | ".join(cells)))
        lines += [""]
    sa = limits["sampling"]
    lines += ["**RAF construction against the memory traffic of trilinear sampling** (256^3 float32, "
              "512^2, default view, dt = half a spacing, 16 bins). A trilinear sample reads 8 "
              "corner values, 32 bytes if nothing were reused from cache (consecutive samples "
              "share cells, so the real traffic is lower):", "",
              "| threads | RAF samples/s | x 32 B = GB/s | stream copy GB/s | bare trilinear samples/s "
              "(same rays, raf::GridView) | RAF / bare | RAF no skip / bare |", "|---|---|---|---|---|---|---|"]
    copy = {r["threads"]: r["copy_bytes_per_s"] for r in st["runs"]}
    for r in sa["runs"]:
        ns = r.get("raf_no_skip_samples_per_s")
        lines.append("| %d | %.3g | %.2f | %.1f | %.3g | %.2f | %s |" % (
            r["threads"], r["raf_samples_per_s"], r["raf_samples_per_s"] * 32 / 1e9,
            copy.get(r["threads"], 0) / 1e9, r["trilinear_samples_per_s"],
            r["raf_samples_per_s"] / r["trilinear_samples_per_s"],
            ("%.2f" % (ns / r["trilinear_samples_per_s"])) if ns else "-"))
    lines += ["", "`RAF / bare` counts every owned sample, the ones skipped in empty macro-cells "
              "included (they are exact zeros); `no skip` is the same marcher with an opacity "
              "that is nowhere 0, so every sample is interpolated and classified. Rows are handed "
              "to the threads in chunks of 8 as they finish (as the filter's vtkSMPTools loop "
              "does), for the marcher and the bare loop alike.", ""]

def section_model(d, model, lines, plt, slower):
    lines += ["## 4. Scale by model: 240, 1,920 and 6,480 ranks", ""]
    if not model:
        lines += ["(not run)", ""]
        return
    paper = model["paper"]
    xt = model["xt5_figures"]
    lines += [
        "The project's own CompositeSchedule for each P (bookkeeping only, no data), blocks of "
        "%dx%dx%d voxels in the grid of blocks closest to a cube, the default view at %d^2, %d "
        "float bins + T. Bytes per rank two ways: **dense** (every rank's IAF covers the whole image: "
        "an upper bound) and **footprint** (each block is the identity outside its screen "
        "footprint and every message carries only the part of the sender's valid rectangle in "
        "the receiver's rows, as raf::MpiCompositor does; valid rectangles are united stage by "
        "stage). Each message has a 16-byte header. Per stage and rank: `latency x max(messages "
        "out, in) + max(bytes out, in) / bandwidth + floats composited / over-rate`; the slowest "
        "rank sets the stage, stages add; no network contention (so direct send and gather, "
        "which load single links, are flattered)." % (
            tuple(model["block"]) + (model["image"], model["bins"])), "",
        "Parameters: " + "; ".join("**%s**: latency %.2g us, bandwidth %.3g GB/s per rank, over "
                                   "%.3g floats/s" % (s["name"], s["latency_s"] * 1e6,
                                                      s["bandwidth_bytes_per_s"] / 1e9,
                                                      s["over_floats_per_s"])
                                   for s in model["scenarios"]) +
        ". XT5 figures: %s (%.0f us, %.1f GB/s per node, %d cores per node); the over-rate is "
        "this machine's." % (xt["source"], xt["latency_s"] * 1e6,
                             xt["node_bandwidth_bytes_per_s"] / 1e9, xt["cores_per_node"]), ""]
    names = [s["name"] for s in model["scenarios"]]
    lines += ["| P | blocks | footprint % | strategy | stages | messages | MB/rank max dense | "
              "MB/rank max footprint | " + " | ".join("%s: dense / footprint s" % n for n in names)
              + " | paper measured s |",
              "|---|---|---|---|---|---|---|---|" + "---|" * len(names) + "---|"]
    for i, c in enumerate(model["configurations"]):
        for s in c["strategies"]:
            pred = " | ".join("%s / %s" % (fmt(s["predicted"][n]["dense_s"]),
                                           fmt(s["predicted"][n]["footprint_s"])) for n in names)
            meas = paper["compositing_s"][i] if (s["strategy"] == "2-3 swap" and
                                                 i < len(paper["compositing_s"])) else None
            lines.append("| %d | %s | %.2f | %s | %d | %d | %s | %s | %s | %s |" % (
                c["processes"], "x".join(map(str, c["decomposition"])),
                100 * c["mean_footprint_fraction"], s["strategy"], s["stages"], s["messages"],
                mb(s["bytes_sent_max_rank_dense"]), mb(s["bytes_sent_max_rank_footprint"]), pred,
                fmt(meas)))
    swap = [[s for s in c["strategies"] if s["strategy"] == "2-3 swap"][0]
            for c in model["configurations"]]
    shared = names[-1]
    lines += ["", "The paper's measured 1.19 / 1.31 / 1.35 s lie far above the model with one "
              "rank per network interface (%s s dense) and are of the order of the model with 12 "
              "ranks sharing a node's interface (%s s dense, %s s footprint); the model has no "
              "contention, no imbalance and no system noise, so it is a lower bound, and with a "
              "measured time almost flat in P both the model and the paper say the same thing: "
              "2-3 swap's cost is set by the image (bytes per rank stay about constant, stages "
              "grow as log2 P), not by P." % (
                  "/".join(fmt(s["predicted"][names[1]]["dense_s"]) for s in swap),
                  "/".join(fmt(s["predicted"][shared]["dense_s"]) for s in swap),
                  "/".join(fmt(s["predicted"][shared]["footprint_s"]) for s in swap)), "",
              "At %d ranks, relative to 2-3 swap (dense / footprint): %s." % (
                  model["configurations"][-1]["processes"],
                  "; ".join("%s: direct send %s / %s, gather %s / %s" % (
                      n,
                      fmt(ds["predicted"][n]["dense_s"] / sw["predicted"][n]["dense_s"]),
                      fmt(ds["predicted"][n]["footprint_s"] / sw["predicted"][n]["footprint_s"]),
                      fmt(ga["predicted"][n]["dense_s"] / sw["predicted"][n]["dense_s"]),
                      fmt(ga["predicted"][n]["footprint_s"] / sw["predicted"][n]["footprint_s"]))
                      for n in names
                      for sw, ds, ga in [[
                          [s for s in model["configurations"][-1]["strategies"] if s["strategy"] == k][0]
                          for k in ("2-3 swap", "direct send", "gather")]])), "",
              "Why direct send and gather lose at scale: direct send has every rank that holds "
              "final rows receive one message from every other rank (P - 1 of them: the latency "
              "term grows linearly in P, and millions of messages cross the network at once, "
              "which the model does not even charge for); gather pushes every rank's image "
              "through the root's single link and has the root composite all P of them, so its "
              "time grows linearly in P (dense: the whole image P times). Where the model has direct send "
              "level with or ahead of 2-3 swap (sparse footprints, one rank per interface), it is "
              "because the model charges nothing for P x 1,024 simultaneous messages converging "
              "on the 1,024 ranks that hold rows, i.e. for network contention and incast, which "
              "is what makes direct send collapse on real networks; its latency term alone already "
              "grows linearly with P (compare 240 and 6,480 ranks).", ""]
    if plt:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        ps = [c["processes"] for c in model["configurations"]]
        for k, kind in enumerate(("dense_s", "footprint_s")):
            ax = axes[k]
            for s_name, style in (("2-3 swap", "o-"), ("direct send", "s--"), ("gather", "^:")):
                for n, color in zip(names, ("C0", "C1", "C2")):
                    ys = [[s for s in c["strategies"] if s["strategy"] == s_name][0]["predicted"][n][kind]
                          for c in model["configurations"]]
                    ax.plot(ps, ys, style, color=color, label="%s, %s" % (s_name, n))
            ax.plot(paper["processes"], paper["compositing_s"], "k*", ms=12, label="paper, measured")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("ranks")
            ax.set_ylabel("predicted compositing s")
            ax.set_title(kind.replace("_s", ""))
            ax.grid(alpha=0.3)
        axes[1].legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(os.path.join(d, "model.png"), dpi=110)
        plt.close(fig)
        lines += ["![model](model.png)", ""]


def section_recon(d, recon, lines):
    lines += ["## 5. Reconstruction speed (numpy)", ""]
    if not recon:
        lines += ["(not run)", ""]
        return
    methods = recon["methods"]
    lines += ["`raf.reconstruct` on an in-memory synthetic RAF (float32 F, T, D, Tau): recolour "
              "(viridis on white) and opacity modulation with each method of `raf.modulation` "
              "(%s), factors 0.5 to 2 across the bins. Frames per second (best of 3 after a "
              "warm-up; calls over 1 s timed once); numpy %s, one Python process." % (
                  ", ".join(methods), recon["numpy"]), "",
              "| image | bins | recolour fps | " + " | ".join("modulate %s fps" % m for m in methods)
              + " |", "|---|---|---|" + "---|" * len(methods)]
    for r in recon["runs"]:
        lines.append("| %d^2 | %d | %s | %s |" % (r["image"], r["bins"], fmt(r["recolor"]["fps"]),
                                                 " | ".join(fmt(r["modulate_" + m]["fps"])
                                                            for m in methods)))
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(d))))
    web = [w for w in ("Benchmarks/web/results.md", "Benchmarks/web/results")
           if os.path.exists(os.path.join(root, w))]
    lines += ["", ("Web viewer (WebGL2 in headless Chromium on SwiftShader, measured separately): "
                   "see `%s`; there recolour and modulation run as WebGL2 shaders (on SwiftShader, "
                   "a CPU implementation of GL, on this machine)." % web[0]) if web else
              "Web viewer: no results under Benchmarks/web when this report was written.", ""]


def section_memory(d, comp, lines):
    lines += ["## 6. Memory per rank", ""]
    if not comp:
        lines += ["(not run)", ""]
        return
    lines += ["Peak resident memory per rank (VmHWM, reset through /proc/self/clear_refs before "
              "each phase; the largest increase over the resident size at the reset, slowest rank) "
              "against the bytes of one full IAF image, W x H x (N + 1) floats. Construction: "
              "allocating the IAF (identity) and ray marching into it. Compositing: starting "
              "from the local IAF (already resident), the project's compositor allocates receive "
              "buffers (a ring of a few chunks of about 2 MiB per peer) and the first stage's new "
              "rows (later stages reuse the storage of earlier ones); IceT: "
              "the first call at a new image size grows IceT's own buffers (kept in its "
              "context), plus the W x H x 4 float buffer the RGBA images are packed into (the "
              "benchmark's own check image is allocated before the measurement).", "",
              "| mode | image | bins | P | image MB | construction | 2-3 swap | direct send | gather "
              "| IceT (first call) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(comp["runs"], key=lambda r: (r["mode"], r["image"], r["bins"], r["processes"])):
        if r["image"] != max(x["image"] for x in comp["runs"]):
            continue
        img = r["image_bytes"]
        cells = ["%.2fx" % (r["construction_peak_increase_bytes_max_rank"] / img)]
        cells += ["%.2fx" % (x["peak_increase_bytes_max_rank"] / img) for x in r["project"]]
        cells.append("%.2fx" % (max(x["peak_increase_bytes_max_rank"] for x in r["icet"]) / img))
        lines.append("| %s | %d^2 | %d | %d | %s | %s |" % (r["mode"], r["image"], r["bins"],
                                                           r["processes"], mb(img), " | ".join(cells)))
    lines += ["", "(Multiples of the image size, at the largest image of the run. The volume block "
              "itself is resident before and not counted. Resident growth counts touched pages "
              "only: the identity parts of a sparse IAF that are never written may stay unbacked "
              "zero pages, and blocks below glibc's dynamic mmap threshold (up to 32 MiB) can be "
              "recycled from memory the process freed earlier, so small buffers may not show; the "
              "full images here (71 MB at 16 bins, 272 MB at 64 bins) are always fresh mappings.)", ""]


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "results")
    run = load(d, "run") or {}
    global CORES
    CORES = int((run.get("machine") or {}).get("cpus") or CORES)
    limits = load(d, "limits")
    model = load(d, "model")
    comp = load(d, "compositing")
    render = load(d, "render")
    recon = load(d, "recon")
    plt = plt_or_none()
    m = run.get("machine", {})
    lines = ["# RAF against its peers and this machine's limits", "",
             "Generated by `%s` (issue 8). Machine: %s CPUs (%s), %.0f GB RAM, %s. %s." % (
                 run.get("command", "run_all.py"), m.get("cpus"), m.get("cpu_model", "?"),
                 m.get("memory_bytes", 0) / 1e9, m.get("platform", "?"), m.get("note", "")), "",
             "Run: started %s UTC, load average at the start %s (1, 5, 15 min); at the start of "
             "each part: %s; at the end %s; wall time %.0f s." % (
                 run.get("started_utc"), run.get("loadavg_at_start"),
                 ", ".join("%s %s" % (n, x["loadavg_at_start"]) for n, x in
                           (("limits", limits), ("compositing", comp), ("render", render),
                            ("recon", recon)) if x),
                 run.get("loadavg_at_end"), run.get("wall_s", 0))]
    for rr in run.get("partial_reruns", []):
        lines[-1] += (" Re-run of %s: %s to %s UTC, load average at its start %s%s." % (
            ", ".join(rr["parts"]), rr["started_utc"], rr.get("finished_utc", "?"),
            rr["loadavg_at_start"], (": " + rr["note"]) if rr.get("note") else ""))
    lines[-1] += (" Load averages count this benchmark's own processes too (a part that follows "
                  "an 8-rank MPI run starts with a high 1-minute average).")
    lines += [""]
    if plt is None:
        lines += ["(matplotlib is not available: no plots.)", ""]
    slower = []
    body = []
    section_targets(d, render, comp, limits, lines)
    section_render(d, render, body, plt, slower)
    section_compositing(d, comp, limits, body, plt, slower)
    section_limits(d, limits, comp, body)
    section_model(d, model, body, plt, slower)
    section_recon(d, recon, body)
    section_memory(d, comp, body)
    lines += ["## Where the project is slower than a peer, and why", ""]
    lines += ["- " + s for s in slower] or ["- nowhere in this run"]
    lines += [""] + body
    with open(os.path.join(d, "report.md.partial"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    os.replace(os.path.join(d, "report.md.partial"), os.path.join(d, "report.md"))


main()
