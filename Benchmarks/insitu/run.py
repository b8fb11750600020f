"""The paper's Table 1 for this machine: the cost of RAFs computed in situ, per time step, from
the example simulation (Adaptor/examples/gray_scott.c) on 1, 2, 4 and 8 MPI ranks.

    /usr/bin/python3 Benchmarks/insitu/run.py [--size 128] [--steps 40] [--every 10]
        [--image 256] [--bins 16] [--ranks 1 2 4 8] [--repeat 2] [--catalyst 2] [-o DIR]

Each run writes the raw field with MPI-IO every --every steps (the "I/O time" baseline) and a
RAF entry on the same steps (native path; --catalyst P also runs the Catalyst path on P ranks,
alternating with the native runs of the same rank count, so that the two paths see the same
load, and the table puts the rows side by side with the ratio of their rendered steps).
The adaptor measures its phases (boundary exchange, IAF construction, IAF compositing, gather,
writing; barriers between phases, "separate_phases") and the simulation hands it the times of
its step and of the raw write; the adaptor prints the table at the end of the run and stores it
in the store (insitu_report.json). This script collects those reports (the best of --repeat
runs per rank count, by RAF time: the machine is shared) into results/table1.json and
results/table1.md. With --catalyst it also measures, on those rank counts, what one Catalyst
call costs by itself (build/bin/catalyst_call_cost on empty_pipeline.py, a script that does
nothing, as ParaView ships it and with the logging change raf_pipeline.py makes): the fixed
part of a Catalyst rendered step that no pipeline script removes.
"""

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run_once(args, ranks, mode, work):
    work.mkdir(parents=True, exist_ok=True)
    store = work / "store.raf"
    raw = work / "raw"
    if raw.exists():
        shutil.rmtree(raw)
    raw.mkdir()
    threads = args.threads or max(1, os.cpu_count() // ranks)
    # "native-stale": the native path on a simulation whose ghosts are a step old (the adaptor
    # exchanges its own boundary layers), the baseline of reading current ghosts in place
    stale = mode == "native-stale"
    config = {"mode": "native" if stale else mode, "output": str(store), "overwrite": True, "array": "v",
              "bins": args.bins, "size": [args.image, args.image], "azimuth": 30,
              "elevation": 25, "opacity": [[0.0, 0.0], [0.08, 0.0], [0.2, 0.05], [0.35, 0.2]],
              "threads": threads, "separate_phases": not args.unseparated}
    if args.encoding:
        config["encoding"] = args.encoding  # else the config's default (png-depth)
    (work / "config.json").write_text(json.dumps(config))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    env.setdefault("RAF_PLUGIN", str(args.build / "lib" / "paraview-plugins" / "RAF" / "RAF.so"))
    env["PYTHONPATH"] = str(ROOT / "Python") + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    cmd = [args.mpiexec, "-np", str(ranks), "--oversubscribe", str(args.build / "bin" / "gray_scott"),
           "--size", str(args.size), "--steps", str(args.steps), "--every", str(args.every),
           "--config", str(work / "config.json"), "--raw", str(raw)]
    if stale:
        cmd.append("--stale-ghosts")
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    wall = time.time() - t0
    (work / "run.log").write_text(p.stdout)
    if p.returncode != 0:
        sys.exit("run failed (%d ranks, %s):\n%s" % (ranks, mode, p.stdout[-3000:]))
    report = json.loads((store / "insitu_report.json").read_text())
    report["wall_s"] = wall
    report["threads_per_rank"] = threads
    found = re.search(r"\((\d+ x \d+ x \d+) blocks\)", p.stdout)
    report["blocks"] = found.group(1) if found else "?"
    report["work"] = str(work)
    report["path"] = mode
    shutil.rmtree(raw)
    return report


def catalyst_call_cost(args, ranks, calls=300):
    """The cost of one legacy Catalyst call by itself on `ranks` ranks (catalyst_call_cost with
    a script that does nothing, as ParaView ships it and with the one logging change
    raf_pipeline.py makes): {script: [(median_s, min_s) per rank]}, or None without the
    program."""
    exe = args.build / "bin" / "catalyst_call_cost"
    if not exe.exists():
        return None
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out = {}
    for script in ("empty_pipeline.py", "empty_pipeline_quiet.py"):
        p = subprocess.run([args.mpiexec, "-np", str(ranks), "--oversubscribe", str(exe),
                            str(HERE / script), str(calls)], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, env=env)
        found = re.findall(r"rank (\d+): CoProcess of .*: median ([\d.]+) us, minimum ([\d.]+) us",
                           p.stdout)
        if p.returncode != 0 or len(found) != ranks:
            sys.exit("catalyst_call_cost failed (%d ranks, %s):\n%s" % (ranks, script,
                                                                       p.stdout[-3000:]))
        out[script] = [(float(m) * 1e-6, float(lo) * 1e-6)
                       for _, m, lo in sorted(found, key=lambda f: int(f[0]))]
    return out


def call_cost_text(costs):
    lines = []
    for ranks, c in sorted(costs.items()):
        def per_rank(script):
            return ", ".join("rank %d %s (min %s)" % (r, fmt_s(m), fmt_s(lo))
                             for r, (m, lo) in enumerate(c[script]))
        lines.append("- %d rank(s): one `CoProcess` of a script that does nothing costs %s as "
                     "ParaView ships it, %s with the logging change `raf_pipeline.py` makes "
                     "(median of 300 calls)." % (ranks, per_rank("empty_pipeline.py"),
                                                 per_rank("empty_pipeline_quiet.py")))
    return "\n".join(lines)


def fmt_s(s):
    if s is None:
        return "-"  # not measured in this run
    if s == 0:
        return "0"
    if s < 1e-3:
        return "%.1f us" % (s * 1e6)
    if s < 1:
        return "%.1f ms" % (s * 1e3)
    return "%.2f s" % s


def fmt_b(b):
    if b is None:
        return "-"
    if b >= 1024 ** 2:
        return "%.1f MiB" % (b / 1024 ** 2)
    return "%.0f KiB" % (b / 1024)


def table(rows, args, cores):
    out = []
    out.append("| path | ranks (blocks) | threads/rank | simulation /step | raw write | RAF total | "
               "boundary exchange | IAF construction | IAF compositing | gather to rank 0 | "
               "RAF writing | unaccounted (waits, agreements) | writer thread (off the step) | writer thread CPU | RAF %% of step | RAF %% per step, every %dth | raw bytes | "
               "RAF entry bytes | adaptor, untriggered step |" % args.every)
    out.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in sorted(rows, key=lambda r: (r["ranks"], r["path"] != "native", r["path"])):
        p = r["per_step"]
        pct = p.get("raf_percent_of_step")
        idle = p.get("idle_call_s")
        out.append("| %s | %d (%s) | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | "
                   "%s | %s | %s |" % (
                       r["path"], r["ranks"], r["blocks"], r["threads_per_rank"],
                       fmt_s(p.get("simulation_s")), fmt_s(p.get("raw_write_s")),
                       fmt_s(p.get("raf_total_s")), fmt_s(p.get("boundary_exchange_s")),
                       fmt_s(p.get("iaf_construction_s")), fmt_s(p.get("iaf_compositing_s")),
                       fmt_s(p.get("gather_s")), fmt_s(p.get("raf_writing_s")),
                       fmt_s(unaccounted(p)), fmt_s(p.get("raf_writing_behind_s")),
                       fmt_s(p.get("raf_writing_behind_cpu_s")),
                       "-" if pct is None else "%.0f %%" % pct,
                       "-" if pct is None else "%.1f %%" % (pct / args.every),
                       fmt_b(p.get("raw_bytes")), fmt_b(p.get("raf_entry_bytes")),
                       "-" if idle is None else "%s (%.4f %%)" % (
                           fmt_s(idle), p.get("idle_percent_of_step", 0.0))))
    return "\n".join(out)


#: The phases the adaptor times within a rendered step (separated by barriers).
PHASES = ("boundary_exchange_s", "iaf_construction_s", "iaf_compositing_s", "gather_s",
          "raf_writing_s")


def unaccounted(p):
    """What a rendered step costs beyond its timed phases: the waits at the barriers between
    them (ranks that finished a phase early wait for the slowest), the layout and error
    agreements, and on the Catalyst path Python and ParaView. Each phase figure is a maximum
    over ranks of means, so this is an estimate (never below 0)."""
    if p.get("raf_total_s") is None:
        return None
    return max(0.0, p["raf_total_s"] - sum(p.get(k) or 0.0 for k in PHASES))


def ratio_table(rows):
    """Catalyst against native on the same rank count: the rendered step (means without the
    first) and the first rendered step (set-up), from runs that alternated on the same load."""
    native = {r["ranks"]: r for r in rows if r["path"] == "native"}
    lines = []
    for r in sorted((r for r in rows if r["path"] == "catalyst"), key=lambda r: r["ranks"]):
        n = native.get(r["ranks"])
        if n is None:
            continue
        c, b = r["per_step"], n["per_step"]
        if not lines:
            lines = ["| ranks | native rendered step | Catalyst rendered step | Catalyst / native "
                     "(best runs) | Catalyst / native (median of the alternating pairs) | "
                     "native first step | Catalyst first step | initialize: native / Catalyst | "
                     "IAF construction: native / Catalyst | compositing: native / Catalyst | "
                     "gather: native / Catalyst | unaccounted (waits, Python, proxies): native / "
                     "Catalyst |",
                     "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        pairs = sorted(x / y for x, y in zip(r.get("runs_raf_total_s", []),
                                              n.get("runs_raf_total_s", [])) if y > 0)
        median = (pairs[len(pairs) // 2] if len(pairs) % 2 else
                  0.5 * (pairs[len(pairs) // 2 - 1] + pairs[len(pairs) // 2])) if pairs else None
        lines.append("| %d | %s | %s | %.2f x | %s | %s | %s | %s / %s | %s / %s | %s / %s | "
                     "%s / %s | %s / %s |" % (
            r["ranks"], fmt_s(b.get("raf_total_s")), fmt_s(c.get("raf_total_s")),
            c["raf_total_s"] / b["raf_total_s"] if b.get("raf_total_s") else float("nan"),
            "-" if median is None else "%.2f x (%d pairs)" % (median, len(pairs)),
            fmt_s(b.get("raf_first_step_s")), fmt_s(c.get("raf_first_step_s")),
            fmt_s(b.get("initialize_s")), fmt_s(c.get("initialize_s")),
            fmt_s(b.get("iaf_construction_s")), fmt_s(c.get("iaf_construction_s")),
            fmt_s(b.get("iaf_compositing_s")), fmt_s(c.get("iaf_compositing_s")),
            fmt_s(b.get("gather_s")), fmt_s(c.get("gather_s")),
            fmt_s(unaccounted(b)), fmt_s(unaccounted(c))))
    return "\n".join(lines)


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    return None if n == 0 else (xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2]))


def share_table(rows, every):
    """Issue 13 target 4 per path and rank count: the RAF's share of the simulation time (a
    rendered step's RAF time over `every` simulation steps, both from the same run), best and
    median over the runs, and the same with the writer thread's CPU time counted as if it were
    on the step (an upper bound: on a machine without an idle core that time is taken from the
    simulation's ranks, spread over them)."""
    lines = ["| path | ranks | runs | RAF share of the simulation time: best | median | "
             "with the writer thread's CPU time: best | median |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for r in sorted(rows, key=lambda r: (r["ranks"], r["path"] != "native", r["path"])):
        runs = r.get("runs", [])
        share = [x["share"] for x in runs if x.get("share") is not None]
        upper = [x["share_with_writer_cpu"] for x in runs
                 if x.get("share_with_writer_cpu") is not None]
        pct = lambda v: "-" if v is None else "%.2f %%" % v
        lines.append("| %s | %d | %d | %s | %s | %s | %s |" % (
            r["path"], r["ranks"], len(runs), pct(min(share) if share else None),
            pct(median(share)), pct(min(upper) if upper else None), pct(median(upper))))
    return "\n".join(lines)


def default_encoding():
    """The in-situ configuration's default encoding (what a run without --encoding writes)."""
    sys.path.insert(0, str(ROOT / "Python"))
    from raf import options
    return options.default("encoding")


def report_text(md, rows, machine, setup, args):
    native = [r for r in rows if r["path"] == "native"]
    lines = [
        "# Table 1 on this machine: RAF in situ, cost per time step",
        "",
        "Generated by `Benchmarks/insitu/run.py` (%s). The example simulation "
        "(`Adaptor/examples/gray_scott.c`, Gray-Scott reaction-diffusion, %d^3 points, float64, "
        "3D block decomposition from `MPI_Dims_create`) runs %d steps and renders a RAF entry "
        "(%d x %d pixels, %d bins, one view, %s entries) every %dth step, when it also writes "
        "its raw field with MPI-IO (`MPI_File_write_all`). Each row is the best of %d runs "
        "(lowest RAF time)." % (machine["date"], setup["grid"][0], setup["steps"],
                                setup["image"][0], setup["image"][1], setup["bins"],
                                setup["encoding"], setup["every"], setup["repeat"]),
        "",
        "Machine: %s, %d cores, %s. Load average before/after the runs: %s / %s (the machine "
        "is shared with other jobs; rows with more ranks than cores are oversubscribed, so their "
        "times include waiting for a core)." % (
            machine["cpu"], machine["cores"], machine["system"],
            " ".join("%.1f" % x for x in machine["load_average_before"]),
            " ".join("%.1f" % x for x in machine["load_average_after"])),
        "",
        "Per step, as the adaptor measures it (`insitu_report.json` in each store; times are "
        "each rank's mean, maximum over ranks; bytes summed over ranks). The RAF columns are "
        "per rendered step; %s; the first rendered step (set-up) is left out of the means. "
        "\"RAF %% of step\" is the RAF time of a rendered step over one simulation step; the next "
        "column spreads it over the %d steps between renders. The last column is a call of "
        "`raf_insitu_execute` on a step that renders nothing." % (
            "phases are separated by barriers (`separate_phases`), so each is its own time and "
            "\"unaccounted\" holds the waits at the barriers"
            if setup.get("separate_phases", True) else
            "phases are not separated (`separate_phases` false, as a simulation runs): the "
            "total has no barrier waits, the phase times overlap and include the waits for "
            "other ranks inside each phase", setup["every"]),
        "",
        md,
        "",
        "The RAF's share of the simulation time, every run (issue 13 target 4 is at most 5 %% for "
        "the native path on 8 ranks, writing included); the writer thread's CPU time is counted "
        "on the step in the last two columns:",
        "",
        share_table(rows, setup["every"]),
        "",
    ]
    ratios = ratio_table(rows)
    costs = {int(k): v for k, v in (setup.get("catalyst_call_cost") or {}).items()}
    if costs:
        lines += [
            "What a Catalyst call costs by itself (`catalyst_call_cost`, "
            "Benchmarks/insitu/empty_pipeline*.py: `vtkCPProcessor::CoProcess` as the adaptor "
            "calls it, on a script with an empty `catalyst_execute`), measured in the same "
            "invocation: the part of a Catalyst rendered step no pipeline script removes.",
            "",
            call_cost_text(costs),
            "",
        ]
    if ratios:
        lines += [
            "Catalyst against native, same rank count: the runs of the two paths alternated "
            "(native, Catalyst, native, ...) within this one invocation, so they shared the "
            "machine's load; the ratio is the figure to read on a loaded machine, not the "
            "absolute times. The first rendered step (which imports ParaView and loads the "
            "plugin on the Catalyst path) is reported apart and is not in the means.",
            "",
            ratios,
            "",
        ]
    if native and all("raw_bytes" in r["per_step"] for r in native):
        best = min(native, key=lambda r: r["per_step"].get("raf_percent_of_step", 0.0))
        p = best["per_step"]
        lines += [
            "Bytes: the raw field of one write is %s; one RAF entry is %s (%.3g x the raw field)."
            % (fmt_b(p["raw_bytes"]), fmt_b(p["raf_entry_bytes"]),
               p["raf_entry_bytes"] / p["raw_bytes"] if p["raw_bytes"] else 0.0),
            "",
        ]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--image", type=int, default=256)
    ap.add_argument("--bins", type=int, default=16)
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 4, 8])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--catalyst", type=int, nargs="*", default=[2],
                    help="rank counts to also run on the Catalyst path")
    ap.add_argument("--stale", type=int, nargs="*", default=[],
                    help="rank counts to also run the native path with --stale-ghosts (the "
                         "adaptor exchanges its own boundary layers), alternating with the others")
    ap.add_argument("--threads", type=int, default=0,
                    help="threads per rank (default: the cores shared out over the ranks)")
    ap.add_argument("--unseparated", action="store_true",
                    help="no barriers between the phases (separate_phases false, as a "
                         "simulation runs): the RAF total without the barriers' waits, phase "
                         "times that overlap")
    ap.add_argument("--encoding", help="the store's encoding (default: the in-situ config's, "
                    "png-depth); e.g. float32 to compare the writer's cost")
    ap.add_argument("--build", type=Path, default=ROOT / "build")
    ap.add_argument("--mpiexec", default="mpiexec")
    ap.add_argument("-o", "--output", type=Path, default=HERE / "results")
    ap.add_argument("--work", type=Path, default=Path("/tmp/raf-insitu-bench"))
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite table1.md from an existing table1.json")
    args = ap.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    if args.report_only:
        doc = json.loads((args.output / "table1.json").read_text())
        s = doc["setup"]
        args.every = s["every"]
        md = table(doc["rows"], args, doc["machine"]["cores"])
        (args.output / "table1.md").write_text(report_text(md, doc["rows"], doc["machine"], s, args))
        print(md)
        return
    cores = os.cpu_count()
    load_before = os.getloadavg()
    rows = []
    for ranks in sorted(set(args.ranks) | set(args.catalyst) | set(args.stale)):
        modes = [m for m, counts in (("native", args.ranks), ("native-stale", args.stale),
                                     ("catalyst", args.catalyst))
                 if ranks in counts]
        best, totals, runs = {}, {m: [] for m in modes}, {m: [] for m in modes}
        # The paths alternate run by run: a change of the machine's load hits both alike.
        for rep in range(args.repeat):
            for mode in modes:
                r = run_once(args, ranks, mode, args.work / ("%s_%d_%d" % (mode, ranks, rep)))
                p = r["per_step"]
                print("%s, %d rank(s), run %d: simulation %s/step, RAF %s/triggered step, "
                      "first %s" % (mode, ranks, rep + 1, fmt_s(p.get("simulation_s")),
                                    fmt_s(p.get("raf_total_s")),
                                    fmt_s(p.get("raf_first_step_s"))), flush=True)
                totals[mode].append(p["raf_total_s"])
                sim = p.get("simulation_s")
                run = {"raf_total_s": p["raf_total_s"], "simulation_s": sim,
                       "raf_writing_behind_cpu_s": p.get("raf_writing_behind_cpu_s")}
                if sim:
                    run["share"] = 100.0 * p["raf_total_s"] / (args.every * sim)
                    run["share_with_writer_cpu"] = 100.0 * (
                        p["raf_total_s"] + (p.get("raf_writing_behind_cpu_s") or 0.0)) / (
                        args.every * sim)
                    print("    RAF share of the simulation time %.2f %% (with the writer "
                          "thread's CPU time %.2f %%)" % (run["share"],
                                                         run["share_with_writer_cpu"]), flush=True)
                runs[mode].append(run)
                if mode not in best or p["raf_total_s"] < best[mode]["per_step"]["raf_total_s"]:
                    best[mode] = r
        for m in modes:
            best[m]["runs_raf_total_s"] = totals[m]  # every run, in order (pairs alternate)
            best[m]["runs"] = runs[m]
        rows += [best[m] for m in modes]
    machine = {"cpu": cpu_model(), "cores": cores, "system": platform.platform(),
               "load_average_before": load_before, "load_average_after": os.getloadavg(),
               "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    costs = {}
    for ranks in sorted(set(args.catalyst)):
        c = catalyst_call_cost(args, ranks)
        if c is not None:
            costs[str(ranks)] = c
    setup = {"grid": [args.size] * 3, "dtype": "float64", "steps": args.steps,
             "every": args.every, "image": [args.image, args.image], "bins": args.bins,
             "views": 1, "encoding": args.encoding or default_encoding(),
             "repeat": args.repeat,
             "separate_phases": not args.unseparated, "catalyst_call_cost": costs}
    (args.output / "table1.json").write_text(json.dumps(
        {"machine": machine, "setup": setup, "rows": rows}, indent=2) + "\n")
    md = table(rows, args, cores)
    (args.output / "table1.md").write_text(report_text(md, rows, machine, setup, args))
    print(md)
    print()
    print(share_table(rows, args.every))
    print()
    print(ratio_table(rows))
    if costs:
        print()
        print(call_cost_text({int(k): v for k, v in costs.items()}))


if __name__ == "__main__":
    main()
