"""Render float32 RAF stores of the real volumes, the input of ``compact.py`` (pvbatch).

    xvfb-run -a pvbatch Benchmarks/exploration/render_stores.py [--size 512] [--bins 16]
        [--datasets neghip,hcci_oh,...] [-o DIR]

One store per volume (its ``datasets.py`` view and opacity function, channels depth and tau,
float32), written to ``DIR/<dataset>.raf`` (default: the exploration cache folder). Existing
stores are kept, so a second run costs nothing.
"""

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import raf  # noqa: E402
from datasets import CACHE, DATASETS  # noqa: E402

DEFAULT = "neghip,hcci_oh,csafe_heptane,miranda,headsq"


def store_path(directory, name, size, bins):
    return os.path.join(directory, "%s_%d_%db.raf" % (name, size, bins))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--bins", type=int, default=16)
    p.add_argument("--datasets", default=DEFAULT)
    p.add_argument("-o", "--output", default=str(CACHE))
    a = p.parse_args()
    from pvscene import Scene

    os.makedirs(a.output, exist_ok=True)
    for name in a.datasets.split(","):
        out = store_path(a.output, name, a.size, a.bins)
        if os.path.isdir(out):
            continue
        ds = DATASETS[name]
        scene = Scene(ds, size=(a.size, a.size), bins=a.bins)
        res = scene.raf()
        meta = res.pop("meta")
        meta.pop("size", None)
        meta.pop("bins", None)
        meta.update(array="values", range_mode="auto", source={"input": name})
        raf.write_store(out, dict(time_step=0, time=0.0, view=0, meta=meta,
                                  encoding="float32", **res))
        print("render_stores: wrote %s" % out, flush=True)


if __name__ == "__main__":
    main()
