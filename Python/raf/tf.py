"""Transfer functions: ParaView preset files, named colour maps, and bin colours.

A RAF is recoloured by giving each bin one colour; :func:`sample_colors` turns whatever the
user has (an explicit table, a preset file exported from ParaView, a colour-map name) into that
table, following ``docs/conventions.md`` item 10: preset points are in data units as written,
named maps are defined on [0, 1] and rescaled to the store's range, and the colour of bin k is
the function at the bin centre ``s0 + (k + 0.5)(s1 - s0)/N``.
"""

import functools
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import colorspace, layout
from .errors import RafError
from .jsonio import read_json

_COLORMAPS = Path(__file__).with_name("colormaps.json")


def bin_centers(bins, rng):
    """Scalar value at the centre of each of ``bins`` uniform bins over ``rng`` = (s0, s1)."""
    bins = layout.check_int(bins, "bins", "bin_centers", 1, layout.MAX_BINS)
    s0, s1 = layout.check_range(tuple(np.ravel(rng).tolist()), "range", "bin_centers")
    return s0 + (np.arange(bins) + 0.5) * ((s1 - s0) / bins)


def bin_edges(bins, rng):
    """The ``bins + 1`` boundaries of uniform bins over ``rng`` = (s0, s1), s0 first, s1 last."""
    bins = layout.check_int(bins, "bins", "bin_edges", 1, layout.MAX_BINS)
    s0, s1 = layout.check_range(tuple(np.ravel(rng).tolist()), "range", "bin_edges")
    edges = s0 + np.arange(bins + 1) * ((s1 - s0) / bins)
    edges[-1] = s1  # exact, whatever the rounding of the step
    return edges


def _points_array(points, width, what):
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[0] == 0 or p.shape[1] < width:
        raise RafError("%s must be a non-empty list of points of %d numbers, got shape %r"
                       % (what, width, p.shape))
    return p


def dense_rgb_points(tf, per_interval=128):
    """(x, r, g, b) points that, interpolated linearly in RGB, give ``tf``'s colours (in its
    colour space) to well within 1/255: ``per_interval`` samples between neighbouring points. For
    a consumer that interpolates in RGB only (a stored ground truth, a VTK function in RGB)."""
    pts = _preset_points(tf)
    if tf.color_space == "RGB" or len(pts) < 2:
        return [tuple(p) for p in pts]
    f = color_function(pts, tf.color_space, tf.hsv_wrap)
    xs = [pts[0][0]]
    for (x0, *_), (x1, *_) in zip(pts[:-1], pts[1:]):
        if x1 > x0:
            xs.extend(x0 + (x1 - x0) * np.arange(1, per_interval + 1) / per_interval)
    xs = np.array(xs)
    xs[-1] = pts[-1][0]
    c = np.clip(f(xs), 0.0, 1.0)
    return [(float(x), float(r), float(g), float(b)) for x, (r, g, b) in zip(xs, c)]


def color_function(rgb_points, color_space="RGB", hsv_wrap=False):
    """Evaluator ``f(values) -> (..., 3)`` through (x, r, g, b) points, constant beyond the first
    and last, interpolated in ``color_space`` (RGB, HSV, Lab or Diverging) between neighbouring
    points as ``vtkColorTransferFunction`` interpolates (``hsv_wrap`` as its HSVWrap; ParaView's
    colour maps have it off)."""
    p = _points_array(rgb_points, 4, "rgb_points")
    space = colorspace.check_space(color_space)
    if space == "RGB":
        def evaluate(values):
            v = np.asarray(values, dtype=np.float64)
            return np.stack([np.interp(v, p[:, 0], p[:, c]) for c in (1, 2, 3)], axis=-1)
        return evaluate

    def evaluate(values):
        v = np.asarray(values, dtype=np.float64)
        flat = v.reshape(-1)
        x = p[:, 0]
        # Segment [i - 1, i] with i the first point at or above v (VTK's search).
        i = np.searchsorted(x, flat, side="left")
        inside = (i > 0) & (i < len(x))
        out = np.empty((flat.size, 3))
        out[i == 0] = p[0, 1:4]
        out[i >= len(x)] = p[-1, 1:4]
        if inside.any():
            j = i[inside]
            x0, x1 = x[j - 1], x[j]
            t = (flat[inside] - x0) / (x1 - x0)
            out[inside] = colorspace.interpolate(space, p[j - 1, 1:4], p[j, 1:4], t, hsv_wrap)
        return out.reshape(v.shape + (3,))
    return evaluate


def opacity_function(points):
    """Evaluator ``a(values)``: piecewise linear through (x, a) points, constant beyond the ends
    (the contract's section 4)."""
    p = _points_array(points, 2, "opacity points")
    return lambda values: np.interp(np.asarray(values, dtype=np.float64), p[:, 0], p[:, 1])


@dataclass
class TransferFunction:
    """A ParaView colour-map preset as read by :func:`load_transfer_function`.

    ``rgb_points`` are (x, r, g, b) and ``opacity_points`` (x, a), each sorted by x, in data
    units, and possibly empty (a preset may hold only one of the two). ``opacity_nodes`` keeps
    the preset's full (x, a, midpoint, sharpness) quadruples, for a caller that hands them to
    VTK unchanged.
    """

    name: str
    color_space: str
    rgb_points: list = field(default_factory=list)
    opacity_points: list = field(default_factory=list)
    opacity_nodes: list = field(default_factory=list)
    path: str = ""
    hsv_wrap: bool = False
    #: True for points that are already the function as used (a store's ground-truth colours):
    #: never rescaled.
    data_units: bool = False

    def color(self, values):
        """Colour at ``values`` (interpolated in the preset's colour space, clamped), float64
        (..., 3)."""
        return color_function(_preset_points(self), self.color_space, self.hsv_wrap)(values)

    def rescaled(self, rng):
        """This preset with its colour points and its opacity points each stretched linearly from
        their own first..last value onto ``rng`` = (s0, s1), as ParaView's preset dialog applies
        a preset to a colour map of that range. A function of one point is left as it is."""
        s0, s1 = (float(v) for v in np.ravel(rng))
        return TransferFunction(name=self.name, color_space=self.color_space,
                                rgb_points=_rescale(self.rgb_points, s0, s1),
                                opacity_points=_rescale(self.opacity_points, s0, s1),
                                opacity_nodes=_rescale(self.opacity_nodes, s0, s1),
                                path=self.path, hsv_wrap=self.hsv_wrap, data_units=True)

    def for_range(self, rng, tf_range="bins"):
        """The preset as applied to bins over ``rng``: rescaled (``tf_range="bins"``, the
        default, as ParaView does) or with its own values (``"preset"``)."""
        if check_tf_range(tf_range) == "preset" or self.data_units:
            return self
        return self.rescaled(rng)


    def opacity(self, values):
        """Opacity at ``values`` (piecewise linear, clamped), float64."""
        if not self.opacity_points:
            raise RafError("%s: the preset has no opacity 'Points'" % (self.path or self.name))
        return opacity_function(self.opacity_points)(values)


#: What a preset's values mean: ``bins`` (stretched onto the bin range, ParaView's way) or
#: ``preset`` (its own values, in data units).
TF_RANGES = ("bins", "preset")


def check_tf_range(tf_range, where="tf_range"):
    """Validate a preset range mode (:data:`TF_RANGES`)."""
    if tf_range not in TF_RANGES:
        raise RafError("%s must be one of %s, got %r" % (where, ", ".join(TF_RANGES), tf_range))
    return tf_range


def _rescale(points, s0, s1):
    if len(points) < 2:
        return list(points)
    x0, x1 = points[0][0], points[-1][0]
    if not x1 > x0:
        return list(points)
    scale = (s1 - s0) / (x1 - x0)
    out = [(s0 + (p[0] - x0) * scale,) + tuple(p[1:]) for p in points]
    out[-1] = (s1,) + tuple(points[-1][1:])  # exact, whatever the rounding
    return out


def _flat_points(doc, key, labels, where):
    """The flat list ``doc[key]`` grouped into tuples of ``len(labels)`` and validated."""
    flat = doc.get(key)
    if flat is None:
        return []
    width = len(labels)
    if not isinstance(flat, list) or not flat:
        raise RafError("%s: %r must be a non-empty list of numbers, got %r" % (where, key, flat))
    if len(flat) % width:
        raise RafError("%s: %r has %d numbers, not a multiple of %d (%s per point)"
                       % (where, key, len(flat), width, ", ".join(labels)))
    for i, v in enumerate(flat):
        if not layout.is_number(v):
            raise RafError("%s: %r must hold finite numbers only; element %d is %r"
                           % (where, key, i, v))
    points = [tuple(flat[i:i + width]) for i in range(0, len(flat), width)]
    return [tuple(p) for p in layout.check_point_list(points, labels, key, where)]


def load_transfer_function(path):
    """Read a ParaView colour-map preset (``.json``) into a :class:`TransferFunction`.

    The file holds the preset object, or a list whose first element is it (as ParaView's
    "Export" writes). ``RGBPoints`` are (x, r, g, b), ``Points`` (x, a, midpoint, sharpness),
    ``ColorSpace`` one of RGB (the default), HSV, Lab, Diverging (with ``HSVWrap``);
    at least one must be present, each a flat list whose length is a multiple of 4, of finite
    numbers, sorted by x, with the other values in [0, 1]. The contract's opacity is piecewise
    linear, so a midpoint other than 0.5 or a sharpness other than 0 (which changes ParaView's
    curve) is warned about rather than silently ignored. Anything malformed raises
    :class:`~raf.RafError` naming the file.
    """
    where = str(path)
    doc = read_json(path)
    if isinstance(doc, list):
        if not doc:
            raise RafError("%s: the preset list is empty" % where)
        doc = doc[0]
    if not isinstance(doc, dict):
        raise RafError("%s: expected a preset object (or a list of them), got %s"
                       % (where, type(doc).__name__))
    rgb = _flat_points(doc, "RGBPoints", ("x", "r", "g", "b"), where)
    nodes = _flat_points(doc, "Points", ("x", "a", "midpoint", "sharpness"), where)
    if not rgb and not nodes:
        raise RafError("%s: the preset has neither 'RGBPoints' nor 'Points'" % where)
    if any(mid != 0.5 or sharp != 0.0 for _, _, mid, sharp in nodes):
        warnings.warn("%s: opacity 'Points' with midpoint != 0.5 or sharpness != 0 are used as "
                      "piecewise linear through (x, a); the curve differs from ParaView's" % where,
                      stacklevel=2)
    name, space = doc.get("Name", ""), doc.get("ColorSpace", "RGB")
    if not isinstance(name, str) or not isinstance(space, str):
        raise RafError("%s: 'Name' and 'ColorSpace' must be strings, got %r, %r"
                       % (where, name, space))
    try:
        space = colorspace.check_space(space)
    except RafError as exc:
        raise RafError("%s: %s" % (where, exc)) from None
    wrap = doc.get("HSVWrap", False)
    return TransferFunction(name=name, color_space=space, rgb_points=rgb,
                            opacity_points=[(x, a) for x, a, _, _ in nodes],
                            opacity_nodes=nodes, path=where, hsv_wrap=bool(wrap))


@functools.lru_cache(maxsize=None)
def _colormaps():
    return read_json(_COLORMAPS)["maps"]


def colormap_names():
    """The names :func:`colormap` knows (it also accepts ParaView's names, any case)."""
    return list(_colormaps())


def colormap(name):
    """The (x, r, g, b) points of a named colour map, x in [0, 1].

    ``name`` is matched without regard to case against the short names (``viridis``) and
    ParaView's preset names (``Viridis (matplotlib)``).
    """
    wanted = str(name).strip().casefold()
    for key, cmap in _colormaps().items():
        if wanted in (key.casefold(), cmap["paraview_name"].casefold()):
            flat = cmap["RGBPoints"]
            return [tuple(flat[i:i + 4]) for i in range(0, len(flat), 4)]
    raise RafError("unknown colour map %r; available: %s" % (name, ", ".join(colormap_names())))


def _is_path(spec):
    """A string names a preset file if it looks like one; otherwise it is a colour-map name."""
    if isinstance(spec, os.PathLike):
        return True
    return spec.lower().endswith(".json") or os.sep in spec or "/" in spec or os.path.isfile(spec)


def _preset_points(tf):
    if not tf.rgb_points:
        raise RafError("%s: the preset has no 'RGBPoints', so it gives no colours"
                       % (tf.path or tf.name))
    return tf.rgb_points


def _table(spec, bins):
    try:
        c = np.asarray(spec, dtype=np.float64)
    except (TypeError, ValueError):
        raise RafError("colours must be an (N, 3) array, a preset file or a colour-map name, "
                       "got %r" % (spec,)) from None
    if c.ndim == 2 and c.shape[1] == 3 and c.shape[0] != bins:
        raise RafError("the RAF has %d bins but %d colours were given" % (bins, c.shape[0]))
    if c.shape != (bins, 3):
        raise RafError("colours must have shape (N, 3) = (%d, 3), got %r" % (bins, c.shape))
    if not np.all(np.isfinite(c)):
        raise RafError("colours must be finite numbers, got NaN or infinity")
    if c.min() < 0.0 or c.max() > 1.0:
        raise RafError("colours must lie in [0, 1], got values in [%g, %g]%s"
                       % (c.min(), c.max(),
                          " (8-bit colours? divide by 255)" if c.max() > 1 else ""))
    return c


def sample_colors(spec, bins, rng, tf_range="bins"):
    """The (N, 3) bin colours, float64 in [0, 1], for ``bins`` bins over ``rng`` = (s0, s1).

    ``spec`` is an (N, 3) array-like of colours (used as given), a :class:`TransferFunction`
    or the path of a preset file (rescaled to ``rng`` as ParaView applies presets, or with its
    own values when ``tf_range="preset"``), or a colour-map name (defined on [0, 1], rescaled to
    ``rng``). Functions are evaluated at the bin centres, in the preset's colour space.
    """
    centers = bin_centers(bins, rng)
    check_tf_range(tf_range)
    if isinstance(spec, (str, os.PathLike)) and _is_path(spec):
        spec = load_transfer_function(spec)
    if isinstance(spec, TransferFunction):
        tf = spec.for_range(rng, tf_range)
        return color_function(_preset_points(tf), tf.color_space, tf.hsv_wrap)(centers)
    if isinstance(spec, str):
        s0, s1 = (float(v) for v in np.ravel(rng))  # validated by bin_centers
        points = [(s0 + x * (s1 - s0), r, g, b) for x, r, g, b in colormap(spec)]
        return color_function(points)(centers)
    return _table(spec, bins)
