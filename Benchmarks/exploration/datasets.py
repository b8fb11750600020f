"""The real volumes of the exploration figures: where they are, how to read them, and the
transfer functions and views they are shown with.

Plain numpy (plus ``zfpy`` for the publisher's lossy ZFP previews of the combustion data, Debian
``python3-zfpy``); used by ``figures.py`` and ``paraview_crosscheck.py`` inside pvbatch. Importing
``zfpy`` inside pvbatch crashes it (SIGSEGV, a library clash), so a preview is decoded by a
separate ``/usr/bin/python3 datasets.py decode NAME OUT`` into a cache file once. Every
volume is returned as float32 in VTK order (x fastest) with its dimensions and spacing. The ZFP
previews overshoot their original range (see ``../shared/test-data/README.md``), so they are
clamped to it.
"""

import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

PYTHON = os.environ.get("RAF_PYTHON", "/usr/bin/python3")
CACHE = Path(os.environ.get("RAF_EXPLORATION_CACHE",
                            Path(tempfile.gettempdir()) / "raf-exploration-cache"))
ROOT = Path(__file__).resolve().parents[2]
SHARED = Path(os.environ.get("RAF_SHARED_DIR", ROOT.parent / "shared"))
TEST_DATA = SHARED / "test-data"


@dataclass
class Dataset:
    """One volume and how the figures show it. Transfer functions are in data units:
    ``colors`` (x, r, g, b) and ``opacity`` (x, a), both piecewise linear."""

    name: str
    title: str
    file: str            # relative to the test-data folder
    dims: tuple
    dtype: str           # "uint8", "float32", or "zfp" (float32 ZFP preview, precision 8)
    clamp: tuple = None  # original value range of a lossy preview
    spacing: tuple = (1.0, 1.0, 1.0)
    colors: list = field(default_factory=list)
    opacity: list = field(default_factory=list)
    recolor: str = "viridis"  # colour map of the recolouring column
    view: dict = field(default_factory=dict)  # azimuth, elevation, zoom of the default view
    bins: int = 32
    # Bins whose opacity the single-bin curves of Figure 5(a) scale (they hold visible features).
    single_bins: tuple = ()
    # Opacity modulation shown in Figure 3: (first bin, last bin + 1, factor) runs; bins not
    # named keep factor 1.
    modulation: tuple = ()
    # Bins made transparent in the occluded-feature case (s = 0), if the dataset shows one.
    occluders: tuple = ()
    # A closed-form field of Python/raf_make_volume.py instead of a file: made on the spot and
    # scaled to 0..255 (``dims`` must then be a cube), so it needs no test data.
    analytic: str = None

    def factors(self, runs=None):
        """Per-bin opacity factors (N,) from (first, stop, factor) runs (default: modulation)."""
        s = np.ones(self.bins)
        for first, stop, factor in (self.modulation if runs is None else runs):
            s[first:stop] = factor
        return s

    @property
    def path(self):
        return TEST_DATA / self.file

    def load(self):
        """The volume as float32, shape (Z, Y, X), clamped to ``clamp`` when given."""
        if self.analytic:
            sys.path.insert(0, str(ROOT / "Python"))
            from raf_make_volume import make
            v = make(self.analytic, self.dims[0]).astype(np.float64)
            return np.ascontiguousarray(255.0 * (v - v.min()) / (v.max() - v.min()),
                                        dtype=np.float32)
        if not self.path.is_file():
            raise FileNotFoundError("test data missing: %s (set RAF_SHARED_DIR)" % self.path)
        x, y, z = self.dims
        if self.dtype == "zfp":
            cached = CACHE / ("%s_%dx%dx%d_float32.raw" % (self.name, x, y, z))
            if not cached.is_file():
                CACHE.mkdir(parents=True, exist_ok=True)
                subprocess.run([PYTHON, __file__, "decode", self.name, str(cached)], check=True)
            a = np.fromfile(str(cached), dtype="<f4").reshape(z, y, x)
        else:
            a = np.fromfile(str(self.path), dtype=np.dtype(self.dtype).newbyteorder("<"))
            a = a.reshape(z, y, x)
        a = np.asarray(a, dtype=np.float32)
        if self.clamp is not None:
            a = np.clip(a, *self.clamp)
        return np.ascontiguousarray(a)


DATASETS = {
    "neghip": Dataset(
        name="neghip", title="neghip 64^3 (electron probability, simulation)",
        file="exact/neghip_64x64x64_uint8.raw", dims=(64, 64, 64), dtype="uint8",
        colors=[(0, 0.23, 0.30, 0.75), (60, 0.30, 0.60, 0.95), (120, 0.95, 0.95, 0.85),
                (190, 0.95, 0.50, 0.25), (255, 0.70, 0.02, 0.15)],
        opacity=[(0, 0.0), (30, 0.0), (60, 0.02), (120, 0.05), (180, 0.25), (255, 0.6)],
        recolor="Black-Body Radiation", view={"azimuth": 30, "elevation": 25, "zoom": 1.7},
        single_bins=(6, 14, 24), modulation=((0, 12, 0.3), (20, 32, 2.0))),
    "hcci_oh": Dataset(
        name="hcci_oh", title="hcci_oh 187^3 (OH in DME autoignition DNS, ZFP preview)",
        file="lossy-zfp/hcci_oh_187x187x187_float8.zfp", dims=(187, 187, 187), dtype="zfp",
        clamp=(0.0, 12.0),
        colors=[(0.0, 0.05, 0.05, 0.20), (2.0, 0.20, 0.35, 0.80), (5.0, 0.95, 0.85, 0.30),
                (8.0, 0.95, 0.40, 0.05), (12.0, 0.70, 0.0, 0.0)],
        opacity=[(0.0, 0.0), (0.3, 0.0), (1.0, 0.02), (3.0, 0.08), (6.0, 0.2), (12.0, 0.6)],
        recolor="viridis", view={"azimuth": 35, "elevation": 20, "zoom": 1.5},
        single_bins=(2, 8, 16), modulation=((0, 6, 0.25), (12, 32, 2.5))),
    "csafe_heptane": Dataset(
        name="csafe_heptane", title="csafe_heptane 151^3 (heptane jet fire, ZFP preview)",
        file="lossy-zfp/csafe_heptane_151x151x151_float8.zfp", dims=(151, 151, 151),
        dtype="zfp", clamp=(0.0, 255.0),
        colors=[(0, 0.0, 0.0, 0.0), (60, 0.45, 0.05, 0.05), (120, 0.90, 0.35, 0.05),
                (190, 1.0, 0.80, 0.20), (255, 1.0, 1.0, 0.85)],
        opacity=[(0, 0.0), (20, 0.0), (60, 0.01), (120, 0.03), (190, 0.1), (255, 0.3)],
        recolor="Cool to Warm", view={"azimuth": 40, "elevation": 15, "zoom": 1.4},
        single_bins=(4, 12, 24), modulation=((0, 10, 0.3), (16, 32, 2.0))),
    # Dense volumes for the store-size measurements (compact.py): a mixing layer that fills the
    # image, and a CT head.
    "miranda": Dataset(
        name="miranda", title="miranda 256^3 (Rayleigh-Taylor mixing density, ZFP preview)",
        file="lossy-zfp/miranda_256x256x256_float8.zfp", dims=(256, 256, 256), dtype="zfp",
        clamp=(1.0, 3.0),
        colors=[(1.0, 0.23, 0.30, 0.75), (1.6, 0.30, 0.60, 0.95), (2.0, 0.95, 0.95, 0.85),
                (2.5, 0.95, 0.50, 0.25), (3.0, 0.70, 0.02, 0.15)],
        opacity=[(1.0, 0.0), (1.2, 0.0), (1.6, 0.01), (2.2, 0.04), (2.7, 0.15), (3.0, 0.4)],
        recolor="viridis", view={"azimuth": 30, "elevation": 20, "zoom": 1.3}, bins=16),
    "headsq": Dataset(
        name="headsq", title="headsq 64x64x93 (CT head)",
        file="exact/headsq_64x64x93_int16.raw", dims=(64, 64, 93), dtype="int16",
        spacing=(3.2, 3.2, 1.5),
        colors=[(0, 0.0, 0.0, 0.0), (1000, 0.75, 0.45, 0.35), (2000, 0.95, 0.85, 0.75),
                (3500, 1.0, 1.0, 1.0)],
        opacity=[(0, 0.0), (500, 0.0), (1000, 0.02), (1800, 0.05), (2500, 0.3), (3500, 0.6)],
        recolor="Cool to Warm", view={"azimuth": 60, "elevation": 10, "zoom": 1.3}, bins=16),
    # The occluded-feature case: neghip with its outer shells (values 25..90) opaque (a = 1,
    # so alpha = 1 and T = 0 behind them: F of the cores behind is exactly 0); making the shells
    # transparent (s = 0) reveals in the ground truth what F never recorded. Only the optical
    # depth channel (no early ray termination) still holds the hidden cores' opacity per bin.
    "neghip_shell": Dataset(
        name="neghip_shell", title="neghip with opaque shells (occluded cores)",
        file="exact/neghip_64x64x64_uint8.raw", dims=(64, 64, 64), dtype="uint8",
        colors=[(0, 0.23, 0.30, 0.75), (60, 0.30, 0.60, 0.95), (120, 0.95, 0.95, 0.85),
                (190, 0.95, 0.50, 0.25), (255, 0.70, 0.02, 0.15)],
        opacity=[(0, 0.0), (20, 0.0), (25, 1.0), (90, 1.0), (95, 0.05), (180, 0.4), (255, 0.9)],
        view={"azimuth": 30, "elevation": 25, "zoom": 1.7}, occluders=((3, 12, 0.0),)),
}

# Marschner-Lobb with neghip's transfer functions, view and bins: the cross-check on a clean
# clone (no test data needed).
DATASETS["marschner_lobb"] = replace(
    DATASETS["neghip"], name="marschner_lobb",
    title="Marschner-Lobb 64^3 (closed-form test signal)",
    file="", analytic="marschner-lobb", dtype="float32")


def decode(name, out):
    """Decode the ZFP preview of dataset ``name`` into raw float32 ``out`` (atomically)."""
    ds = DATASETS[name]
    try:
        import zfpy
    except ImportError:
        raise SystemExit("%s is a ZFP preview: install Debian's python3-zfpy" % ds.path)
    x, y, z = ds.dims
    a = zfpy._decompress(ds.path.read_bytes(), zfpy.type_float, [z, y, x], precision=8)
    tmp = "%s.partial-%d" % (out, os.getpid())
    np.ascontiguousarray(a, dtype="<f4").tofile(tmp)
    os.replace(tmp, out)


if __name__ == "__main__":
    if len(sys.argv) != 4 or sys.argv[1] != "decode":
        raise SystemExit("usage: python3 datasets.py decode NAME OUT.raw")
    decode(sys.argv[2], sys.argv[3])
