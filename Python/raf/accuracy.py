"""How far an image made from the RAF alone is from the ground truth stored beside it.

An entry generated with ``--ground-truth`` holds DVR of the volume rendered through the same
sampler, with the ground truth's colours, its opacity function (which may differ from the
RAF's) and optionally per-bin opacity factors (``opacity_scale``). Reconstructing the same
image from the RAF then needs the ground truth's colours sampled at the bin centres and the
opacity modulation that turns the RAF's opacity into the ground truth's; :func:`truth_settings`
derives both, and :func:`ground_truth_error` measures the result with the contract's error
figures (section 10). What remains is the binning error (colours and opacity ratios that vary
inside a bin; zero for ``--ground-truth-per-bin`` colours and no modulation) and, with
modulation, the error of the method (:mod:`raf.modulation`).
"""

import numpy as np

from .compare import difference, error_figures
from .errors import RafError
from .modulation import channels_of, check_method, is_identity, opacity_scale_from_opacity
from .modulation import opacity_scale as modulation_factors
from .reconstruction import reconstruct
from .tf import TransferFunction


def _ground_truth(r):
    gt = getattr(r, "ground_truth", None)
    if gt is None:
        raise RafError("%s: the entry has no ground truth (generate it with raf_generate.py "
                       "--ground-truth TF.json)" % getattr(r, "path", "RAF"))
    return gt


def truth_colors(r):
    """The ground truth's colour function as a :class:`~raf.TransferFunction` (data units)."""
    gt = _ground_truth(r)
    return TransferFunction(name="ground truth", color_space="RGB",
                            rgb_points=[tuple(p) for p in gt.color], path=str(r.path),
                            data_units=True)


def truth_opacity_scale(r):
    """Per-bin factors that turn the RAF's opacity into the ground truth's, or None if equal.

    The product of two factors: the ratio of optical depths of the ground truth's opacity
    function to the RAF's at the bin centres (:func:`raf.modulation.opacity_scale_from_opacity`;
    1 when the functions are the same) and the ground truth's own ``opacity_scale``."""
    gt = _ground_truth(r)
    s = np.ones(r.bins)
    old = r.meta.get("opacity")
    if old and [list(p) for p in old] != [list(p) for p in gt.opacity]:
        s, _ = opacity_scale_from_opacity(old, gt.opacity, r.bins, r.range)
    if gt.opacity_scale is not None:
        extra = np.asarray(gt.opacity_scale, dtype=np.float64)
        if extra.shape != (r.bins,):
            raise RafError("%s: ground_truth.opacity_scale has %d factors for %d bins"
                           % (r.path, extra.size, r.bins))
        s = s * extra
    return None if np.all(s == 1.0) else s


def truth_settings(r):
    """``(colors, opacity_scale, background)`` that reproduce entry ``r``'s ground truth."""
    gt = _ground_truth(r)
    return truth_colors(r), truth_opacity_scale(r), tuple(gt.background)


def ground_truth_error(r, colors=None, opacity_scale="truth", method="auto", background=None,
                       reference=None):
    """Error figures of the reconstruction of entry ``r`` against its ground truth.

    ``colors`` default to the ground truth's, ``opacity_scale`` to the modulation the ground
    truth was rendered with (``"truth"``; pass None for none, or anything
    :func:`raf.reconstruct` takes), ``background`` to the ground truth's; ``method`` is a
    modulation method (``auto`` = the best the entry holds). ``reference`` replaces the stored
    ground truth by another image (array or PNG path). Returns a dict: the figures of
    :func:`raf.compare_images` (``mean_abs``, ``max_abs``, ``mse``, ``psnr``, ...) plus
    ``method`` (the one used, or None without modulation), ``image`` (the float64
    reconstruction) and ``difference`` (the int16 (H, W, 3) 8-bit difference).
    """
    has_truth = getattr(r, "ground_truth", None) is not None
    if reference is None and not has_truth:
        _ground_truth(r)  # raises, saying how to make one
    t_colors, t_scale, t_background = truth_settings(r) if has_truth else (None, None, None)
    colors = t_colors if colors is None else colors
    if colors is None:
        raise RafError("colours are needed: the entry has no ground truth to take them from")
    if isinstance(opacity_scale, str) and opacity_scale == "truth":
        opacity_scale = t_scale
    background = (t_background or (0.0, 0.0, 0.0)) if background is None else background
    opacity_scale = modulation_factors(opacity_scale, r)
    used = None if is_identity(opacity_scale) else check_method(method, channels_of(r))
    image = reconstruct(r, colors, background=background, opacity_scale=opacity_scale,
                        method=method)
    if reference is None:
        reference = _ground_truth(r).composite(background)
    diff = difference(image, reference)
    figures = error_figures(diff)
    figures.update(method=used, image=image, difference=diff)
    return figures
