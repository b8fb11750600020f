"""Part 5 of the peer benchmark: reconstruction speed of the numpy package (frames per second).

    /usr/bin/python3 Benchmarks/peers/recon_bench.py -o out.json [--sizes 512,1024] [--bins 16,64]

For each image size and bin count a synthetic RAF (F >= 0 with sum_k F(k) + T = 1, plus the
depth-moment and optical-depth channels, float32 as a store holds them) is reconstructed with
``raf.reconstruct``: plain recolouring (``viridis`` on white) and opacity modulation with every
method of ``raf.modulation.METHODS`` (factors 0.5 .. 2 across the bins). Best of --repeat after
a warm-up (calls slower than 1 s: one timed call). The arrays are in memory: reading a store from disk is not timed.
"""
import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(HERE)), "Python"))

import numpy as np  # noqa: E402

import raf  # noqa: E402
from raf import modulation  # noqa: E402


class SyntheticRaf:
    """The attributes raf.reconstruct and raf.modulation read from an entry."""

    def __init__(self, size, bins, seed=0):
        rng = np.random.default_rng(seed)
        y, x = np.mgrid[0:size, 0:size] / size
        # A smooth, image-like mixture: each pixel sees a few neighbouring bins.
        centre = (0.5 + 0.4 * np.sin(6 * x) * np.cos(4 * y)) * (bins - 1)
        k = np.arange(bins)
        w = np.exp(-0.5 * ((k[None, None, :] - centre[..., None]) / 2.0) ** 2)
        w *= rng.uniform(0.5, 1.0, size=w.shape)
        opacity = 0.9 * np.exp(-((x - 0.5) ** 2 + (y - 0.5) ** 2) / 0.15)
        F = w / w.sum(axis=2, keepdims=True) * opacity[..., None]
        self.attenuation = F.astype(np.float32)
        self.transmittance = (1.0 - opacity).astype(np.float32)
        self.depth_moment = (F * rng.uniform(1.0, 3.0, size=F.shape)).astype(np.float32)
        self.optical_depth = (-np.log1p(-np.minimum(F, 0.999)) * 1.2).astype(np.float32)
        self.bins = bins
        self.range = (0.0, 1.0)
        self.channels = ("depth_moment", "optical_depth")


def best_time(fn, repeat):
    """Best of `repeat` runs after a warm-up; a call slower than 1 s is timed once (its warm-up
    run), to keep the whole benchmark short."""
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    if first > 1.0:
        return first
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t = time.perf_counter() - t0
        best = t if best is None else min(best, t)
    return best


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--sizes", default="512,1024")
    p.add_argument("--bins", default="16,64")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args()
    runs = []
    # the methods this synthetic RAF (F, T, D, Tau; one depth layer) can be modulated with
    usable = []
    for m in modulation.method_names():
        try:
            modulation.check_method(m, modulation.channels_of(SyntheticRaf(8, 2)))
            usable.append(m)
        except raf.RafError:
            pass
    for size in [int(v) for v in a.sizes.split(",")]:
        for bins in [int(v) for v in a.bins.split(",")]:
            r = SyntheticRaf(size, bins)
            s = np.linspace(0.5, 2.0, bins)
            row = {"image": size, "bins": bins}
            t = best_time(lambda: raf.reconstruct(r, "viridis", background=(1, 1, 1)), a.repeat)
            row["recolor"] = {"seconds": t, "fps": 1.0 / t}
            for m in usable:
                t = best_time(lambda: raf.reconstruct(r, "viridis", background=(1, 1, 1),
                                                      opacity_scale=s, method=m), a.repeat)
                row["modulate_" + m] = {"seconds": t, "fps": 1.0 / t}
            runs.append(row)
            print(json.dumps(row), flush=True)
            del r
    doc = {"methods": usable, "numpy": np.__version__, "runs": runs}
    tmp = a.output + ".partial"
    with open(tmp, "w") as fh:
        json.dump(doc, fh, indent=1)
    os.replace(tmp, a.output)


main()
