"""``python -m raf plot STORE --pixel X Y``: the RAF histogram of one pixel, as a PNG.

Bars of F(k) in the bin colours, the mean depth D/F of each bin when the store has it, and
the opacity function the RAF was computed with under it (see :mod:`raf.plotting`).
"""

from .. import store as _store
from .. import argtypes
from ..plotting import check_pixel, pixel_figure, save
from ..tf import colormap_names


def run(args):
    entry = _store.select_entry(_store.open(args.store), args.time_step, args.view)
    x, y = args.pixel
    check_pixel(entry, x, y)
    colors = args.tf if args.tf is not None else args.colormap
    out = args.output or "pixel_%d_%d.png" % (x, y)
    save(pixel_figure(entry, x, y, colors), out)
    print("wrote %s" % out)


def register(subparsers):

    p = subparsers.add_parser("plot", help="draw the RAF histogram of a pixel",
                              description=__doc__.split("\n\n", 1)[1].strip())
    p.add_argument("store", metavar="STORE", help="store or entry directory")
    p.add_argument("--pixel", nargs=2, type=argtypes.nonnegative_int, required=True,
                   metavar=("X", "Y"),
                   help="pixel column and row (row 0 at the top)")
    c = p.add_mutually_exclusive_group()
    c.add_argument("--colormap", default="viridis", metavar="NAME",
                   help="colour map of the bars (default viridis): %s" % ", ".join(colormap_names()))
    c.add_argument("--tf", metavar="TF.json", help="colour preset file for the bars")
    p.add_argument("--time-step", type=argtypes.nonnegative_int, metavar="T")
    p.add_argument("--view", type=argtypes.nonnegative_int, metavar="V")
    p.add_argument("-o", "--output", metavar="PLOT.png", help="default: pixel_X_Y.png")
    p.set_defaults(run=run)
