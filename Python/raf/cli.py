"""The command line: ``python -m raf info | recolor | compare``.

Scripts and CTest call it, so its behaviour is fixed: results go to stdout, every error is one
message on stderr that names the input at fault, and the exit code is 0 on success and 2 on any
error (bad arguments included, as ``argparse`` does). Inputs are validated and results computed
before any output file is touched, and files are written atomically, so a failed command writes
nothing.
"""

import argparse
import importlib
import json
import math
import pkgutil
import sys

from . import store as _store
from . import argtypes, layout, options
from .compare import difference, error_figures, heatmap
from .errors import RafError
from .image import to_uint8
from .png import write_png
from .reconstruction import reconstruct
from .tf import colormap_names
from .version import __version__

EXIT_OK = 0
EXIT_ERROR = 2
_STORE_HELP = "store or entry directory, raf.json or meta.json"


def _check_arrays(r):
    """Decode every array (depth layers and ground truth included) of every entry of ``r``;
    return how many."""
    entries = r.entries if isinstance(r, _store.Store) else [r]
    count = 0
    for e in entries:
        for source in [e] + list(e.layers):  # the entry's arrays, then each depth layer's
            for name in layout.PAYLOAD_FILES:
                count += getattr(source, name) is not None
        if e.ground_truth is not None:
            e.ground_truth.rgb, e.ground_truth.transmittance  # noqa: B018 - decodes them
            count += 2
    return count


def _info(args):
    r = _store.open(args.store)
    if isinstance(r, _store.Store):
        doc = {"path": str(r.path), "index": r.index, "entries": [e.meta for e in r.entries]}
    else:
        doc = {"path": str(r.path), "index": None, "entries": [r.meta]}
    if args.check:
        doc["check"] = {"arrays_decoded": _check_arrays(r), **_partials(r, args.remove_stale)}
    print(json.dumps(doc, indent=2))


def _partials(r, remove):
    """The partial directories of unfinished writes beside the store and inside it."""
    from . import partials
    places = [(r.path.parent, r.path.name)] + ([(r.path, None)]
                                               if isinstance(r, _store.Store) else [])
    found = [(str(p), st) for d, n in places for p, st in partials.find(d, n)]
    removed = [str(p) for d, n in places for p in partials.remove_stale(d, n)] if remove else []
    for path, st in found:
        print("raf info: %s: partial write of a %s writer%s" % (
            path, {"stale": "dead", "live": "running", "foreign": "another host's"}[st],
            " (removed)" if path in removed else
            " (remove it with --remove-stale)" if st == "stale" else ""), file=sys.stderr)
    return {"partials": [{"path": p, "state": st} for p, st in found], "removed": removed}


def _recolor(args):
    entry = _store.select_entry(_store.open(args.store), args.time_step, args.view)
    colors = args.tf if args.tf is not None else args.colormap
    scale = args.opacity if args.opacity is not None else args.opacity_scale
    image = reconstruct(entry, colors, background=args.background, opacity_scale=scale,
                        method=args.method, tf_range=args.tf_range)
    write_png(args.output, to_uint8(image, "reconstruction"))


def _compare(args):
    diff = difference(args.a, args.b)
    figures = error_figures(diff)
    if args.heatmap is not None:
        write_png(args.heatmap, heatmap(diff, vmax=args.heatmap_max))
    if args.json:
        doc = dict(figures, a=args.a, b=args.b, identical=figures["max_abs"] == 0)
        if math.isinf(doc["psnr"]):
            doc["psnr"] = None  # strict JSON has no infinity; "identical" says why
        print(json.dumps(doc, indent=2))
    else:
        psnr = figures["psnr"]
        print("mean_abs %.6f" % figures["mean_abs"])
        print("max_abs  %d" % figures["max_abs"])
        print("psnr     %s" % ("inf" if math.isinf(psnr) else "%.4f dB" % psnr))


class OneLineParser(argparse.ArgumentParser):
    """argparse, with a usage error as one line and a hint instead of the whole usage text
    (the sub-command parsers are of this class too)."""

    def error(self, message):
        sys.stderr.write("%s: error: %s (see %s --help)\n" % (self.prog, message, self.prog))
        sys.exit(EXIT_ERROR)


def parser():
    """The argument parser (exposed for documentation tools and tests)."""
    p = OneLineParser(
        prog="python -m raf",
        description="Inspect, recolour and compare ray attenuation function (RAF) stores.",
        epilog="Exit status: 0 on success, 2 on any error (nothing is written then).")
    p.add_argument("--version", action="version", version="raf %s" % __version__)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    info = sub.add_parser("info", help="print the metadata of a store or entry as JSON",
                          description="Print the store index and every entry's meta.json as one "
                                      "JSON document {path, index, entries}.")
    info.add_argument("store", metavar="STORE", help=_STORE_HELP)
    info.add_argument("--check", action="store_true",
                      help="also decode every array of every entry (a full validation; "
                           "the exit status says whether the store reads cleanly), and "
                           "report partial writes left beside or inside it")
    info.add_argument("--remove-stale", action="store_true",
                      help="with --check: remove the partial writes of dead writers")
    info.set_defaults(run=_info)

    rec = sub.add_parser("recolor", help="reconstruct an image with new colours",
                         description="I = sum_k C(k) F(k) + T B with the colours C sampled at the "
                                     "bin centres, written as an 8-bit RGB PNG.")
    rec.add_argument("store", metavar="STORE", help=_STORE_HELP)
    colors = rec.add_mutually_exclusive_group(required=True)
    colors.add_argument("--tf", metavar="TF.json",
                        help="ParaView colour preset (RGBPoints in data units)")
    colors.add_argument("--colormap", metavar="NAME",
                        help="named colour map, rescaled to the store's range; one of: %s"
                             % ", ".join(colormap_names()))
    rec.add_argument("--background", nargs=3, type=argtypes.unit, metavar=("R", "G", "B"),
                     default=tuple(options.default("background")),
                     help="background colour in [0, 1] (default: black)")
    rec.add_argument("--time-step", type=argtypes.nonnegative_int, metavar="T",
                     help="time step of the entry (needed when the store has several)")
    rec.add_argument("--view", type=argtypes.nonnegative_int, metavar="V",
                     help="view of the entry (needed when the store has several)")
    scale = rec.add_mutually_exclusive_group()
    scale.add_argument("--opacity-scale", type=argtypes.factors, metavar="S|S0,S1,...",
                       help="opacity modulation: one factor for all bins or one per bin "
                            "(contract section 9)")
    scale.add_argument("--opacity", metavar="TF.json",
                       help="opacity modulation towards a new opacity function (preset Points)")
    rec.add_argument("--method", default="auto",
                     help="modulation method: auto (best the store's channels allow), "
                          "layers, depth or consistent (docs/exploration.md)")
    rec.add_argument("--tf-range", choices=options.KEYS["tf_range"]["choices"],
                     default=options.default("tf_range"),
                     help="preset values (--tf, --opacity): rescaled to the store's bin range as "
                          "ParaView applies presets (bins, the default), or as written (preset)")
    rec.add_argument("-o", "--output", required=True, metavar="OUT.png", help="image to write")
    rec.set_defaults(run=_recolor)

    cmp_ = sub.add_parser("compare", help="error figures between two PNG images",
                          description="Mean and maximum absolute difference on 8-bit RGB (0..255) "
                                      "and PSNR in dB (inf when identical).")
    cmp_.add_argument("a", metavar="A.png")
    cmp_.add_argument("b", metavar="B.png")
    cmp_.add_argument("--heatmap", metavar="H.png",
                      help="also write a heat map of the per-pixel maximum channel difference")
    cmp_.add_argument("--heatmap-max", type=argtypes.positive, metavar="V",
                      help="difference shown brightest in the heat map (default: the largest)")
    cmp_.add_argument("--json", action="store_true", help="print the figures as JSON")
    cmp_.set_defaults(run=_compare)

    from . import commands
    for module in sorted(m.name for m in pkgutil.iter_modules(commands.__path__)):
        importlib.import_module("%s.%s" % (commands.__name__, module)).register(sub)
    return p


def main(argv=None):
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    p = parser()
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:  # argparse: --help / --version (0) or a usage error (2)
        return EXIT_OK if exc.code in (0, None) else EXIT_ERROR
    try:
        args.run(args)
    except (RafError, OSError) as exc:
        print("raf %s: error: %s" % (args.command, exc), file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK
