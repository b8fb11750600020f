"""The benchmark against peers and limits (issue 8), in one command:

    /usr/bin/python3 Benchmarks/peers/run_all.py [--build build] [--quick] [--wait-quiet]
                                                 [--deadline HH:MM] [--only PART,...]

Parts (each writes Benchmarks/peers/results/<part>.json; report.py turns them into report.md
and the plots):

  limits       MPI ping-pong between 2 ranks, stream-like memory bandwidth, the "over"
               operator's throughput, RAF vs bare trilinear samples/s (build/bin/rafLimits)
  model        the project's CompositeSchedule at 240 / 1,920 / 6,480 ranks with a
               latency-bandwidth model (build/bin/rafScheduleModel)
  compositing  2-3 swap, direct send, gather vs IceT, P = 2, 3, 4, 6, 8 (build/bin/rafIcetBench)
  render       RAF construction and DVR vs VTK's volume mappers in pvbatch (render_bench.py,
               under xvfb-run, once per thread count)
  recon        numpy reconstruction frames per second (recon_bench.py)

--quick runs every part at small sizes (minutes, for checking the pipeline; its results go to
results-quick/). --reduced runs the issue-13 targets in about 15 minutes: render at 128^3 and
256^3 (512^2 and 1024^2, 1 and 2 threads), compositing at P = 2, 3, 4, 6, 8 (best of 2), limits,
model and reconstruction at 512^2; its results go to results-reduced/ (--out DIR for another
folder). --wait-quiet waits, polling every 60 s, until the 1-minute load average is
below 1.0 (or until --deadline, UTC), so that the timings are not other jobs' noise; the load
average at the start of every part is recorded in the results. The executables are built
(cmake + ninja, only these targets) unless --no-build.
"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PY = "/usr/bin/python3"
TARGETS = ["rafIcetBench", "rafLimits", "rafScheduleModel"]
PARTS = ["limits", "model", "compositing", "render", "recon"]

# Published figures for the Cray XT5's SeaStar2+ network used by the scale model (approximate,
# as commonly cited for Jaguar/Kraken XT5, not measured here): MPI latency about 6 us between
# nodes, about 1.6 GB/s of MPI bandwidth per node and direction (the SeaStar2+ link peak is
# 9.6 GB/s bidirectional, the HyperTransport injection 6.4 GB/s), 12 cores per node sharing one
# network interface.
XT5_LATENCY_S = 6e-6
XT5_NODE_BANDWIDTH = 1.6e9
XT5_CORES_PER_NODE = 12
# The paper's configurations and measured IAF compositing times (Cray XT5, 1024^2, 16 bins).
PAPER = {"processes": [240, 1920, 6480], "block": [27, 40, 40], "image": 1024, "bins": 16,
         "compositing_s": [1.19, 1.31, 1.35]}


def env():
    e = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
             OMPI_MCA_rmaps_base_oversubscribe="1")
    return e


def loadavg():
    with open("/proc/loadavg") as fh:
        return [float(v) for v in fh.read().split()[:3]]


def utc_now():
    return datetime.datetime.now(datetime.timezone.utc)


def wait_quiet(deadline):
    while True:
        la = loadavg()
        if la[0] < 1.0:
            print("load average %.2f: starting" % la[0], flush=True)
            return
        if deadline and utc_now() >= deadline:
            print("load average %.2f, deadline reached: starting anyway" % la[0], flush=True)
            return
        print("load average %.2f: waiting 60 s" % la[0], flush=True)
        time.sleep(60)


def run(cmd, timeout=3600, extra_env=None):
    e = env()
    if extra_env:
        e.update(extra_env)
    t0 = time.time()
    r = subprocess.run(cmd, env=e, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s\n%s" % (r.returncode, " ".join(cmd), r.stdout[-3000:],
                                             r.stderr[-3000:]))
    print("  %.1f s: %s" % (time.time() - t0, " ".join(os.path.basename(c) if i == 0 else c
                                                     for i, c in enumerate(cmd))), flush=True)
    return r.stdout


def json_lines(text):
    out = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("{"):
            out.append(json.loads(line))
    return out


def machine():
    model = ""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = 0
    try:
        with open("/proc/meminfo") as fh:
            mem = int(fh.readline().split()[1]) * 1024
    except OSError:
        pass
    return {"cpus": os.cpu_count(), "cpu_model": model, "memory_bytes": mem,
            "platform": platform.platform(),
            "note": "2 cores: MPI runs with P > 2 oversubscribe them (ranks share cores)"}


def write(out_dir, name, doc):
    path = os.path.join(out_dir, name + ".json")
    with open(path + ".partial", "w") as fh:
        json.dump(doc, fh, indent=1)
    os.replace(path + ".partial", path)


def part_limits(a, bindir, out_dir):
    exe = os.path.join(bindir, "rafLimits")
    doc = {"loadavg_at_start": loadavg(), "started_utc": utc_now().isoformat(timespec="seconds")}
    doc["pingpong"] = json_lines(run(["mpiexec", "-np", "2", exe, "pingpong"]))[0]
    # the bandwidth one rank gets when all P ranks of a compositing run send and receive at once
    doc["exchange"] = {str(p): json_lines(run(["mpiexec", "-np", str(p), exe, "exchange"]))[0]
                       for p in compositing_processes(a)}
    doc["stream"] = json_lines(run([exe, "stream", "--threads", "1,2"]))[0]
    doc["over"] = json_lines(run([exe, "over"]))[0]
    doc["sampling"] = json_lines(run([exe, "sampling", "--threads", "1,2"]))[0]
    write(out_dir, "limits", doc)


def part_model(a, bindir, out_dir):
    lim_path = os.path.join(out_dir, "limits.json")
    with open(lim_path) as fh:
        lim = json.load(fh)
    lat = lim["pingpong"]["latency_s"]
    bw = lim["pingpong"]["bandwidth_bytes_per_s"]
    over16 = [r for r in lim["over"]["runs"] if r["bins"] == 16][0]["floats_per_s"]
    scen = [("this machine", lat, bw, over16),
            ("XT5 one rank per NIC", XT5_LATENCY_S, XT5_NODE_BANDWIDTH, over16),
            ("XT5 12 ranks per NIC", XT5_LATENCY_S, XT5_NODE_BANDWIDTH / XT5_CORES_PER_NODE,
             over16)]
    cmd = [os.path.join(bindir, "rafScheduleModel"),
           "--processes", ",".join(map(str, PAPER["processes"])),
           "--block", ",".join(map(str, PAPER["block"])), "--image", str(PAPER["image"]),
           "--bins", str(PAPER["bins"])]
    for name, l, b, o in scen:
        cmd += ["--scenario", "%s,%g,%g,%g" % (name, l, b, o)]
    doc = json_lines(run(cmd))[0]
    doc["paper"] = PAPER
    doc["xt5_figures"] = {"latency_s": XT5_LATENCY_S, "node_bandwidth_bytes_per_s":
                          XT5_NODE_BANDWIDTH, "cores_per_node": XT5_CORES_PER_NODE,
                          "source": "approximate published SeaStar2+ / Jaguar XT5 figures "
                                    "(see run_all.py); not measured here"}
    write(out_dir, "model", doc)


def compositing_processes(a):
    """The process counts of the compositing part: all 40 cases of target 3 (P = 2-8) in the
    reduced run too."""
    return [2, 3, 4] if a.quick else [2, 3, 4, 6, 8]


def part_compositing(a, bindir, out_dir):
    exe = os.path.join(bindir, "rafIcetBench")
    # P > 4 runs best of 2
    procs = compositing_processes(a)
    sizes = "256" if a.quick else "512,1024"
    doc = {"loadavg_at_start": loadavg(), "started_utc": utc_now().isoformat(timespec="seconds"),
           "runs": []}
    for p in procs:
        doc["runs"] += json_lines(run(["mpiexec", "-np", str(p), exe, "--sizes", sizes,
                                       "--bins", "16,64", "--modes", "dense,sparse",
                                       "--repeat", "2" if (a.quick or a.reduced or p > 4) else "3"],
                               timeout=3600))
    write(out_dir, "compositing", doc)


def part_render(a, bindir, out_dir):
    doc = {"loadavg_at_start": loadavg(), "started_utc": utc_now().isoformat(timespec="seconds"),
           "by_threads": {}}
    for threads in (1, 2):
        out = os.path.join(out_dir, "render_t%d.json" % threads)
        cmd = ["xvfb-run", "-a", "pvbatch", os.path.join(HERE, "render_bench.py"),
               "--threads", str(threads), "--repeat", "1" if (a.quick or a.reduced) else "3",
               "-o", out,
               "--volumes", "64,96" if a.quick else ("128,256" if a.reduced else "128,256,512"),
               "--images", "256" if a.quick else "512,1024"]
        if threads == 1:
            cmd += ["--images-dir", out_dir]
        run(cmd, timeout=7200, extra_env={"LP_NUM_THREADS": str(threads)})
        with open(out) as fh:
            doc["by_threads"][str(threads)] = json.load(fh)
        os.remove(out)
    write(out_dir, "render", doc)


def part_recon(a, bindir, out_dir):
    out = os.path.join(out_dir, "recon_raw.json")
    cmd = [PY, os.path.join(HERE, "recon_bench.py"), "-o", out,
           "--sizes", "256" if a.quick else ("512" if a.reduced else "512,1024"), "--repeat", "3"]
    doc = {"loadavg_at_start": loadavg(), "started_utc": utc_now().isoformat(timespec="seconds")}
    run(cmd)
    with open(out) as fh:
        doc.update(json.load(fh))
    os.remove(out)
    web = os.path.join(ROOT, "Benchmarks", "web", "results")
    doc["web_results_dir"] = web if os.path.isdir(web) else None
    write(out_dir, "recon", doc)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--no-build", action="store_true")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--reduced", action="store_true",
                   help="the issue-13 targets in about 15 minutes (into results-reduced/)")
    p.add_argument("--out", default=None, help="results folder (default results/, "
                   "results-quick/ or results-reduced/)")
    p.add_argument("--wait-quiet", action="store_true")
    p.add_argument("--deadline", default=None, help="HH:MM UTC: stop waiting for quiet then")
    p.add_argument("--only", default=",".join(PARTS))
    p.add_argument("--note", default=None, help="why some parts are re-run (kept in run.json)")
    a = p.parse_args()
    parts = [x for x in a.only.split(",") if x]
    for x in parts:
        if x not in PARTS:
            sys.exit("unknown part %r (parts: %s)" % (x, ", ".join(PARTS)))
    if a.quick and a.reduced:
        sys.exit("--quick and --reduced exclude each other")
    out_dir = a.out or os.path.join(
        HERE, "results-quick" if a.quick else ("results-reduced" if a.reduced else "results"))
    os.makedirs(out_dir, exist_ok=True)
    bindir = os.path.join(a.build, "bin")
    if not a.no_build:
        run(["cmake", a.build])
        run(["ninja", "-C", a.build] + TARGETS)
    deadline = None
    if a.deadline:
        hh, mm = (int(v) for v in a.deadline.split(":"))
        deadline = utc_now().replace(hour=hh, minute=mm, second=0, microsecond=0)
    if a.wait_quiet:
        wait_quiet(deadline)
    t0 = time.time()
    info = {"machine": machine(), "started_utc": utc_now().isoformat(timespec="seconds"),
            "loadavg_at_start": loadavg(), "quick": a.quick, "reduced": a.reduced,
            "command": "/usr/bin/python3 Benchmarks/peers/run_all.py" + (" --quick" if a.quick else "")
            + (" --reduced" if a.reduced else "")}
    info_path = os.path.join(out_dir, "run.json")
    doc = info
    if os.path.exists(info_path) and set(parts) != set(PARTS):
        # Some parts again: the first run's record stays, this one is appended to it.
        with open(info_path) as fh:
            doc = json.load(fh)
        info = {"parts": parts, "note": a.note, "started_utc": info["started_utc"],
                "loadavg_at_start": info["loadavg_at_start"]}
        doc.setdefault("partial_reruns", []).append(info)
    for x in parts:
        print("== %s (load %.2f)" % (x, loadavg()[0]), flush=True)
        globals()["part_" + x](a, bindir, out_dir)
    info["finished_utc"] = utc_now().isoformat(timespec="seconds")
    info["loadavg_at_end"] = loadavg()
    info["wall_s"] = time.time() - t0
    write(out_dir, "run", doc)
    run([PY, os.path.join(HERE, "report.py"), out_dir])
    print("wrote", os.path.join(out_dir, "report.md"))


main()
