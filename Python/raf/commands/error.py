"""``python -m raf error``: error figures of a reconstruction against ground truth.

    python -m raf error STORE [--colormap NAME | --tf TF.json] [--opacity-scale S|S0,S1,...]
                              [--opacity TF.json] [--method M|all] [--heatmap H.png] [-o OUT.png]
    python -m raf error STORE REFERENCE.png|REFERENCE_STORE ...
    python -m raf error IMAGE.png REFERENCE.png|REFERENCE_STORE [--heatmap H.png]

With a store, the image is reconstructed from the RAF alone; by default with everything the
entry's ground truth was rendered with (its colours at the bin centres, the opacity
modulation from its opacity function and factors, its background), so that the figures say
how far "recolour and re-opacify from the RAF" is from DVR; any of these can be overridden.
The reference is the entry's stored ground truth unless another image or store is named. The
figures are the contract's (section 10): mean absolute difference on 8-bit RGB (the paper's
"avg. pixel difference"), maximum difference, PSNR. ``--method all`` prints one line per
method the entry supports.
"""

import argparse
import json
import math
import os

from .. import store as _store
from ..accuracy import ground_truth_error, truth_settings
from ..compare import difference, error_figures, heatmap
from ..errors import RafError
from .. import argtypes
from ..image import to_uint8
from ..modulation import METHODS, best_method, channels_of, check_method
from ..png import read_png, write_png
from ..tf import colormap_names

_STORE_HELP = "store or entry directory (reconstructed from its RAF), or a PNG image"


def _is_png(path):
    return str(path).lower().endswith(".png") and os.path.isfile(path)


def _reference_image(path, args, background):
    """A reference named on the command line: a PNG, or a store's ground truth composited over
    ``background`` (None: the background it was rendered with)."""
    if _is_png(path):
        return read_png(path)
    ref = _store.select_entry(_store.open(path), args.time_step, args.view)
    if ref.ground_truth is None:
        raise RafError("%s: the reference entry has no ground truth" % path)
    return ref.ground_truth.composite(background)  # None: the stored background


def _print(figures, label, as_json, extra=None):
    if as_json:
        doc = {k: v for k, v in figures.items() if k not in ("image", "difference")}
        doc.update(extra or {})
        if math.isinf(doc["psnr"]):
            doc["psnr"] = None
        return doc
    psnr = figures["psnr"]
    print("%-11s mean_abs %.6f  max_abs %3d  psnr %s"
          % (label, figures["mean_abs"], figures["max_abs"],
             "inf" if math.isinf(psnr) else "%.4f dB" % psnr))
    return None


def run(args):
    if args.opacity is not None and args.opacity_scale is not None:
        raise RafError("give --opacity-scale or --opacity, not both")
    if args.method == "all" and (args.output or args.heatmap):
        raise RafError("--method all compares every method: -o and --heatmap need one method")
    if _is_png(args.source):
        if args.reference is None:
            raise RafError("%s is an image: name the reference image or store to compare with"
                           % args.source)
        for flag, value in (("--colormap", args.colormap), ("--tf", args.tf),
                            ("--opacity-scale", args.opacity_scale), ("--opacity", args.opacity)):
            if value is not None:
                raise RafError("%s applies to a store, not to the image %s" % (flag, args.source))
        ref = _reference_image(args.reference, args,
                               None if args.background is None else tuple(args.background))
        diff = difference(read_png(args.source), ref)
        figures = error_figures(diff)
        doc = _print(figures, "image", args.json)
        if args.heatmap:
            write_png(args.heatmap, heatmap(diff, vmax=args.heatmap_max))
        if doc is not None:
            print(json.dumps(dict(doc, source=args.source, reference=args.reference), indent=2))
        return

    entry = _store.select_entry(_store.open(args.source), args.time_step, args.view)
    has_truth = entry.ground_truth is not None
    if not has_truth and args.reference is None:
        raise RafError("%s: the entry has no ground truth; name a reference image or store, or "
                       "generate one with raf_generate.py --ground-truth TF.json" % entry.path)
    colors = args.tf if args.tf is not None else args.colormap
    if colors is None and not has_truth:
        raise RafError("--colormap or --tf is needed: %s has no ground truth colours"
                       % entry.path)
    t_background = truth_settings(entry)[2] if has_truth else (0.0, 0.0, 0.0)
    background = tuple(args.background) if args.background else t_background
    scale = "truth"
    if args.opacity is not None:
        scale = args.opacity
    elif args.opacity_scale is not None:
        scale = args.opacity_scale
    reference = (None if args.reference is None
                 else _reference_image(args.reference, args, background))
    held = channels_of(entry)
    methods = ([m for m in METHODS if all(c in held for c in METHODS[m][1])]
               if args.method == "all" else [check_method(args.method, held)])
    docs = []
    for method in methods:
        figures = ground_truth_error(entry, colors=colors, opacity_scale=scale, method=method,
                                     background=background, reference=reference)
        label = figures["method"] or "unmodulated"
        doc = _print(figures, label, args.json)
        if doc is not None:
            docs.append(doc)
        if figures["method"] is None:
            break  # no modulation: every method gives the same image
    if args.heatmap:
        write_png(args.heatmap, heatmap(figures["difference"], vmax=args.heatmap_max))
    if args.output:
        write_png(args.output, to_uint8(figures["image"], "reconstruction"))
    if args.json:
        out = {"source": str(entry.path), "reference": args.reference or "ground truth",
               "best_method": best_method(channels_of(entry)), "results": docs}
        print(json.dumps(out, indent=2))


def register(subparsers):

    p = subparsers.add_parser(
        "error", help="error figures of a reconstruction (colour and opacity changes) against "
                      "ground truth",
        description=__doc__.split("\n\n", 1)[1].strip("\n"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Methods: " + "; ".join("%s: %s (needs %s)" % (m, spec[3],
                                                               ", ".join(spec[1]) or "F, T")
                                       for m, spec in METHODS.items()))
    p.add_argument("source", metavar="SOURCE", help=_STORE_HELP)
    p.add_argument("reference", metavar="REFERENCE", nargs="?",
                   help="PNG or store whose ground truth is the reference (default: SOURCE's "
                        "own ground truth)")
    colors = p.add_mutually_exclusive_group()
    colors.add_argument("--tf", metavar="TF.json", help="colour preset (default: the ground "
                                                         "truth's colours)")
    colors.add_argument("--colormap", metavar="NAME",
                        help="named colour map, one of: %s" % ", ".join(colormap_names()))
    p.add_argument("--opacity-scale", type=argtypes.factors, metavar="S|S0,S1,...",
                   help="opacity factors, one for all bins or one per bin (default: the "
                        "modulation the ground truth was rendered with)")
    p.add_argument("--opacity", metavar="TF.json",
                   help="new opacity function (preset 'Points'); factors are derived from it")
    p.add_argument("--method", default="auto", metavar="M",
                   help="modulation method: auto (default: the best the entry holds), %s, or all"
                        % ", ".join(METHODS))
    p.add_argument("--background", nargs=3, type=argtypes.unit, metavar=("R", "G", "B"),
                   help="background (default: the ground truth's)")
    p.add_argument("--time-step", type=argtypes.nonnegative_int, metavar="T")
    p.add_argument("--view", type=argtypes.nonnegative_int, metavar="V")
    p.add_argument("--heatmap", metavar="H.png", help="write a heat map of the difference")
    p.add_argument("--heatmap-max", type=argtypes.positive, metavar="V",
                   help="difference shown brightest (default: the largest)")
    p.add_argument("-o", "--output", metavar="OUT.png", help="also write the reconstruction")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.set_defaults(run=run)
