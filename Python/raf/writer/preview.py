"""``preview.png``: a small image of an entry without a ground-truth image, so that every row of
``data.csv`` (the Cinema index) shows a picture (``docs/format.md``, "data.csv").

The preview is the unmodulated reconstruction ``sum_k C(k) F(k) + T B`` with the default colour
map (:data:`COLORMAP`, sampled at the bin centres as :func:`raf.reconstruct` samples a named
map) over a black background, reduced by the integer factor ``f = ceil(max(W, H) / MAX_SIDE)``
with a box filter: preview pixel (i, j) is the mean over the image pixels (x, y) with
``x // f = i`` and ``y // f = j`` (the blocks of the last row and column may be smaller), so the
preview is ``ceil(W / f)`` x ``ceil(H / f)`` pixels, then rounded to 8 bits as every image of
the package is (``round(clamp(c, 0, 1) * 255)``, halves up). The C++ writer
(``Library/Store/rafPreview.cxx``) computes the same image from the same numbers.
"""

import math

import numpy as np

from ..image import to_uint8
from ..png import encode_png
from ..tf import sample_colors

#: The longest side of a preview, in pixels.
MAX_SIDE = 256
#: The colour map of the previews (a name of ``raf/colormaps.json``).
COLORMAP = "viridis"
#: Their background.
BACKGROUND = (0.0, 0.0, 0.0)


def factor(width, height):
    """The reduction factor of a ``width`` x ``height`` entry's preview (1 for small ones)."""
    return max(1, math.ceil(max(width, height) / MAX_SIDE))


def box_reduce(image, f):
    """The mean of ``image`` (H, W, C) over blocks of f x f pixels (smaller at the far edges)."""
    if f == 1:
        return image
    height, width = image.shape[:2]
    rows, cols = np.arange(0, height, f), np.arange(0, width, f)
    sums = np.add.reduceat(np.add.reduceat(image, rows, axis=0), cols, axis=1)
    counts = (np.minimum(rows + f, height) - rows)[:, None] * (np.minimum(cols + f, width)
                                                              - cols)[None, :]
    return sums / counts[..., None]


def preview_image(attenuation, transmittance):
    """The 8-bit RGB preview (h, w, 3) of an entry's F (H, W, N) and T (H, W)."""
    F = np.asarray(attenuation)
    height, width, bins = F.shape
    colours = sample_colors(COLORMAP, bins, (0.0, 1.0))
    image = (F.reshape(-1, bins).astype(np.float64) @ colours).reshape(height, width, 3)
    image += np.asarray(transmittance, np.float64)[..., None] * np.asarray(BACKGROUND)
    return to_uint8(box_reduce(image, factor(width, height)))


def preview_png(attenuation, transmittance):
    """The bytes of ``preview.png`` for an entry's F and T."""
    return encode_png(preview_image(attenuation, transmittance), level=9)
