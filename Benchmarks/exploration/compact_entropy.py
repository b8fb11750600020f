"""How far a better entropy coder could take a prototype's code planes (plain Python, numpy):
the size of the planes as PNG (what a store holds), as one lzma stream, and the empirical
entropy of the codes after the LOCO-I (median edge) predictor, alone and conditioned on
contexts of local activity and predicted value (and the previous bin's code), each as a ratio
to the float32 F and T. The conditional entropy is what an adaptive context-modelling
arithmetic coder approaches on a large image; the exact code length of one such coder (binarised
residuals, adaptive binary contexts: what it pays to learn them included) is printed last.

    /usr/bin/python3 Benchmarks/exploration/compact_entropy.py STORE.raf [--step 0.006]
"""

import argparse
import lzma
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python"))

import numpy as np  # noqa: E402

import raf  # noqa: E402
from compact_prototypes import PROTOTYPES  # noqa: E402
from raf.encodings.light import split_image  # noqa: E402
from raf.encodings.planes import PNG_OPTIONS  # noqa: E402
from raf.png import encode_png  # noqa: E402


def neighbours(a):
    """Left, upper and upper-left neighbours (0 outside the image)."""
    left, up, corner = (np.zeros_like(a) for _ in range(3))
    left[:, 1:], up[1:], corner[1:, 1:] = a[:, :-1], a[:-1], a[:-1, :-1]
    return left, up, corner


def median_edge(a):
    """LOCO-I's prediction of every code from its left, upper and upper-left neighbours."""
    A, B, C = neighbours(a)
    return np.where(C >= np.maximum(A, B), np.minimum(A, B),
                    np.where(C <= np.minimum(A, B), np.maximum(A, B), A + B - C))


def conditional_bits(x, context):
    """Empirical entropy of x given context, in bits for all of x: sum over contexts of
    count * H(x | context)."""
    joint = context.astype(np.int64) * (1 << 20) + (x - x.min())
    _, cj = np.unique(joint, return_counts=True)
    _, cc = np.unique(context, return_counts=True)
    return float(-(cj * np.log2(cj)).sum() + (cc * np.log2(cc)).sum())


_LGAMMA = np.vectorize(math.lgamma, otypes=[np.float64])
#: Unary magnitude decisions with their own adaptive contexts; larger magnitudes escape to an
#: Exp-Golomb code of plain bits.
UNARY = 15


def adaptive_binary_bits(decisions, context):
    """Exact code length in bits of coding the 0/1 ``decisions`` with one adaptive
    (Krichevsky-Trofimov) probability per ``context``, as an adaptive binary arithmetic coder
    does (within a few bytes per stream): per context, -log2 of the KT probability of its
    counts, which does not depend on their order."""
    key = context.astype(np.int64) * 2 + decisions.astype(np.int64)
    keys, counts = np.unique(key, return_counts=True)
    n = np.zeros((int(keys.max(initial=0)) // 2 + 1, 2))
    n[keys // 2, keys % 2] = counts
    n = n[n.sum(axis=1) > 0]
    nats = (_LGAMMA(n.sum(axis=1) + 1.0) - _LGAMMA(n[:, 0] + 0.5) - _LGAMMA(n[:, 1] + 0.5)
            + 2.0 * math.lgamma(0.5))
    return float(nats.sum() / math.log(2.0))


def binarised_bits(residual, context):
    """Bits of a residual coder small enough to carry in three languages: a zero flag, a sign
    and up to ``UNARY`` unary magnitude decisions, each decision kind with its own adaptive
    context per ``context``, and an Exp-Golomb escape of plain bits."""
    r = residual.ravel()
    c = context.ravel().astype(np.int64)
    kinds = UNARY + 2
    bits = adaptive_binary_bits(r != 0, c * kinds)
    nz = r != 0
    bits += adaptive_binary_bits(r[nz] < 0, c[nz] * kinds + 1)
    m = np.abs(r[nz]) - 1
    cz = c[nz]
    for j in range(UNARY):
        reach = m >= j
        bits += adaptive_binary_bits(m[reach] > j, cz[reach] * kinds + 2 + j)
    rest = m[m >= UNARY] - UNARY
    bits += float((2 * np.floor(np.log2(rest + 1.0)) + 1).sum())
    return bits


def bucket(v, most):
    return np.minimum(np.log2(v + 1.0).astype(np.int64), most)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("store")
    p.add_argument("--prototype", default="optical-depth", choices=sorted(PROTOTYPES))
    p.add_argument("--step", type=float, default=0.006)
    a = p.parse_args()
    e = raf.open(a.store).single()
    codes, _, _ = PROTOTYPES[a.prototype](e.attenuation, e.transmittance, step=a.step)
    float32 = e.attenuation.size * 4 + e.transmittance.size * 4
    planes = [split_image(codes[..., k]) for k in range(codes.shape[2])]
    png = sum(len(encode_png(pl, level=9, **PNG_OPTIONS)) for pl in planes)
    xz = len(lzma.compress(b"".join(pl.tobytes() for pl in planes),
                           preset=9 | lzma.PRESET_EXTREME))
    alone = with_context = with_bin = adaptive = adaptive_few = 0.0
    q = codes.astype(np.int64)
    for k in range(q.shape[2]):
        pred = median_edge(q[..., k])
        residual = q[..., k] - pred
        A, B, C = neighbours(q[..., k])
        context = bucket(np.abs(A - C) + np.abs(B - C) + np.abs(A - B), 7) * 16 + bucket(pred, 8)
        previous = bucket(q[..., k - 1], 7) if k else np.zeros_like(pred)
        alone += conditional_bits(residual, np.zeros_like(residual))
        with_context += conditional_bits(residual, context)
        with_bin += conditional_bits(residual, context * 8 + previous)
        adaptive += binarised_bits(residual, context * 8 + previous)
        adaptive_few += binarised_bits(residual, context)
    print("%s %s step %g: ratio to float32 F+T: PNG planes %.1f, lzma %.1f, median-edge "
          "entropy %.1f, with %d contexts %.1f, with the previous bin too %.1f; adaptive "
          "binary arithmetic coder of the binarised residuals in the %d contexts %.1f, in those "
          "with the previous bin %.1f"
          % (os.path.basename(a.store.rstrip("/")), a.prototype, a.step, float32 / png,
             float32 / xz, float32 / (alone / 8), 8 * 9, float32 / (with_context / 8),
             float32 / (with_bin / 8), 8 * 9, float32 / (adaptive_few / 8),
             float32 / (adaptive / 8)))


if __name__ == "__main__":
    main()
