"""The fixed names and rules of the RAF store, format versions 1 and 2 (``docs/format.md``).

Reader and writer both take every file name, version number and expected array shape from
here, so the two cannot drift apart, and both validate metadata with the same functions, so a
store the writer accepts is one the reader accepts.
"""

import math
import numbers

from . import options
from .errors import RafError

STORE_FORMAT = "raf-store"
ENTRY_FORMAT = "raf-entry"
#: Version of ``raf.json`` (unchanged by the compact encodings) and of a float32 entry.
FORMAT_VERSION = 1
#: Version of an entry whose payloads use another encoding (``raf.encodings``). A float32 entry
#: keeps version 1, so every reader written for version 1 still reads it.
ENCODED_VERSION = 2
INDEX_VERSIONS = (1,)
ENTRY_VERSIONS = (1, 2)
INDEX_FILE = "raf.json"
META_FILE = "meta.json"
ROW_ORDER = "top_to_bottom"
ENCODING = "float32"
#: The Cinema (spec D) index written beside ``raf.json``.
CINEMA_FILE = "data.csv"
DTYPE = "<f4"
MAX_BINS = options.MAX_BINS  # the options table (raf/options.json)
#: Limits of the reader contract (docs/format.md, "Limits"; values from the options table): the
#: largest image side, and the most values one array may hold (2^31 float32 values, 8 GiB; the
#: generator's output bound).
MAX_SIDE = options.LIMITS["store_side"]["max"]
MAX_VALUES = options.LIMITS["store_values"]["max"]
#: No deflate stream expands more than 1032-fold, so a PNG whose header claims more image bytes
#: than 1032 times its own size cannot be valid: it is refused before anything is allocated.
PNG_MAX_RATIO = 1032

#: Payload name -> file name, in the order they are listed in ``meta.json``.
PAYLOAD_FILES = {
    "attenuation": "attenuation.f32",
    "transmittance": "transmittance.f32",
    "depth_moment": "depth_moment.f32",
    "optical_depth": "optical_depth.f32",
    "optical_depth_moment1": "optical_depth_moment1.f32",
    "optical_depth_moment2": "optical_depth_moment2.f32",
}
REQUIRED_PAYLOADS = ("attenuation", "transmittance")
#: The optional channels an entry's ``channels`` list may name, and the arrays each one adds.
#: ``optical_depth_moments`` (the per-bin moments M1, M2 of the position of the optical depth,
#: ``docs/format.md``) comes only with ``optical_depth``.
CHANNEL_ARRAYS = {
    "depth_moment": ("depth_moment",),
    "optical_depth": ("optical_depth",),
    "optical_depth_moments": ("optical_depth_moment1", "optical_depth_moment2"),
}
CHANNELS = tuple(CHANNEL_ARRAYS)
#: The optional arrays, in the order of PAYLOAD_FILES.
OPTIONAL_PAYLOADS = tuple(n for c in CHANNELS for n in CHANNEL_ARRAYS[c])
#: The channel of each optional array.
CHANNEL_OF = {n: c for c, names in CHANNEL_ARRAYS.items() for n in names}
#: Arrays that may hold +inf (where a sample is opaque, alpha = 1: Tau and its moments).
POSINF_PAYLOADS = ("optical_depth", "optical_depth_moment1", "optical_depth_moment2")
#: The meta.json key of the view depth the moments' positions are measured from.
MOMENT_ORIGIN = "moment_origin"


def payload_names(channels):
    """The arrays of an entry (or layer) with optional ``channels``, in the order of
    PAYLOAD_FILES."""
    wanted = set(REQUIRED_PAYLOADS) | {n for c in channels for n in CHANNEL_ARRAYS[c]}
    return tuple(n for n in PAYLOAD_FILES if n in wanted)

GROUND_TRUTH_FILES = {
    "rgb": "ground_truth_rgb.f32",
    "transmittance": "ground_truth_transmittance.f32",
}
GROUND_TRUTH_PNG = "ground_truth.png"
#: The small image of an entry without a ground-truth PNG that data.csv lists (Cinema viewers).
PREVIEW_PNG = "preview.png"


def entry_dirname(time_step, view):
    """Directory name of an entry; readers use the index's ``path`` instead of rebuilding it."""
    return "t%06d_v%03d" % (time_step, view)


def payload_shape(name, width, height, bins):
    """Expected shape of payload ``name`` for a ``width`` x ``height`` image of ``bins`` bins."""
    return (height, width) if name == "transmittance" else (height, width, bins)


def ground_truth_shape(name, width, height):
    """Expected shape of ground-truth array ``name`` (``rgb`` or ``transmittance``)."""
    return (height, width, 3) if name == "rgb" else (height, width)


def check_format(doc, expected_format, where, versions=INDEX_VERSIONS):
    """Refuse a document that is not ``expected_format`` at a version in ``versions``; return
    the version."""
    got = doc.get("format")
    if got != expected_format:
        raise RafError("%s: 'format' must be %r, got %r" % (where, expected_format, got))
    version = doc.get("format_version")
    if not is_int(version):
        raise RafError("%s: 'format_version' must be an integer, got %r" % (where, version))
    if version not in versions:
        raise RafError(
            "%s: format_version %d is not supported; this raf package reads version%s %s%s"
            % (where, version, "s" if len(versions) > 1 else "",
               " and ".join(map(str, versions)),
               " (upgrade the raf package)" if version > max(versions) else ""))
    return version


def require_keys(doc, keys, where):
    """Raise naming every key of ``keys`` missing from ``doc``."""
    missing = [k for k in keys if k not in doc]
    if missing:
        raise RafError("%s: missing required key%s %s"
                       % (where, "s" if len(missing) > 1 else "", ", ".join(map(repr, missing))))


def is_int(value):
    """True for an integer, numpy's included (``bool`` is an ``int`` in Python but not in JSON)."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_number(value):
    """True for a finite real number, numpy's included, ``bool`` excluded."""
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value))


def _short(value):
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def plain_relative(value, key, where):
    """A path inside the directory: relative, components separated by ``/``, none empty, ``.``
    or ``..``, no backslash or NUL; so a store cannot point outside, and the C++ reader, which
    does not normalise paths, reads the same file (``docs/format.md``)."""
    if not isinstance(value, str) or not value:
        raise RafError("%s: %r must be a non-empty string, got %s" % (where, key, _short(value)))
    if ("\\" in value or "\0" in value
            or any(p in ("", ".", "..") for p in value.split("/"))):
        raise RafError("%s: %r must be a relative path inside the directory, got %s"
                       % (where, key, _short(value)))
    return value


def check_int(value, key, where, minimum=0, maximum=None):
    """Return ``value`` if it is an integer in ``[minimum, maximum]``, else raise naming ``key``."""
    if not is_int(value) or value < minimum or (maximum is not None and value > maximum):
        bound = ">= %d" % minimum if maximum is None else "in %d..%d" % (minimum, maximum)
        raise RafError("%s: %r must be an integer %s, got %r" % (where, key, bound, value))
    return value


def check_range(rng, key, where):
    """Validate a bin range [s0, s1] with finite s0 < s1; return it as a tuple of floats."""
    if (not isinstance(rng, (list, tuple)) or len(rng) != 2
            or not all(is_number(v) for v in rng) or not rng[0] < rng[1]):
        raise RafError("%s: %r must be [s0, s1] with finite s0 < s1, got %r" % (where, key, rng))
    return float(rng[0]), float(rng[1])


def check_geometry(meta, where):
    """Validate ``size``, ``bins`` and ``range`` of an entry; return ``(W, H, N, (s0, s1))``."""
    size = meta.get("size")
    if (not isinstance(size, (list, tuple)) or len(size) != 2
            or not all(is_int(v) and 0 < v <= MAX_SIDE for v in size)):
        raise RafError("%s: 'size' must be [W, H] with integers in 1..%d, got %s"
                       % (where, MAX_SIDE, _short(size)))
    bins = check_int(meta.get("bins"), "bins", where, 1, MAX_BINS)
    values = size[0] * size[1] * bins
    if values > MAX_VALUES:
        raise RafError("%s: 'size' %dx%d with %d bins makes %d values per array, more than the "
                       "%d a store may hold" % (where, size[0], size[1], bins, values, MAX_VALUES))
    rng = check_range(meta.get("range"), "range", where)
    return size[0], size[1], bins, rng


def check_point_list(points, labels, key, where):
    """Validate control points named by ``labels`` (e.g. ``("v", "a")``): finite numbers, sorted
    by the first, every other value in [0, 1]. Return them as lists of floats.

    Errors name the first offending point, so a 256-point colour map is not printed whole.
    """
    form = "[%s]" % ", ".join(labels)
    if not isinstance(points, (list, tuple)):
        raise RafError("%s: %r must be a list of %s points, got %r" % (where, key, form, points))
    for i, p in enumerate(points):
        if not (isinstance(p, (list, tuple)) and len(p) == len(labels)
                and all(is_number(v) for v in p)):
            raise RafError("%s: %r point %d must be %s of finite numbers, got %r"
                           % (where, key, i, form, p))
        if not all(0.0 <= v <= 1.0 for v in p[1:]):
            raise RafError("%s: %r point %d: %s must lie in [0, 1], got %r"
                           % (where, key, i, ", ".join(labels[1:]), p))
        if i and p[0] < points[i - 1][0]:
            raise RafError("%s: %r is not sorted by %s: point %d has %r after %r"
                           % (where, key, labels[0], i, p[0], points[i - 1][0]))
    return [[float(v) for v in p] for p in points]


def check_color(value, key, where):
    """Validate an RGB triple in [0, 1]; return it as a tuple of floats."""
    if (not isinstance(value, (list, tuple)) or len(value) != 3
            or not all(is_number(v) and 0.0 <= v <= 1.0 for v in value)):
        raise RafError("%s: %r must be [r, g, b] with values in [0, 1], got %r"
                       % (where, key, value))
    return tuple(float(v) for v in value)


def check_channels(channels, where):
    """Validate the ``channels`` list (each of ``CHANNELS`` at most once); return it as a tuple."""
    if (not isinstance(channels, (list, tuple)) or not all(isinstance(c, str) for c in channels)
            or not set(channels) <= set(CHANNELS)
            or len(set(channels)) != len(channels)):
        raise RafError("%s: 'channels' must be a list of distinct names among %s, got %r"
                       % (where, ", ".join(CHANNELS), channels))
    if "optical_depth_moments" in channels and "optical_depth" not in channels:
        raise RafError("%s: 'channels' lists optical_depth_moments without optical_depth (the "
                       "moments are of the optical depth), got %r" % (where, channels))
    return tuple(channels)


def check_vector(value, key, where, length=3):
    """Validate a list of ``length`` finite numbers; return it as a list of floats."""
    if (not isinstance(value, (list, tuple)) or len(value) != length
            or not all(is_number(v) for v in value)):
        raise RafError("%s: %r must be %d finite numbers, got %r" % (where, key, length, value))
    return [float(v) for v in value]


def check_positive(value, key, where):
    """Validate a finite number > 0; return it as a float."""
    if not is_number(value) or not value > 0:
        raise RafError("%s: %r must be a finite number > 0, got %r" % (where, key, value))
    return float(value)


def check_camera(camera, where):
    """Validate the ``camera`` object of an entry (the VTK camera fields of the contract)."""
    key = "camera"
    if not isinstance(camera, dict):
        raise RafError("%s: %r must be an object, got %r" % (where, key, camera))
    require_keys(camera, ("position", "focal_point", "view_up", "view_angle",
                          "parallel_projection", "parallel_scale"), "%s: camera" % where)
    for name in ("position", "focal_point", "view_up"):
        check_vector(camera[name], "camera.%s" % name, where)
    parallel = camera["parallel_projection"]
    if not isinstance(parallel, bool):
        raise RafError("%s: 'camera.parallel_projection' must be true or false, got %r"
                       % (where, parallel))
    # Only the field the projection uses is constrained; the other is any finite number, as VTK
    # keeps both whatever the projection.
    angle, scale = camera["view_angle"], camera["parallel_scale"]
    if not is_number(angle) or (not parallel and not 0 < angle < 180):
        raise RafError("%s: 'camera.view_angle' must be a number of degrees in (0, 180), got %r"
                       % (where, angle))
    if parallel:
        check_positive(scale, "camera.parallel_scale", where)
    elif not is_number(scale):
        raise RafError("%s: 'camera.parallel_scale' must be a finite number, got %r"
                       % (where, scale))


def check_component(value, where):
    """Validate ``component``: a component index >= 0 or ``"magnitude"``."""
    if value != "magnitude" and not (is_int(value) and value >= 0):
        raise RafError("%s: 'component' must be an integer >= 0 or \"magnitude\", got %r"
                       % (where, value))
