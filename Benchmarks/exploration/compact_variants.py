"""What the png-depth coder could still give up or gain on the real volumes: encoder-side variants
of its quantiser and of the PNG coding of its planes, each measured as F+T bytes against float32
and as the largest difference of the modulated images from the float32 store's (plain Python
with numpy; docs/format.md, "png-depth", "What the coder could still give").

    /usr/bin/python3 Benchmarks/exploration/compact_variants.py [--stores DIR] [--only NAMES]
        [-o results/compact_variants.json]

The stores are those of ``render_stores.py`` (512^2, 16 bins), reduced to F and T. Images: viridis
over black and over white, unmodulated and under the factors of ``compact.py`` (method
``layers``: what ``auto`` picks without channels); the error is given in 8-bit levels both as
the float difference (times 255) and after rounding both images to 8 bits (the target: 2).
Variants (none needs a reader change; each reads back with the png-depth decoder):

- ``step S``: the encoding as it is, at step S;
- ``snap up T``: after rounding, a code within T codes of the code above it (PNG's Up
  predictor) takes that code, its error carried like a rounding error (rate-distortion
  quantisation for PNG's filters);
- ``dead zone Z``: a code whose value is at most Z codes is 0 (an empty bin), its optical depth
  carried;
- ``filters F``: the same codes, every row filtered with the one of filter set F with the
  smallest sum of absolute filtered bytes (the encoder's heuristic), zlib level 9, Z_FILTERED.
"""

import argparse
import os
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import numpy as np  # noqa: E402

import raf  # noqa: E402
from compact import factors, write_results  # noqa: E402
from compact_prototypes import quantize_variant as quantize  # noqa: E402
from raf import layers  # noqa: E402
from raf.encodings import depth  # noqa: E402
from raf.encodings.light import plane_png, split_image  # noqa: E402
from raf.png import _filtered  # noqa: E402

STEP = depth.DEFAULT_STEP


def images(F, T, colours):
    bins = F.shape[2]
    cases = {"plain": np.ones(bins), **factors(bins)}
    out = {}
    for name, s in cases.items():
        Fp, Tp = layers.compose(layers.scaled(layers.layer_optical_depths(
            F.reshape(-1, bins), T.reshape(-1)), s[None, :]))
        for bg in (0.0, 1.0):
            out["%s bg%d" % (name, bg)] = Fp @ colours + Tp[:, None] * bg
    return out


def error(ref, got):
    """(largest float difference x 255, largest 8-bit difference)."""
    fl = max(np.abs(ref[k] - got[k]).max() for k in ref) * 255
    b8 = max(np.abs(raf.to_uint8(np.clip(ref[k], 0, 1)).astype(int)
                    - raf.to_uint8(np.clip(got[k], 0, 1)).astype(int)).max() for k in ref)
    return float(fl), int(b8)


def png_bytes(codes, kinds=None):
    if kinds is None:
        return sum(len(plane_png(codes[..., k], 9, "plane")) for k in range(codes.shape[2]))
    total = 0
    for k in range(codes.shape[2]):
        rows = split_image(codes[..., k])
        cands = [_filtered(rows, 1, kind) for kind in kinds]
        cost = np.stack([np.abs(c.view(np.int8).astype(np.int32)).sum(axis=1) for c in cands])
        best = np.argmin(cost, axis=0)
        out = np.empty((rows.shape[0], rows.shape[1] + 1), np.uint8)
        out[:, 0] = np.asarray(kinds, np.uint8)[best]
        for i, c in enumerate(cands):
            out[best == i, 1:] = c[best == i]
        z = zlib.compressobj(9, zlib.DEFLATED, 15, 9, zlib.Z_FILTERED)
        total += len(z.compress(out.tobytes()) + z.flush()) + 57  # signature, IHDR, IDAT, IEND
    return total


VARIANTS = [("step", 0.006), ("step", 0.007), ("step", 0.0075), ("step", 0.008),
            ("snap up", 0.7), ("snap up", 0.9), ("dead zone", 0.8), ("dead zone", 1.2),
            ("filters", "none/sub/up"), ("filters", "none/sub/up/average/paeth"),
            ("filters", "average"), ("filters", "paeth")]
FILTER_SETS = {"none/sub/up": (0, 1, 2), "none/sub/up/average/paeth": (0, 1, 2, 3, 4),
               "average": (3,), "paeth": (4,)}


def measure(path):
    e = raf.open(path).single()
    F, T = e.attenuation.astype(np.float64), e.transmittance.astype(np.float64)
    colours = raf.sample_colors("viridis", e.bins, e.range, "bins")
    ref = images(F, T, colours)
    f32 = 4 * (F.size + T.size)
    base = quantize(F, T, STEP)
    rows = []
    for kind, value in VARIANTS:
        step = value if kind == "step" else STEP
        if kind == "filters":
            codes = base
            size = png_bytes(codes, FILTER_SETS[value])
        else:
            codes = quantize(F, T, step, snap=value if kind == "snap up" else 0.5,
                             dead=value if kind == "dead zone" else 0.5)
            size = png_bytes(codes)
        Fh, Th = depth.decode([codes[..., k] for k in range(codes.shape[2])], step)
        fl, b8 = error(ref, images(Fh, Th, colours))
        rows.append({"variant": kind, "value": value, "bytes": size, "ratio": f32 / size,
                     "max_float_levels": round(fl, 3), "max_8bit": b8})
        print("  %-10s %-26s %6.2fx  max %.2f levels (8-bit %d)" % (kind, value, f32 / size, fl,
                                                                   b8), flush=True)
    return rows


def main():
    from datasets import CACHE
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--stores", default=str(CACHE))
    p.add_argument("--only", help="comma-separated store names (without .raf)")
    p.add_argument("-o", "--output", default=os.path.join(HERE, "results",
                                                          "compact_variants.json"))
    a = p.parse_args()
    doc = {"step": STEP, "stores": {}}
    for name in sorted(os.listdir(a.stores)):
        if not name.endswith(".raf") or (a.only and name[:-4] not in a.only.split(",")):
            continue
        print(name, flush=True)
        doc["stores"][name] = measure(os.path.join(a.stores, name))
    write_results(a.output, doc)


if __name__ == "__main__":
    main()
