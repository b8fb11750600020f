"""Which compact encoding survives opacity modulation: size, write time and error against the
float32 store under opacity factors 0.2-2, on the real volumes (plain Python with numpy).

    /usr/bin/python3 Benchmarks/exploration/compact.py [--stores DIR] [-o results/compact.json]
    /usr/bin/python3 Benchmarks/exploration/compact.py --without-channels \
        -o results/compact_default.json        (the generator's default store: F and T only)
    ... --without-channels --select 0,3,4      (png-light and the optical-depth prototypes)
    ... --without-channels --select 13 -o results/compact_png_depth.json   (encoding png-depth)

The stores come from ``render_stores.py`` (pvbatch; 512^2, 16 bins, channels depth and tau,
float32). For every store and candidate (an encoding with its parameters) this encodes the
entry (``raf.encode``, written and fsynced like a generator writes), reads it back and
reconstructs it with viridis over black and over white, unmodulated and with the opacity
factors of ``FACTORS``, with the method ``auto`` picks (``consistent``) and with ``layers`` (what
a store without channels gets), and compares every image with the same reconstruction of the
float32 store (8-bit max and mean difference). Sizes are of F and T (the RAF without channels)
and of everything. Write times are given as a ratio to writing the float32 store in the same
process, so that a loaded machine does not distort them. With ``--without-channels`` every
store is first reduced to F and T (what ``raf_generate.py`` writes by default), and the method
is ``layers``, the one ``auto`` picks there.

Candidates named ``prototype:NAME`` are quantisers of ``compact_prototypes.py`` that no reader
decodes yet: their code planes are written as png-light writes planes and their decoded arrays
are reconstructed as an encoding's would be (without channels only). The run ends with a
summary: per candidate, ratio and worst error on every store, and whether it meets the compact
default's targets (``TARGET_RATIO``, ``TARGET_MAX``) everywhere, or where and by how much not.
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
from compact_prototypes import PROTOTYPES  # noqa: E402
from raf import atomic  # noqa: E402
from raf.encodings.light import split_image  # noqa: E402
from raf.encodings.planes import PNG_OPTIONS  # noqa: E402
from raf.png import encode_png  # noqa: E402

#: The targets of the compact default (issue 14 item 3): F and T at least this many times
#: smaller than float32, and modulated images within this many 8-bit levels of float32's.
TARGET_RATIO = 20.0
TARGET_MAX = 2
PROTOTYPE = "prototype:"

CANDIDATES = [
    ("png-light", {}), ("png-light", {"step": 0.004}),
    ("png16-log", {}),
    ("prototype:optical-depth", {"step": 0.006}), ("prototype:optical-depth", {"step": 0.008}),
    ("prototype:optical-depth", {"step": 0.007}),
    ("png16-log", {"step": 0.008}), ("png16-log", {"step": 0.016}),
    ("png16", {"level": 9}), ("png16", {"level": 6}), ("png8", {"level": 9}), ("gmm", {}),
    ("kde", {}),
    ("png-depth", {}),
]


def factors(bins):
    """name -> per-bin factors: uniform 0.2, 0.5, 2; low half x0.2 with high half x2; and the
    reverse."""
    half = np.arange(bins) < bins // 2
    return {"x0.2": np.full(bins, 0.2), "x0.5": np.full(bins, 0.5), "x2": np.full(bins, 2.0),
            "low x0.2 high x2": np.where(half, 0.2, 2.0),
            "low x2 high x0.2": np.where(half, 2.0, 0.2)}


def images(entry, methods):
    """Every (label -> 8-bit image) the comparison uses."""
    out = {}
    for bg in ((0, 0, 0), (1, 1, 1)):
        out["plain bg%d" % bg[0]] = raf.to_uint8(raf.reconstruct(entry, "viridis", bg))
        for name, s in factors(entry.bins).items():
            for m in methods:
                img = raf.reconstruct(entry, "viridis", bg, opacity_scale=s, method=m)
                out["%s %s bg%d" % (name, m, bg[0])] = raf.to_uint8(np.clip(img, 0, 1))
    return out


def payload_bytes(entry, names=None):
    sizes = entry.payload_bytes()
    return sum(v for k, v in sizes.items() if names is None or k in names)


def timed_encode(src, dst, encoding, params):
    t0 = time.perf_counter()
    raf.encode(src, dst, encoding, encoding_params=params)
    return time.perf_counter() - t0


def prototype_encode(src, dst, name, params):
    """A prototype quantiser (``compact_prototypes``) of the F and T of store ``src``: its code
    planes written to ``dst/planes`` as png-light writes planes (8-bit, split bytes, fsynced),
    and what a reader would decode as a float32 store ``dst/decoded.raf``. Returns the seconds
    spent reading, quantising and writing the planes, and the planes' bytes."""
    t0 = time.perf_counter()
    e = raf.open(src).single()
    codes, F, T = PROTOTYPES[name](e.attenuation, e.transmittance, **params)
    os.makedirs(os.path.join(dst, "planes"))
    size = 0
    for k in range(codes.shape[2]):
        data = encode_png(split_image(codes[..., k]), level=9, **PNG_OPTIONS)
        with open(os.path.join(dst, "planes", "bin_%03d.png" % k), "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        size += len(data)
    seconds = time.perf_counter() - t0
    meta = {k: v for k, v in e.meta.items() if k in ("range", "camera", "opacity", "array",
                                                     "range_mode", "source")}
    raf.write_store(os.path.join(dst, "decoded.raf"), [dict(
        time_step=0, time=0.0, view=0, attenuation=F, transmittance=T, meta=meta,
        encoding="float32")])
    return seconds, size


def without_channels(store, tmp):
    """A float32 copy of the one-entry ``store`` with only F and T."""
    e = raf.open(store).single()
    out = os.path.join(tmp, "ft.raf")
    meta = {k: v for k, v in e.meta.items() if k in ("range", "camera", "opacity", "array",
                                                     "range_mode", "source")}
    raf.write_store(out, [dict(time_step=0, time=0.0, view=0, attenuation=e.attenuation,
                               transmittance=e.transmittance, meta=meta, encoding="float32")])
    return out


def measure(store, tmp, candidates=CANDIDATES, channels=True):
    if not channels:
        store = without_channels(store, tmp)
    base = raf.open(store).single()
    methods = ["consistent", "layers"] if channels else ["layers"]
    ref = images(base, methods)
    t_float = timed_encode(store, os.path.join(tmp, "f32.raf"), "float32", {})
    f32_rt = payload_bytes(base, ("attenuation", "transmittance"))
    f32_all = payload_bytes(base)
    rows = []
    for encoding, params in candidates:
        dst = os.path.join(tmp, "c.raf")
        if encoding.startswith(PROTOTYPE):
            if channels:
                continue  # prototypes code F and T only: the generator's default store
            t, rt = prototype_encode(store, dst, encoding[len(PROTOTYPE):], params)
            e = raf.open(os.path.join(dst, "decoded.raf")).single()
            every = rt
        else:
            t = timed_encode(store, dst, encoding, params)
            e = raf.open(dst).single()
            rt = payload_bytes(e, ("attenuation", "transmittance"))
            every = payload_bytes(e)
        got = images(e, methods)
        diffs = {k: np.abs(got[k].astype(int) - ref[k].astype(int)) for k in ref}
        mod = [k for k in diffs if not k.startswith("plain")]
        rows.append({
            "encoding": encoding, "params": params,
            "bytes_raf": rt, "ratio_raf": f32_rt / rt,
            "bytes_all": every, "ratio_all": f32_all / every,
            "write_time_vs_float32": t / t_float,
            "plain_max": int(max(diffs[k].max() for k in diffs if k.startswith("plain"))),
            "modulated_max": int(max(diffs[k].max() for k in mod)),
            "modulated_max_consistent": int(max((diffs[k].max() for k in mod if "consistent" in k),
                                                default=-1)),
            "modulated_max_layers": int(max(diffs[k].max() for k in mod if "layers" in k)),
            "modulated_mean": float(max(diffs[k].mean() for k in mod)),
            "worst_case": max(mod, key=lambda k: diffs[k].max()),
        })
        shutil.rmtree(dst)
        rows[-1]["meets_targets"] = bool(rows[-1]["ratio_raf"] >= TARGET_RATIO
                                         and rows[-1]["modulated_max"] <= TARGET_MAX
                                         and rows[-1]["plain_max"] <= TARGET_MAX)
        print("  %-6s %-14s ratio F+T %6.1f  all %6.1f  write x%.2f  max plain %d  modulated %d "
              "(consistent %d, layers %d)" % (
                  encoding, json.dumps(params), rows[-1]["ratio_raf"], rows[-1]["ratio_all"],
                  rows[-1]["write_time_vs_float32"], rows[-1]["plain_max"],
                  rows[-1]["modulated_max"], rows[-1]["modulated_max_consistent"],
                  rows[-1]["modulated_max_layers"]), flush=True)
    shutil.rmtree(os.path.join(tmp, "f32.raf"))
    if not channels:
        shutil.rmtree(store)
    return {"float32_bytes_raf": f32_rt, "float32_bytes_all": f32_all, "candidates": rows}


def summary(stores):
    """Per candidate: F+T ratio and modulated max error on every store, and whether it meets
    both targets on all of them (and if not, where it falls short and by how much)."""
    out = []
    keys = []
    for doc in stores.values():
        for c in doc["candidates"]:
            key = (c["encoding"], json.dumps(c["params"], sort_keys=True))
            if key not in keys:
                keys.append(key)
    for encoding, params in keys:
        per, short = {}, []
        for name, doc in stores.items():
            for c in doc["candidates"]:
                if (c["encoding"], json.dumps(c["params"], sort_keys=True)) != (encoding, params):
                    continue
                err = max(c["modulated_max"], c["plain_max"])
                per[name] = {"ratio_raf": round(c["ratio_raf"], 1), "max": err}
                if c["ratio_raf"] < TARGET_RATIO:
                    short.append("%s %.1fx < %gx" % (name, c["ratio_raf"], TARGET_RATIO))
                if err > TARGET_MAX:
                    short.append("%s %d/255 > %d/255" % (name, err, TARGET_MAX))
        out.append({"encoding": encoding, "params": json.loads(params), "stores": per,
                    "meets_targets": not short, "short_of_targets": short})
    return out


def print_summary(rows):
    print("\nTargets: F+T >= %gx smaller than float32, modulated images within %d/255"
          % (TARGET_RATIO, TARGET_MAX))
    for r in rows:
        cells = "  ".join("%s %.1fx@%d" % (n.split("_512")[0], v["ratio_raf"], v["max"])
                          for n, v in r["stores"].items())
        print("%-24s %-16s %s  -> %s" % (r["encoding"], json.dumps(r["params"]), cells,
                                         "MEETS" if r["meets_targets"]
                                         else "short: " + "; ".join(r["short_of_targets"])))


def write_results(path, doc):
    """Write the results ``doc`` to ``path`` as indented JSON, atomically (a reader never sees
    half a file), creating its directory."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    text = json.dumps(doc, indent=1)
    atomic.write_file(path, lambda fh: fh.write(text.encode("utf-8")))


def main():
    from datasets import CACHE
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--stores", default=str(CACHE))
    p.add_argument("-o", "--output", default=os.path.join(HERE, "results", "compact.json"))
    p.add_argument("--candidates", type=int, default=len(CANDIDATES),
                   help="measure only the first N candidates")
    p.add_argument("--without-channels", action="store_true",
                   help="reduce every store to F and T first (the generator's default store)")
    p.add_argument("--only", help="comma-separated store names (without .raf) to measure")
    p.add_argument("--select", help="comma-separated indices into the candidate list (0-based) "
                   "to measure instead of the first N")
    a = p.parse_args()
    doc = {"factors": {k: v.tolist() for k, v in factors(16).items()}, "stores": {}}
    chosen = CANDIDATES[:a.candidates]
    if a.select:
        chosen = [CANDIDATES[int(i)] for i in a.select.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        for name in sorted(os.listdir(a.stores)):
            if not name.endswith(".raf"):
                continue
            if a.only and name[:-4] not in a.only.split(","):
                continue
            print(name, flush=True)
            doc["stores"][name] = measure(os.path.join(a.stores, name), tmp,
                                          chosen,
                                          channels=not a.without_channels)
    doc["summary"] = summary(doc["stores"])
    print_summary(doc["summary"])
    write_results(a.output, doc)


if __name__ == "__main__":
    main()
