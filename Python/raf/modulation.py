"""Opacity modulation from the RAF alone (contract section 9): factors, methods, dispatch.

The user scales the opacity of bin k by ``s_k >= 0``, meaning that every sample of the bin has
its optical depth multiplied by ``s_k``: ``alpha' = 1 - (1 - alpha) ^ s_k``. The exact image needs
the order of the samples along each ray, which the RAF does not keep, so every method here is
a model of that order, and each is exact for rays that satisfy its model:

``layers``
    (:mod:`raf.layers`) the baseline of the original explorable-images work: every bin is one
    layer and the layers are met in ascending scalar order. Needs F and T only.
``depth``
    (:mod:`raf.layers`) the layers are met in order of their mean depth ``D(k) / F(k)``; with
    the optical-depth channel the final transmittance is exact, ``T' = exp(-sum_k s_k Tau_k)``.
    Needs ``depth_moment``; uses ``optical_depth`` when present.
``consistent``
    (:mod:`raf.consistent`) the mean-depth layers, with each bin's layer capped at its true
    optical depth Tau_k and the rest of Tau_k put behind every layer (the part of a bin that
    the ray met but hid); scaled exactly inside that model, plus the model's own residual at
    the original transfer function. Exact T', exact at s = 1, exact for single-run bins in any
    order. Needs ``depth_moment`` and ``optical_depth``.

A method is a function ``(F, T, D, Tau, s) -> (F', T')`` on float64 blocks of pixels, F of shape
(P, N), T of shape (P,), D and Tau (P, N) or None, s of shape (N,). :func:`modulate` runs it over
an entry block by block. Factors come from :func:`opacity_scale` (a number, one per bin, or a new
opacity transfer function, see :func:`opacity_scale_from_opacity`).
"""

import os

import numpy as np

from . import consistent, depthlayers, layers, spread
from . import layout
from .errors import RafError
from .tf import TransferFunction, bin_centers, bin_edges, load_transfer_function, opacity_function

#: The pseudo-channel :func:`channels_of` lists for an entry with more than one depth layer.
LAYERS = "depth_layers"

#: Method name -> (function, channels it needs, channels it uses when present, one-line summary).
METHODS = {
    "layers": (layers.modulate_scalar_order, (), (),
               "bins as layers in ascending scalar order (baseline; F and T only)"),
    "depth": (layers.modulate_depth_order, ("depth_moment",), ("optical_depth",),
              "bins as layers in mean-depth order D/F; exact T' with optical_depth"),
    "consistent": (consistent.modulate, ("depth_moment", "optical_depth"), (),
                   "mean-depth layers reconciled with Tau (hidden remainders behind), "
                   "model residual carried over"),
    # Needs an entry with depth layers (the pseudo-channel of channels_of); modulates each
    # depth interval with the spread model of raf.spread when the layers carry Tau and the
    # optical-depth moments, else with the best of the methods above, and composes them exactly.
    "layered": (None, (LAYERS,), ("optical_depth", "optical_depth_moments"),
                "each depth layer modulated with the spread model (with the optical-depth "
                "moments) or the best single-layer method, layers composed exactly (needs "
                "raf_generate.py --depth-layers L, L > 1)"),
}

#: The methods that work on one interval (a plain RAF), best-informed last.
SINGLE = ("layers", "depth", "consistent")

#: Channel name -> the raf_generate.py option value that produces it.
_CHANNEL_OPTION = {"depth_moment": "depth", "optical_depth": "tau",
                   "optical_depth_moments": "moments"}
_OPTION = {"depth_moment": "--channels depth", "optical_depth": "--channels tau",
           LAYERS: "--depth-layers L (L > 1)"}

#: Largest opacity used when turning opacities into optical depths, so that an opacity of 1
#: (infinite optical depth) still gives a finite ratio in :func:`opacity_scale_from_opacity`.
MAX_OPACITY = 1.0 - 1e-6

#: Points per bin at which :func:`opacity_scale_from_opacity` averages optical depths for a bin
#: whose old opacity is 0 at its centre.
_BIN_SAMPLES = 33


def method_names():
    """The names :func:`modulate` and :func:`raf.reconstruct` accept, best-informed last."""
    return list(METHODS)


def best_method(channels):
    """The most informed method an entry with ``channels`` supports (``layered`` if it has depth
    layers, else ``consistent`` if it has both optional channels, ``depth`` with the depth
    moment, else ``layers``); ``channels`` as :func:`channels_of` gives them."""
    if LAYERS in channels:
        return "layered"
    return best_single_method(channels)


def best_single_method(channels):
    """The most informed single-interval method (of ``SINGLE``) that ``channels`` support: the
    one ``layered`` applies to each depth layer."""
    for name in reversed(SINGLE):
        if all(c in channels for c in METHODS[name][1]):
            return name
    return "layers"


def check_method(method, channels=None, where="opacity modulation"):
    """Validate a method name (``"auto"`` picks :func:`best_method`) against ``channels``.

    A method that needs a channel the entry lacks is refused with a message naming the channel,
    the ``raf_generate.py --channels`` value that computes it, and the methods that work."""
    if method == "auto":
        return best_method(channels or ())
    if method not in METHODS:
        raise RafError("%s: unknown method %r; use one of: auto, %s"
                       % (where, method, ", ".join(METHODS)))
    if channels is not None:
        missing = [c for c in METHODS[method][1] if c not in channels]
        if missing:
            usable = [m for m, spec in METHODS.items() if all(c in channels for c in spec[1])]
            if LAYERS in missing:
                raise RafError("%s: method %r needs an entry with depth layers, which this "
                               "entry does not have (generate it with raf_generate.py %s); "
                               "methods that work with this entry: %s"
                               % (where, method, _OPTION[LAYERS], ", ".join(usable)))
            raise RafError("%s: method %r needs the %s channel%s, which the entry does not hold "
                           "(generate it with raf_generate.py --channels %s); methods that work "
                           "with this entry: %s"
                           % (where, method, " and ".join(missing), "s" if len(missing) > 1 else "",
                              ",".join(_CHANNEL_OPTION[c] for c in METHODS[method][1]),
                              ", ".join(usable)))
    return method


def channels_of(r):
    """The optional channels RAF ``r`` holds: its ``channels`` attribute (a store entry), else
    those of ``depth_moment`` / ``optical_depth`` that are attributes other than None (any
    object with the entry's array attributes can be modulated); plus the pseudo-channel
    ``LAYERS`` when ``r`` has more than one depth layer (attribute ``layers``)."""
    channels = getattr(r, "channels", None)
    if channels is not None:
        channels = tuple(channels)
    else:
        channels = tuple(c for c, names in layout.CHANNEL_ARRAYS.items()
                         if all(getattr(r, n, None) is not None for n in names))
    if len(getattr(r, "layers", None) or ()) > 1:
        channels += (LAYERS,)
    return channels


def optical_depth_of_opacity(a):
    """``-ln(1 - a)`` for opacities ``a`` (clamped to [0, MAX_OPACITY]): the optical depth per
    opacity unit distance that the contract's correction ``1 - (1 - a)^(dt/u)`` scales."""
    return -np.log1p(-np.clip(np.asarray(a, dtype=np.float64), 0.0, MAX_OPACITY))


def opacity_scale_from_opacity(old_points, new_points, bins, rng):
    """Per-bin factors that turn opacity function ``old_points`` into ``new_points``.

    Both are (v, a) control points (piecewise linear, clamped, in data units). The optical depth
    of a sample is ``(dt/u) * tau(a(v))`` with ``tau(a) = -ln(1 - a)`` (contract section 4), so
    the factor that makes an old sample of value v into a new one is
    ``tau(a_new(v)) / tau(a_old(v))``: independent of dt and u. One factor per bin must stand
    for the whole bin, and it is taken at the bin centre c_k:

        s_k = tau(a_new(c_k)) / tau(a_old(c_k))

    (opacities clamped to ``MAX_OPACITY`` so an opacity of 1 gives a large finite depth).
    Where ``a_old(c_k) = 0`` the ratio is undefined, and the bin means of tau over the bin
    (``_BIN_SAMPLES`` evenly spaced points, ends included) are used instead; where the old
    opacity is 0 over the whole bin, the RAF holds nothing of the bin (F = Tau = 0 in every
    pixel), no factor can make it visible, and s_k = 1 is returned. Inside a bin the true ratio
    varies with v, which is the binning error of modulation (zero for opacity functions whose
    ratio is constant per bin, e.g. ``a_new = 1 - (1 - a_old)^c``).

    Returns ``(factors, unseen)``: float64 (N,) factors and the list of bins that the new
    function makes opaque where the old one had no opacity at all (they stay invisible).
    """
    old, new = opacity_function(old_points), opacity_function(new_points)
    centres = bin_centers(bins, rng)
    t_old, t_new = optical_depth_of_opacity(old(centres)), optical_depth_of_opacity(new(centres))
    s = np.ones(bins)
    ok = t_old > 0
    s[ok] = t_new[ok] / t_old[ok]
    unseen = []
    if not ok.all():
        edges = bin_edges(bins, rng)
        u = np.linspace(0.0, 1.0, _BIN_SAMPLES)
        for k in np.flatnonzero(~ok):
            v = edges[k] + u * (edges[k + 1] - edges[k])
            m_old = optical_depth_of_opacity(old(v)).mean()
            m_new = optical_depth_of_opacity(new(v)).mean()
            if m_old > 0:
                s[k] = m_new / m_old
            elif m_new > 0:
                unseen.append(int(k))
    return s, unseen


def _opacity_points_of(spec, rng, tf_range="bins"):
    """(v, a) points from a TransferFunction or preset path (rescaled to the bin range ``rng``
    unless ``tf_range="preset"``, as :mod:`raf.tf` applies presets), or None if ``spec`` is
    neither."""
    if isinstance(spec, TransferFunction):
        tf = spec
    elif isinstance(spec, (str, os.PathLike)):
        tf = load_transfer_function(spec)
    else:
        return None
    tf = tf.for_range(rng, tf_range)
    if not tf.opacity_points:
        raise RafError("%s: the preset has no opacity 'Points', so it gives no opacity "
                       "factors" % (tf.path or tf.name))
    return tf.opacity_points


def opacity_scale(spec, r, warn=True, tf_range="bins"):
    """Validated per-bin opacity factors, float64 (N,), for RAF entry ``r``; None for None.

    ``spec`` is a number (every bin), a sequence of N numbers (one per bin), or a new opacity
    transfer function (a :class:`~raf.TransferFunction` or the path of a ParaView preset with
    opacity ``Points``), from which the factors are derived against the opacity the RAF was
    computed with (``meta.json`` key ``opacity``) by :func:`opacity_scale_from_opacity`.
    Factors must be finite and >= 0. With ``warn``, bins that a new function would make visible
    but that the RAF never saw are reported with :func:`warnings.warn`.
    """
    if spec is None:
        return None
    bins, rng = r.bins, r.range
    new_points = _opacity_points_of(spec, rng, tf_range)
    if new_points is not None:
        old_points = (getattr(r, "meta", None) or {}).get("opacity")
        if not old_points:
            raise RafError("%s: the entry's meta.json has no 'opacity', so factors cannot be "
                           "derived from a new opacity function; give the factors instead"
                           % getattr(r, "path", "RAF"))
        s, unseen = opacity_scale_from_opacity(old_points, new_points, bins, rng)
        if unseen and warn:
            import warnings
            warnings.warn("the new opacity function gives opacity to bin%s %s, where the RAF was "
                          "computed with none: the RAF holds nothing of those samples, so they "
                          "stay invisible" % ("s" if len(unseen) > 1 else "",
                                              ", ".join(map(str, unseen))), stacklevel=3)
        return s
    try:
        s = np.asarray(spec, dtype=np.float64)
    except (TypeError, ValueError):
        raise RafError("opacity_scale must be a number, N = %d numbers, or an opacity transfer "
                       "function, got %r" % (bins, spec)) from None
    if s.ndim == 0:
        s = np.full(bins, float(s))
    if s.ndim != 1:
        raise RafError("opacity_scale must be a number or a list of N = %d numbers, got shape %r"
                       % (bins, s.shape))
    if s.shape[0] != bins:
        raise RafError("the RAF has %d bins but %d opacity factors were given (give 1 or %d)"
                       % (bins, s.shape[0], bins))
    if not np.all(np.isfinite(s)):
        raise RafError("opacity factors must be finite numbers, got NaN or infinity")
    if s.min() < 0.0:
        bad = np.flatnonzero(s < 0)
        raise RafError("opacity factors must be >= 0 (alpha' = 1 - (1 - alpha)^s); bin%s %s "
                       "ha%s %s" % ("s" if bad.size > 1 else "", ", ".join(map(str, bad[:8])),
                                    "ve" if bad.size > 1 else "s",
                                    ", ".join("%g" % v for v in s[bad[:8]])))
    return s


def is_identity(s):
    """True when ``s`` is None or all ones: the image is then the plain reconstruction."""
    return s is None or bool(np.all(np.asarray(s) == 1.0))


def block_pixels(bins):
    """Pixels per block for the methods, so that one (P, N) float64 array is about 32 MiB."""
    return max(256, (1 << 22) // max(1, bins))


def modulate_arrays(F, T, s, method, D=None, Tau=None):
    """Run ``method`` on whole arrays (any leading shape; last axis = bins) without blocking.

    The arrays are turned into float64 (P, N) blocks as the methods expect; returns
    ``(F', T')`` with the input's leading shape. This is the entry point for synthetic RAFs
    (tests, benchmarks); :func:`modulate` is the one for store entries.
    """
    F = np.asarray(F, dtype=np.float64)
    shape = F.shape
    n = shape[-1]
    s = np.asarray(s, dtype=np.float64).reshape(n)
    method = check_method(method)
    if method == "layered":
        raise RafError("method 'layered' needs the depth layers: use "
                       "raf.depthlayers.modulate_blocks on the layers' arrays")
    fn, needs, _, _ = METHODS[method]
    flat = lambda a: None if a is None else np.asarray(a, np.float64).reshape(-1, n)  # noqa: E731
    if any(x is None for x, c in ((D, "depth_moment"), (Tau, "optical_depth")) if c in needs):
        raise RafError("method %r needs %s" % (method, " and ".join(needs)))
    Fp, Tp = fn(flat(F), np.asarray(T, np.float64).reshape(-1), flat(D), flat(Tau), s)
    return Fp.reshape(shape), Tp.reshape(shape[:-1])


def modulate(r, s, method="auto"):
    """Iterator over pixel blocks of entry ``r`` with opacity factors ``s`` (already validated,
    (N,)): yields ``(start, stop, F', T')`` with F' float64 (P, N) and T' (P,) for the flat
    pixels ``start:stop`` (row-major, row 0 at the top)."""
    channels = channels_of(r)
    method = check_method(method, channels)
    if method == "layered":
        yield from _modulate_layered(r, s, channels)
        return
    fn, needs, uses, _ = METHODS[method]
    bins = np.shape(r.attenuation)[-1]
    F = np.asarray(r.attenuation).reshape(-1, bins)
    T = np.asarray(r.transmittance).reshape(-1)
    want = set(needs) | {c for c in uses if c in channels}
    D = np.asarray(r.depth_moment).reshape(-1, bins) if "depth_moment" in want else None
    Tau = np.asarray(r.optical_depth).reshape(-1, bins) if "optical_depth" in want else None
    step = block_pixels(bins)
    for start in range(0, F.shape[0], step):
        sl = slice(start, start + step)
        cut = lambda a: None if a is None else a[sl].astype(np.float64)  # noqa: E731
        Fp, Tp = fn(cut(F), T[sl].astype(np.float64), cut(D), cut(Tau), s)
        yield start, min(start + step, F.shape[0]), Fp, Tp


def uses_spread(channels):
    """True when ``layered`` modulates each interval with :func:`raf.spread.modulate`: the
    layers carry Tau and the optical-depth moments M1, M2."""
    return "optical_depth" in channels and "optical_depth_moments" in channels


def _spread_interval(F, T, D, Tau, M1, M2, s):
    return spread.modulate(F, T, Tau, M1, M2, s)


def _modulate_layered(r, s, channels):
    """:func:`modulate` with method ``layered``: every depth layer of ``r`` (attribute
    ``layers``, front first, each with the entry's arrays) modulated with the spread model when
    the layers carry Tau and the moments (:func:`uses_spread`), else with the best
    single-interval method, the results composed exactly (:mod:`raf.depthlayers`)."""
    bins = np.shape(r.attenuation)[-1]
    if uses_spread(channels):
        inner, names = _spread_interval, depthlayers.ARRAYS
    else:
        fn, needs, uses, _ = METHODS[best_single_method(channels)]
        want = set(needs) | {c for c in uses if c in channels}
        inner = lambda F, T, D, Tau, M1, M2, s: fn(F, T, D, Tau, s)  # noqa: E731
        names = [n for n in depthlayers.ARRAYS
                 if n in layout.REQUIRED_PAYLOADS or layout.CHANNEL_OF[n] in want]
    flat = []
    for layer in r.layers:
        arrays = []
        for n in depthlayers.ARRAYS:
            if n not in names:
                arrays.append(None)
            elif n == "transmittance":
                arrays.append(np.asarray(layer.transmittance).reshape(-1))
            else:
                arrays.append(np.asarray(getattr(layer, n)).reshape(-1, bins))
        flat.append(arrays)
    step = block_pixels(bins)
    pixels = flat[0][0].shape[0]
    for start in range(0, pixels, step):
        sl = slice(start, start + step)
        cut = lambda a: None if a is None else a[sl].astype(np.float64)  # noqa: E731
        blocks = [tuple(cut(a) for a in arrays) for arrays in flat]
        Fp, Tp = depthlayers.modulate_blocks(blocks, s, inner)
        yield start, min(start + step, pixels), Fp, Tp
