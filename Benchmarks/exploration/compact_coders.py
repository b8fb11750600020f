"""Other coders and models for png-depth's code planes (issue 14 item 3: what miranda would need
to reach 20x within 2/255), each as a ratio to the float32 F and T of the store:

- the planes as PNG (Pillow's optimised PNG), as lossless WebP (libwebp through Pillow: one gray
  image per plane, and three bins per RGB image, whose colour transforms can use the bins'
  correlation), when this Python's Pillow has WebP;
- the zero-order entropy of the residuals of linear predictors fitted by least squares to each
  plane (causal spatial neighbours, with and without the previous bin's codes), against the
  plain upper neighbour;
- the same for the codes summed over the bins in front (a cumulative plane per bin), which a
  coder of the light in front of each bin, rather than of each bin, would code.

    /usr/bin/python3 Benchmarks/exploration/compact_coders.py STORE.raf [--step 0.006]

STORE.raf holds F and T (the first entry is read); the codes are png-depth's
(``raf.encodings.depth.quantize``), so every figure is for the same quantised data.
"""

import argparse
import io
import os
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import numpy as np  # noqa: E402

import raf  # noqa: E402
from raf.encodings import depth  # noqa: E402


def shifted(a, dy, dx):
    """a moved down by dy rows and right by dx columns (0 where nothing moved in)."""
    height, width = a.shape
    out = np.zeros_like(a)
    out[max(dy, 0):height + min(dy, 0), max(dx, 0):width + min(dx, 0)] = \
        a[max(-dy, 0):height + min(-dy, 0), max(-dx, 0):width + min(-dx, 0)]
    return out


def entropy_bytes(residual):
    """Zero-order empirical entropy of an array, in bytes."""
    _, counts = np.unique(residual, return_counts=True)
    p = counts / counts.sum()
    return float(-(counts * np.log2(p)).sum()) / 8.0


def byte_planes(plane):
    """A code plane as 8-bit images: itself below 256, else low bytes over high bytes (as the
    store's planes)."""
    plane = plane.astype(np.uint16)
    if plane.max() < 256:
        return plane.astype(np.uint8)
    return np.concatenate([plane & 255, plane >> 8]).astype(np.uint8)


#: Predictor taps (rows up, columns left, bins in front) per model.
MODELS = {
    "upper neighbour": None,
    "least squares, 7 causal neighbours": [(0, 1, 0), (0, 2, 0), (1, -1, 0), (1, 0, 0),
                                          (1, 1, 0), (2, 0, 0), (1, 2, 0)],
    "least squares, 7 causal neighbours + 4 of the bin in front":
        [(0, 1, 0), (0, 2, 0), (1, -1, 0), (1, 0, 0), (1, 1, 0), (2, 0, 0), (1, 2, 0),
         (0, 0, 1), (1, 0, 1), (0, 1, 1), (0, -1, 1)],
}


def model_bytes(codes, taps):
    """Entropy of every plane's residual after the model's prediction, in bytes."""
    total = 0.0
    for k in range(codes.shape[2]):
        plane = codes[..., k]
        if not plane.any():
            continue
        if taps is None:
            prediction = shifted(plane, 1, 0)
        else:
            columns = [shifted(codes[..., k - dk] if k >= dk else np.zeros_like(plane), dy, dx)
                       .ravel() for dy, dx, dk in taps]
            a = np.stack(columns, 1).astype(np.float64)
            lit = plane.ravel() > 0
            weights = np.linalg.lstsq(a[lit], plane.ravel()[lit].astype(np.float64), rcond=None)[0]
            prediction = np.rint(a @ weights).astype(np.int64).reshape(plane.shape)
        total += entropy_bytes(plane - prediction)
    return total


def image_bytes(planes, fmt, **options):
    from PIL import Image
    total = 0
    for p in planes:
        buf = io.BytesIO()
        Image.fromarray(p, "RGB" if p.ndim == 3 else "L").save(buf, fmt, **options)
        total += buf.tell()
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("store")
    ap.add_argument("--step", type=float, default=depth.DEFAULT_STEP)
    a = ap.parse_args()
    r = raf.open(a.store)
    e = r.entries[0] if hasattr(r, "entries") else r
    F, T = np.asarray(e.attenuation, np.float64), np.asarray(e.transmittance, np.float64)
    codes = depth.quantize(F, T, a.step).astype(np.int64)
    float32 = (F.size + T.size) * 4.0
    figures = {}
    planes = [byte_planes(codes[..., k]) for k in range(codes.shape[2])]
    figures["deflate of the planes (zlib 9, no PNG filter)"] = sum(
        len(zlib.compress(p.tobytes(), 9)) for p in planes)
    try:
        from PIL import features
        webp = features.check("webp")
    except ImportError:
        webp = False
    if webp:
        figures["PNG (Pillow, optimised)"] = image_bytes(planes, "PNG", optimize=True)
        figures["WebP lossless, one gray image a plane"] = image_bytes(
            planes, "WEBP", lossless=True, quality=100, method=6)
        small = [p for p in planes if p.shape == codes.shape[:2]]
        big = [p for p in planes if p.shape != codes.shape[:2]]
        groups = [np.stack((small[i:i + 3] + [np.zeros_like(small[0])] * 2)[:3], -1)
                  for i in range(0, len(small), 3)]
        figures["WebP lossless, three bins an RGB image"] = image_bytes(
            groups, "WEBP", lossless=True, quality=100, method=6) + image_bytes(
            big, "WEBP", lossless=True, quality=100, method=6)
    else:
        print("(no WebP in this Python's Pillow: the PNG and WebP rows are left out)")
    for name, taps in MODELS.items():
        figures["entropy after " + name] = model_bytes(codes, taps)
    cumulative = np.cumsum(codes, axis=2)
    figures["entropy of the cumulative codes after the upper neighbour"] = model_bytes(
        cumulative, None)
    print("%s, png-depth codes at step %g: ratio to float32 F and T (%d bytes)"
          % (os.path.basename(a.store.rstrip("/")), a.step, float32))
    for name, size in figures.items():
        print("  %-66s %7.2fx  (%d bytes)" % (name, float32 / size, size))


if __name__ == "__main__":
    main()
