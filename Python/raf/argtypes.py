"""Argument types shared by the ``python -m raf`` commands (``raf.cli`` and ``raf.commands.*``).

Each parses one command-line value or raises ``argparse.ArgumentTypeError`` with a message that
names it; checks that need the store (bin counts, factor ranges) stay with the library, so a
command and the library refuse the same input with the same words.
"""

import argparse
import math


def factors(text):
    """``S`` or ``S0,S1,...`` as floats (one factor, or one per bin; the library checks them
    against the bins and that they are finite and >= 0)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not a number or a comma list of numbers"
                                         % text) from None
    return values[0] if len(values) == 1 else values


def positive(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not a number" % text) from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError("%r must be a finite number > 0" % text)
    return value


def unit(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not a number" % text) from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError("%r must lie in [0, 1]" % text)
    return value


def nonnegative_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError("%r is not an integer" % text) from None
    if value < 0:
        raise argparse.ArgumentTypeError("%r must be >= 0" % text)
    return value
