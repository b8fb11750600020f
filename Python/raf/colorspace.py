"""Colour interpolation between two control points as ``vtkColorTransferFunction`` does it.

ParaView presets name a ``ColorSpace``; between neighbouring points VTK interpolates linearly in
that space (for the default midpoint 0.5 and sharpness 0 of preset points):

- ``RGB``: in RGB;
- ``HSV``: in VTK's HSV (hue in [0, 1)); with HSVWrap the hue goes the short way round
  (ParaView's colour maps have HSVWrap off);
- ``Lab``: in CIE L*a*b* (sRGB with its gamma, D65 white 0.9505, 1.000, 1.089), the result
  clipped into the RGB cube as VTK clips it (scaled down when above 1, negatives to 0);
- ``Diverging``: Moreland's diverging interpolation in Msh (polar Lab), with a white midpoint
  between two distinct saturated colours and the hue of an unsaturated end adjusted.

Everything works on arrays: ``c1``, ``c2`` of shape (P, 3), ``t`` of shape (P,). The same
formulas are in the C++ core (Library/Core/rafColorSpace.h) and the web viewer
(Web/src/colorspace.ts); a test holds all of them to VTK's own class.
"""

import numpy as np

from .errors import RafError

#: The colour spaces understood, by the names ParaView's presets use.
SPACES = ("RGB", "HSV", "Lab", "Diverging")


def check_space(name):
    """The canonical name of colour space ``name`` (any case), or a RafError listing them."""
    for s in SPACES:
        if str(name).casefold() == s.casefold():
            return s
    raise RafError("colour space %r is not supported; use one of %s" % (name, ", ".join(SPACES)))


def rgb_to_xyz(rgb):
    c = np.asarray(rgb, dtype=np.float64)
    lin = np.where(c > 0.04045, ((c + 0.055) / 1.055) ** 2.4, c / 12.92)
    r, g, b = lin[..., 0], lin[..., 1], lin[..., 2]
    return np.stack([r * 0.4124 + g * 0.3576 + b * 0.1805,
                     r * 0.2126 + g * 0.7152 + b * 0.0722,
                     r * 0.0193 + g * 0.1192 + b * 0.9505], axis=-1)


_WHITE = np.array([0.9505, 1.000, 1.089])


def xyz_to_lab(xyz):
    v = np.asarray(xyz, dtype=np.float64) / _WHITE
    f = np.where(v > 0.008856, np.cbrt(v), 7.787 * v + 16.0 / 116.0)
    return np.stack([116.0 * f[..., 1] - 16.0, 500.0 * (f[..., 0] - f[..., 1]),
                     200.0 * (f[..., 1] - f[..., 2])], axis=-1)


def lab_to_xyz(lab):
    lab = np.asarray(lab, dtype=np.float64)
    fy = (lab[..., 0] + 16.0) / 116.0
    f = np.stack([lab[..., 1] / 500.0 + fy, fy, fy - lab[..., 2] / 200.0], axis=-1)
    v = np.where(f ** 3 > 0.008856, f ** 3, (f - 16.0 / 116.0) / 7.787)
    return v * _WHITE


def xyz_to_rgb(xyz):
    xyz = np.asarray(xyz, dtype=np.float64)
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    lin = np.stack([x * 3.2406 + y * -1.5372 + z * -0.4986,
                    x * -0.9689 + y * 1.8758 + z * 0.0415,
                    x * 0.0557 + y * -0.2040 + z * 1.0570], axis=-1)
    with np.errstate(invalid="ignore"):
        c = np.where(lin > 0.0031308, 1.055 * np.abs(lin) ** (1 / 2.4) - 0.055, 12.92 * lin)
    top = c.max(axis=-1, keepdims=True)
    c = np.where(top > 1.0, c / np.where(top > 1.0, top, 1.0), c)
    return np.maximum(c, 0.0)


def rgb_to_lab(rgb):
    return xyz_to_lab(rgb_to_xyz(rgb))


def lab_to_rgb(lab):
    return xyz_to_rgb(lab_to_xyz(lab))


def rgb_to_hsv(rgb):
    c = np.asarray(rgb, dtype=np.float64)
    r, g, b = c[..., 0], c[..., 1], c[..., 2]
    cmax, cmin = c.max(axis=-1), c.min(axis=-1)
    v = cmax
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(cmax > 0.0, (cmax - cmin) / cmax, 0.0)
        d = np.where(cmax > cmin, cmax - cmin, 1.0)
        h = np.where(r == cmax, (g - b) / d / 6.0,
                     np.where(g == cmax, 1.0 / 3.0 + (b - r) / d / 6.0,
                              2.0 / 3.0 + (r - g) / d / 6.0))
    h = np.where(h < 0.0, h + 1.0, h)
    h = np.where(s > 0.0, h, 0.0)
    return np.stack([h, s, v], axis=-1)


def hsv_to_rgb(hsv):
    hsv = np.asarray(hsv, dtype=np.float64)
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    six = 1.0 / 6.0
    one, zero = np.ones_like(h), np.zeros_like(h)
    conds = [(h > six) & (h <= 2 * six), (h > 2 * six) & (h <= 0.5), (h > 0.5) & (h <= 4 * six),
             (h > 4 * six) & (h <= 5 * six), (h > 5 * six) & (h <= 1.0)]
    r = np.select(conds, [(2 * six - h) / six, zero, zero, (h - 4 * six) / six, one], one)
    g = np.select(conds, [one, one, (4 * six - h) / six, zero, zero], h / six)
    b = np.select(conds, [zero, (h - 2 * six) / six, one, one, (1.0 - h) / six], zero)
    rgb = np.stack([r, g, b], axis=-1)
    return (s[..., None] * rgb + (1.0 - s[..., None])) * v[..., None]


def lab_to_msh(lab):
    L, a, b = lab[..., 0], lab[..., 1], lab[..., 2]
    M = np.sqrt(L * L + a * a + b * b)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(M > 0.001, np.arccos(np.clip(L / np.where(M > 0, M, 1.0), -1.0, 1.0)), 0.0)
    h = np.where(s > 0.001, np.arctan2(b, a), 0.0)
    return np.stack([M, s, h], axis=-1)


def msh_to_lab(msh):
    M, s, h = msh[..., 0], msh[..., 1], msh[..., 2]
    return np.stack([M * np.cos(s), M * np.sin(s) * np.cos(h), M * np.sin(s) * np.sin(h)],
                    axis=-1)


def _angle_diff(a1, a2):
    d = np.abs(a1 - a2)
    d = np.mod(d, 2.0 * np.pi)
    return np.where(d > np.pi, 2.0 * np.pi - d, d)


def _adjust_hue(msh, unsat_m):
    """Hue for an unsaturated end next to the saturated colour ``msh`` (VTK's AdjustHue)."""
    M, s, h = msh[..., 0], msh[..., 1], msh[..., 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        spin = s * np.sqrt(np.maximum(unsat_m * unsat_m - M * M, 0.0)) / (M * np.sin(s))
    spun = np.where(h > -0.3 * np.pi, h + spin, h - spin)
    return np.where(M >= unsat_m - 0.1, h, spun)


def interpolate_diverging(c1, c2, t):
    msh1 = lab_to_msh(rgb_to_lab(c1))
    msh2 = lab_to_msh(rgb_to_lab(c2))
    t = np.asarray(t, dtype=np.float64).copy()
    white = ((msh1[..., 1] > 0.05) & (msh2[..., 1] > 0.05)
             & (_angle_diff(msh1[..., 2], msh2[..., 2]) > 0.33 * np.pi))
    mid = np.maximum(np.maximum(msh1[..., 0], msh2[..., 0]), 88.0)
    first = white & (t < 0.5)
    second = white & ~(t < 0.5)
    msh2 = np.where(first[..., None], np.stack([mid, 0 * mid, 0 * mid], axis=-1), msh2)
    msh1 = np.where(second[..., None], np.stack([mid, 0 * mid, 0 * mid], axis=-1), msh1)
    t = np.where(first, 2.0 * t, np.where(second, 2.0 * t - 1.0, t))
    unsat1 = (msh1[..., 1] < 0.05) & (msh2[..., 1] > 0.05)
    unsat2 = ~unsat1 & (msh2[..., 1] < 0.05) & (msh1[..., 1] > 0.05)
    h1 = np.where(unsat1, _adjust_hue(msh2, msh1[..., 0]), msh1[..., 2])
    h2 = np.where(unsat2, _adjust_hue(msh1, msh2[..., 0]), msh2[..., 2])
    msh1 = np.stack([msh1[..., 0], msh1[..., 1], h1], axis=-1)
    msh2 = np.stack([msh2[..., 0], msh2[..., 1], h2], axis=-1)
    msh = (1.0 - t)[..., None] * msh1 + t[..., None] * msh2
    return lab_to_rgb(msh_to_lab(msh))


def interpolate(space, c1, c2, t, hsv_wrap=False):
    """Colour at fraction ``t`` in [0, 1] between colours ``c1`` and ``c2`` in ``space``."""
    c1 = np.asarray(c1, dtype=np.float64)
    c2 = np.asarray(c2, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    space = check_space(space)
    w = t[..., None]
    if space == "RGB":
        return (1.0 - w) * c1 + w * c2
    if space == "HSV":
        h1, h2 = rgb_to_hsv(c1), rgb_to_hsv(c2)
        if hsv_wrap:
            far = np.abs(h1[..., 0] - h2[..., 0]) > 0.5
            lower1 = far & (h1[..., 0] > h2[..., 0])
            lower2 = far & ~(h1[..., 0] > h2[..., 0])
            h1 = h1.copy()
            h2 = h2.copy()
            h1[..., 0] -= np.where(lower1, 1.0, 0.0)
            h2[..., 0] -= np.where(lower2, 1.0, 0.0)
        hsv = (1.0 - w) * h1 + w * h2
        hsv[..., 0] = np.where(hsv[..., 0] < 0.0, hsv[..., 0] + 1.0, hsv[..., 0])
        return hsv_to_rgb(hsv)
    if space == "Lab":
        return lab_to_rgb((1.0 - w) * rgb_to_lab(c1) + w * rgb_to_lab(c2))
    return interpolate_diverging(c1, c2, t)
