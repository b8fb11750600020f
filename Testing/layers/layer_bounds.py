"""How far a lossy store's depth layers may decode from the float32 layers they were encoded
from, and how far their composition may then be from the float32 layers composed: the bound
each encoding documents for one value (docs/format.md, "Encodings"), read from the layer's own
records, carried through the contract's operator (F = F_f + T_f F_b, T = T_f T_b).

Each lossy encoding is held to its own bound because that is all it promises: a quantiser
rounds every value to its plane's grid (png16, png8: half a quantum of the plane's scale;
png16-log: a factor exp(step / 2) of the value; png-light: half a step of its light curve;
png-depth: F and T within its step), and a model (gmm, gmm-fixed, kde) keeps each pixel's
light (sum_k F) within its weights' or estimates' half-quanta and T within half a png16 quantum,
but says nothing of single bins, so for those only the light and T are bounded. A fixed
tolerance for all of them would be either too loose for png16 or too tight for png8.
Used by Testing/layers/test_layers_generate.py (Debian's Python) and
Testing/IO/test_layered_store_paraview.py (pvpython).
"""

import numpy as np

#: float32 rounding of a decoded value and of the float32 layers' own composition (the
#: compose-equals-unlayered check holds float32 to 1e-6)
SLACK = 1e-6
MODELS = ("gmm", "gmm-fixed", "kde")


def record_encoding(record):
    """The encoding of one array record (float32 records of format version 1 name none)."""
    return record.get("encoding", "float32")


def _planes(record):
    return np.asarray(record["scale"], np.float64)


def _quantum(bits, posinf=False):
    return 2.0 ** bits - (2.0 if posinf else 1.0)


def value_bound(record, original, F=None, T=None):
    """Largest |decoded - original| allowed, elementwise, for an array stored with ``record``
    from the float32 ``original`` (an (H, W, N) array per bin or an (H, W) one), or None where
    the encoding bounds no single value (a model's F). ``F`` and ``T`` are the float32 F and T
    of the same layer (png-depth's bound grows with |T + sum F - 1|)."""
    enc = record_encoding(record)
    v = np.abs(np.asarray(original, np.float64))
    if enc == "float32":
        return np.zeros_like(v)
    if enc in ("png16", "png8"):
        q = _planes(record) / _quantum(record["bits"], record.get("posinf", False)) / 2.0
        return np.broadcast_to(q if v.ndim == 3 else q[0], v.shape)
    if enc == "png16-log":
        # the step w per code is scale / Qf, Qf = 2^16 - 2 (2^16 - 3 with +inf)
        w = _planes(record) / (2.0 ** 16 - (3.0 if record.get("posinf") else 2.0))
        r = np.expm1((w if v.ndim == 3 else w[0]) / 2.0)
        return v * r
    if enc == "png-light":
        # codes uniform on G within half a step; G's slope is least at and above the knee,
        # a knee^(a - 1), so the light comes back within step / 2 / (a knee^(a - 1))
        a, knee = record["power"], record["knee"]
        return np.full(v.shape, record["step"] / 2.0 / (a * knee ** (a - 1.0)))
    if enc == "png-depth":
        total = np.asarray(T, np.float64) + np.asarray(F, np.float64).sum(axis=2)
        off = np.abs(total - 1.0)
        b = record["step"] + off
        return np.broadcast_to(b[..., None], v.shape) if v.ndim == 3 else b
    if enc in MODELS:
        return None
    raise AssertionError("no bound known for encoding %r" % enc)


def light_bound(record):
    """Largest |sum_k F^ - sum_k F| per pixel of a model record (a scalar): one half-quantum
    of each weight plane (gmm, gmm-fixed) or estimate plane (kde)."""
    planes = record["estimates"] if record_encoding(record) == "kde" else record["weight"]
    return float(np.sum(_planes(planes)) / _quantum(planes["bits"]) / 2.0)


def layer_bounds(records, F, T):
    """(eF, eT) of one layer: the bound of F per bin (None for a model), of its light sum_k F
    per pixel, and of T, from the layer's ``records`` (name -> record) and float32 F, T."""
    rf, rt = records["attenuation"], records["transmittance"]
    eF = value_bound(rf, F, F, T)
    eS = eF.sum(axis=2) if eF is not None else np.full(T.shape, light_bound(rf))
    return eF, eS, value_bound(rt, T, F, T)


def composed(Fs, Ts):
    """The layers (F, T) composed front to back, in double: F (H, W, N) and T (H, W)."""
    F = np.zeros_like(np.asarray(Fs[0], np.float64))
    T = np.ones_like(np.asarray(Ts[0], np.float64))
    for f, t in zip(Fs, Ts):
        F = F + T[..., None] * np.asarray(f, np.float64)
        T = T * np.asarray(t, np.float64)
    return F, T


def composed_bounds(true_layers, decoded_layers, bounds):
    """Bounds of |compose(decoded) - compose(true)| for F per bin (None for a model), for the
    light sum_k F and for T, from the per-layer bounds ``bounds`` [(eF, eS, eT), ...]: with
    P_l the light reaching layer l, P^_(l+1) - P_(l+1) = (P^_l - P_l) T^_l + P_l (T^_l - T_l),
    and F^ - F = sum_l (P^_l - P_l) F^_l + P_l (F^_l - F_l)."""
    shape = np.asarray(true_layers[0][1]).shape
    P, bP = np.ones(shape), np.zeros(shape)
    bF, bS = 0.0, np.zeros(shape)
    per_bin = all(b[0] is not None for b in bounds)
    for (F, T), (Fh, Th), (eF, eS, eT) in zip(true_layers, decoded_layers, bounds):
        Fh = np.asarray(Fh, np.float64)
        if per_bin:
            bF = bF + bP[..., None] * Fh + P[..., None] * eF
        bS = bS + bP * Fh.sum(axis=2) + P * eS
        bP = bP * np.asarray(Th, np.float64) + P * eT
        P = P * np.asarray(T, np.float64)
    return (bF if per_bin else None), bS, bP


def check_layers(entry, reference, what, names=("attenuation", "transmittance")):
    """Every layer of ``entry`` (a decoded lossy store) within its records' bound of the same
    layer of ``reference`` (the float32 store of the same RAF), and the composition of its
    layers within the composed bound of the float32 layers composed. Returns the largest
    error of the composed F (or light) and T, to show the check saw the encoding's loss."""
    records = entry.meta["depth_layers"]["arrays"]
    true, dec, bounds = [], [], []
    for l, (layer, ref) in enumerate(zip(entry.layers, reference.layers)):
        F, T = (np.asarray(ref.attenuation, np.float64), np.asarray(ref.transmittance, np.float64))
        Fh, Th = (np.asarray(layer.attenuation, np.float64),
                  np.asarray(layer.transmittance, np.float64))
        b = layer_bounds(records[l], F, T)
        for got, want, bound, n in ((Fh, F, b[0], "attenuation"), (Fh.sum(axis=2), F.sum(axis=2),
                                                                     b[1], "light"),
                                    (Th, T, b[2], "transmittance")):
            if bound is None:
                continue
            err = np.abs(got - want) - bound
            assert err.max() <= SLACK, "%s layer %d %s: %.3g beyond the encoding's bound" \
                % (what, l, n, err.max())
        true.append((F, T))
        dec.append((Fh, Th))
        bounds.append(b)
    bF, bS, bT = composed_bounds(true, dec, bounds)
    F, T = composed(*zip(*true))
    Fh, Th = composed(*zip(*dec))
    worst = {}
    for got, want, bound, n in ((Fh, F, bF, "attenuation"), (Fh.sum(axis=2), F.sum(axis=2), bS,
                                                             "light"), (Th, T, bT, "transmittance")):
        if bound is None:
            continue
        err = np.abs(got - want)
        excess = err - bound
        assert excess.max() <= 4 * SLACK, "%s composed %s: %.3g beyond the composed bound" \
            % (what, n, excess.max())
        worst[n] = float(err.max())
    return worst
