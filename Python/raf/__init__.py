"""RAF: ray attenuation functions, read, written, recoloured and compared with numpy alone.

A RAF stores, for every pixel of an image, how much light each of N bins of a scalar range
contributed (``docs/format.md``, ``raf-conventions.md``); recolouring it is then a small matrix
product, without the volume. This package is the Python side of the project: it runs in a plain
Python 3 with numpy, and inside ``pvpython``/``pvbatch``.

Reading::

    r = raf.open("out.raf")                  # a Store (or an Entry, given an entry directory)
    e = r.entry(time_step=0, view=0)         # or use r directly if it holds one entry
    img = raf.reconstruct(e, "viridis", background=(1, 1, 1))
    raf.write_png("out.png", img)

Writing: :func:`write_store`, :class:`StoreWriter` and :func:`append_entry` all take entries
as :class:`EntryData` (or its keyword fields), each in any of the ``ENCODINGS`` (float32,
png16, png8, gmm, gmm-fixed, kde: ``encoding=...``); :func:`encode` rewrites a store in
another encoding, and :func:`open` reads every one of them transparently. Images: :func:`read_png`, :func:`write_png`,
:func:`compare_images`, :func:`heatmap`. Command line: ``python -m raf --help``.
"""

from .compare import compare_images, difference, error_figures, heatmap
from .errors import RafError
from .image import to_rgb8, to_uint8
from .layout import FORMAT_VERSION
from .png import encode_png, read_png, write_png
from .reconstruction import composite, reconstruct
from .store import Entry, GroundTruth, Store, open  # noqa: A004 - raf.open is the reader
from .tf import (TransferFunction, bin_centers, bin_edges, color_function, colormap,
                 colormap_names, load_transfer_function, opacity_function, sample_colors)
from .version import __version__
from .writer import (EntryData, StoreWriter, append_entry, encode, entry_data,
                     write_store)
from .encodings import ENCODINGS
from .accuracy import ground_truth_error
from .modulation import METHODS, method_names, opacity_scale_from_opacity

# ``open`` is left out so that ``from raf import *`` does not shadow the built-in.
__all__ = [
    "RafError", "FORMAT_VERSION", "__version__",
    "Store", "Entry", "GroundTruth",
    "EntryData", "StoreWriter", "write_store", "append_entry", "entry_data",
    "encode", "ENCODINGS",
    "reconstruct", "composite",
    "TransferFunction", "load_transfer_function", "colormap", "colormap_names",
    "sample_colors", "bin_centers", "bin_edges", "color_function", "opacity_function",
    "read_png", "write_png", "encode_png", "to_uint8", "to_rgb8",
    "compare_images", "difference", "error_figures", "heatmap",
    "ground_truth_error", "METHODS", "method_names", "opacity_scale_from_opacity",
]
