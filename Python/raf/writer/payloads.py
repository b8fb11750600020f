"""Validation of the arrays given to the writer: shape, dtype and finite values.

Everything is checked before anything is created, so a bad call leaves no trace on disk.
"""

from collections.abc import Mapping

import numpy as np

from .. import layout
from ..errors import RafError

#: Rows per block when scanning a payload for non-finite values, to bound scratch memory.
ROWS = 64


def payload(value, name, where, shape=None, ndim=None):
    """``value`` as a C-contiguous little-endian float32 array, shape-checked."""
    if value is None:
        raise RafError("%s: %r is required" % (where, name))
    a = np.asarray(value)
    if a.dtype.kind not in "fiu":
        raise RafError("%s: %r must hold real numbers, got dtype %s" % (where, name, a.dtype))
    if ndim is not None and a.ndim != ndim:
        raise RafError("%s: %r must have %d dimensions, got shape %r"
                       % (where, name, ndim, a.shape))
    if shape is not None and a.shape != tuple(shape):
        raise RafError("%s: %r must have shape %r (from attenuation's (H, W, N)), got %r"
                       % (where, name, tuple(shape), a.shape))
    if any(n == 0 for n in a.shape):
        raise RafError("%s: %r is empty (shape %r)" % (where, name, a.shape))
    with np.errstate(over="ignore"):
        return np.ascontiguousarray(a, dtype=layout.DTYPE)


def check_values(a, name, where, allow_posinf=False):
    """Refuse NaN and infinities (``+inf`` is allowed in optical depth: opacity 1, item 3)."""
    flat = a.reshape(a.shape[0], -1)
    for start in range(0, flat.shape[0], ROWS):
        block = flat[start:start + ROWS]
        bad = ~np.isfinite(block)
        if allow_posinf:
            bad &= ~np.isposinf(block)
        if bad.any():
            row = start + int(np.argmax(bad.any(axis=1)))
            raise RafError("%s: %r holds %s (first in row %d)"
                           % (where, name, "NaN or -inf" if allow_posinf
                              else "NaN, infinity or values beyond float32's range", row))


def field(obj, key, default=None):
    """``obj[key]`` for a mapping, ``obj.key`` otherwise (a :class:`raf.GroundTruth`, say)."""
    if isinstance(obj, Mapping):
        return obj.get(key, default)
    return getattr(obj, key, default)

