"""``python -m raf encode STORE --encoding E -o NEW``: rewrite a store in another encoding.

Every entry of STORE (or the one entry, given an entry directory) is decoded and written to the
new store NEW in encoding E, with E's parameters from the options; NEW appears atomically and
only when complete. An option that E does not take is an error, as is anything wrong with the
input: one message on stderr, exit status 2, nothing written.
"""

import argparse
import math
import sys
import time

from ..encodings import ENCODINGS, PARAMS
from ..store import open as open_store
from ..writer import encode

#: Options that are encoding parameters (``raf.encodings.PARAMS``); only those given are passed.
_OPTIONS = ("level", "components", "iterations", "bits", "estimates", "bandwidth", "sigma",
            "step")


def _sigma(text):
    if text == "auto":
        return text
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is neither 'auto' nor a number" % text) from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError("%r must be 'auto' or a number > 0" % text)
    return value


def progress_printer(stream=None, prefix="raf encode"):
    """``progress(done, total)``: one plain line per entry on stderr with the count, the time
    elapsed and the estimated time left (no terminal control, so logs and pipes read well)."""
    stream = stream or sys.stderr
    start = time.perf_counter()

    def report(done, total):
        elapsed = time.perf_counter() - start
        left = elapsed / done * (total - done) if done else 0.0
        print("%s: [%d/%d] entries, %.1f s elapsed, about %.1f s left"
              % (prefix, done, total, elapsed, left), file=stream, flush=True)
    return report


def _run(args):
    params = {name: getattr(args, name) for name in _OPTIONS if getattr(args, name) is not None}
    source = open_store(args.store)
    store = encode(source, args.output, args.encoding, overwrite=args.overwrite,
                   ground_truth=not args.no_ground_truth, progress=progress_printer(), **params)
    before = sum(sum(e.payload_bytes().values()) for e in (source if hasattr(source, "entries")
                                                            else [source]))
    after = sum(sum(e.payload_bytes().values()) for e in store)
    print("wrote %s: %d entr%s in %s, payload %d bytes (was %d, ratio %.2f)"
          % (store.path, len(store), "y" if len(store) == 1 else "ies", args.encoding, after,
             before, before / after if after else math.inf))


def register(subparsers):
    """Add the ``encode`` sub-command."""
    lines = ["  %-10s %s" % (e, "; ".join("--%s: %s" % (k, d) for k, (_, d) in PARAMS[e].items())
                             or "no parameters") for e in ENCODINGS]
    p = subparsers.add_parser(
        "encode", help="rewrite a store in another encoding (png16, png8, gmm, kde, ...)",
        description="Decode every entry of STORE and write it to a new store in ENCODING "
                    "(docs/format.md).\n\nparameters of each encoding:\n" + "\n".join(lines),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("store", metavar="STORE", help="store or entry directory, raf.json or "
                                                  "meta.json")
    p.add_argument("--encoding", "-e", required=True, choices=ENCODINGS, metavar="ENCODING",
                   help="one of: %s" % ", ".join(ENCODINGS))
    p.add_argument("-o", "--output", required=True, metavar="NEW", help="store to create")
    p.add_argument("--overwrite", action="store_true", help="replace NEW if it is a store")
    p.add_argument("--no-ground-truth", action="store_true",
                   help="leave the ground-truth DVR arrays and PNG out of NEW")
    p.add_argument("--level", type=int, metavar="L", help="zlib level 0..9 of the PNGs")
    p.add_argument("--components", type=int, metavar="K", help="gmm: most Gaussians per pixel")
    p.add_argument("--sigma", type=_sigma, metavar="S|auto", help="gmm-fixed: sigma in bins")
    p.add_argument("--iterations", type=int, metavar="I", help="gmm: k-means iterations")
    p.add_argument("--bits", type=int, metavar="B", help="gmm, kde: 8 or 16-bit parameters")
    p.add_argument("--estimates", type=int, metavar="M", help="kde: number of estimates")
    p.add_argument("--bandwidth", type=float, metavar="H", help="kde: kernel bandwidth in bins")
    p.add_argument("--step", type=float, metavar="S",
                   help="png16-log: quantisation step in ln(value)")
    p.set_defaults(run=_run)
