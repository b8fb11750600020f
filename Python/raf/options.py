"""The project's table of limits and encodings (``options.json`` beside this file), the one
place they are written: the C++ libraries are generated from the same file at build time.

``LIMITS[name]`` is a dict with ``min``/``max`` (where they apply) and ``doc``; ``ENCODINGS`` the
encoding names in their documented order, ``DEFAULT_ENCODING`` the one writers use unless told.
"""

import json
from pathlib import Path

TABLE = json.loads((Path(__file__).resolve().parent / "options.json").read_text())
LIMITS = TABLE["limits"]
ENCODINGS = tuple(TABLE["encodings"]["names"])
DEFAULT_ENCODING = TABLE["encodings"]["default"]

MAX_BINS = LIMITS["bins"]["max"]
MAX_IMAGE_SIDE = LIMITS["image_side"]["max"]
MAX_OUTPUT_BYTES = LIMITS["output_bytes"]["max"]
