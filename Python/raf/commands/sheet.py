"""``python -m raf sheet STORE -o sheet.png``: a contact sheet of the per-bin images F(k).

Every bin's attenuation as a small image, labelled with its value range, so one sees where in
the picture each range of values is seen (see :mod:`raf.plotting`).
"""

from .. import store as _store
from .. import argtypes
from ..plotting import save, sheet_figure
from ..tf import colormap_names


def run(args):
    entry = _store.select_entry(_store.open(args.store), args.time_step, args.view)
    colors = args.tf if args.tf is not None else args.colormap
    save(sheet_figure(entry, colors=colors, columns=args.columns, scale=args.scale), args.output)
    print("wrote %s" % args.output)


def register(subparsers):

    p = subparsers.add_parser("sheet", help="contact sheet of the per-bin images",
                              description=__doc__.split("\n\n", 1)[1].strip())
    p.add_argument("store", metavar="STORE", help="store or entry directory")
    p.add_argument("-o", "--output", required=True, metavar="SHEET.png")
    c = p.add_mutually_exclusive_group()
    c.add_argument("--colormap", metavar="NAME",
                   help="tint each bin with its colour (default: gray): %s"
                        % ", ".join(colormap_names()))
    c.add_argument("--tf", metavar="TF.json", help="tint with a colour preset file")
    p.add_argument("--columns", type=int, metavar="C", help="images per row (default: square)")
    p.add_argument("--scale", choices=("global", "bin"), default="global",
                   help="brightness: one maximum for all bins (global) or per bin")
    p.add_argument("--time-step", type=argtypes.nonnegative_int, metavar="T")
    p.add_argument("--view", type=argtypes.nonnegative_int, metavar="V")
    p.set_defaults(run=run)
