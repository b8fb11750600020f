"""The compact encodings (``docs/format.md``, "Encodings"): round-trip bounds, model recovery,
the KDE formulas, the store API in every encoding, the Cinema index, and bad input.

Stated bounds, checked here:

* float32: exact.
* png16 / png8: every value within ``scale / Qf / 2`` of its plane (Qf = 65535 or 255, one less
  when +inf has the reserved code), plus float32 rounding of the result; +inf exact.
* gmm / gmm-fixed: on mixtures of well-separated components of the model's own form (means at
  least 7 sigma apart and 3.5 sigma inside the range), the count exactly, weights within 0.1 %
  of the pixel's light, means within 0.01 bin, sigmas within 2 %, and every F(k) within 0.5 %
  of the pixel's light, stored and decoded (16-bit parameters) as well as fitted. (The
  residue is the valley cut and the truncation at the range ends, not the quantisation.)
* kde: the decoded F equals the direct evaluation of the format's formulas within the
  quantisation of the estimates, pushed through the decoding matrix.
* Lossy encodings conserve light: ``|sum_k F^ + T^ - (sum_k F + T)|`` is at most the sum of
  the half-quanta of the planes involved.
"""

import json
import shutil
import zlib

import numpy as np
import pytest

from conftest import entry_fields, listing, run_cli

import raf
from raf import encodings
from raf.encodings import gmm, kde, planes
from raf.png import decode_png, encode_png

LOSSY = ("png16", "png8", "gmm", "gmm-fixed", "kde")
F32_EPS = 2.0 ** -24


def fields(bins=8, height=6, width=7, inf=True, ground_truth=True, seed=3, **kw):
    """A synthetic entry with channels; Tau holds +inf at one pixel (a sample of opacity 1)."""
    f = entry_fields(height=height, width=width, bins=bins, seed=seed, ground_truth=ground_truth)
    f["optical_depth"] = f["optical_depth"].copy()
    if inf:
        f["optical_depth"][1, 2, bins // 2] = np.inf
    f.update(kw)
    return f


def write(tmp_path, encoding, name="s.raf", params=None, **kw):
    return raf.write_store(tmp_path / name, [fields(**kw)], encoding=encoding,
                           encoding_params=params).single()


# --------------------------------------------------------------------------- png16 / png8

@pytest.mark.parametrize("encoding", ["png16", "png8"])
def test_png_round_trip_within_half_a_quantum_per_plane(tmp_path, encoding):
    src = fields()
    e = write(tmp_path, encoding)
    assert e.encoding == encoding and e.meta["format_version"] == 2
    for name in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
        got = getattr(e, name)
        want = np.asarray(src[name], np.float32)
        assert got.dtype == np.float32 and got.shape == want.shape and not got.flags.writeable
        record = e.meta["arrays"][name]
        assert record["encoding"] == encoding and record["bits"] == (16 if encoding == "png16"
                                                                     else 8)
        bounds = np.array(planes.bound(record))
        w = want.reshape(want.shape[0], want.shape[1], -1).astype(np.float64)
        g = got.reshape(w.shape).astype(np.float64)
        finite = np.isfinite(w)
        assert np.array_equal(np.isposinf(g), np.isposinf(w))
        err = np.where(finite, np.abs(g - np.where(finite, w, 0)), 0)
        limit = bounds[None, None, :] * (1 + 1e-12) + F32_EPS * np.abs(np.where(finite, w, 0))
        assert (err <= limit).all(), (name, err.max(), limit.min())
        # The bound is the spec's: scale = max - min of the plane's finite values.
        lo = np.where(finite, w, np.inf).min(axis=(0, 1))
        hi = np.where(finite, w, -np.inf).max(axis=(0, 1))
        assert np.allclose(record["scale"], hi - lo) and np.allclose(record["offset"], lo)
        assert record["posinf"] == (name == "optical_depth")


def test_png_plane_files_on_disk(tmp_path):
    e = write(tmp_path, "png16", bins=3)
    names = sorted(p.relative_to(e.path).as_posix() for p in e.path.rglob("*.png"))
    assert names == ["attenuation/bin_000.png", "attenuation/bin_001.png",
                     "attenuation/bin_002.png", "depth_moment/bin_000.png",
                     "depth_moment/bin_001.png", "depth_moment/bin_002.png", "ground_truth.png",
                     "optical_depth/bin_000.png", "optical_depth/bin_001.png",
                     "optical_depth/bin_002.png", "transmittance.png"]
    image = raf.read_png(e.path / "attenuation" / "bin_001.png")
    assert image.dtype == np.uint16 and image.shape == (6, 7)
    rec = e.meta["arrays"]["attenuation"]
    q = np.floor((np.asarray(fields(bins=3)["attenuation"][..., 1], np.float64) - rec["offset"][1])
                 / rec["scale"][1] * 65535 + 0.5)
    assert np.array_equal(image, q)  # round to nearest, as the format says
    # The PNG is big-endian 16-bit gray: the first pixel's bytes after unfiltering.
    assert raf.png.read_png_header(e.path / "attenuation" / "bin_001.png") == (7, 6, 16, 0)


def test_png_keeps_zero_and_faint_bins(tmp_path):
    f = fields(inf=False)
    f["attenuation"] = f["attenuation"].copy()
    f["attenuation"][..., 0] *= 1e-4  # a faint bin keeps its relative precision
    f["attenuation"][2, 3, :] = 0.0
    e = raf.write_store(tmp_path / "z.raf", [f], encoding="png8").single()
    assert (e.attenuation[2, 3] == 0).all()
    faint = np.abs(e.attenuation[..., 0] - np.float32(f["attenuation"][..., 0]))
    assert faint.max() <= f["attenuation"][..., 0].max() / 255 / 2 * 1.0001


def test_png_idempotent_and_verbatim_copy(tmp_path):
    e = write(tmp_path, "png8")
    again = raf.encode(e, tmp_path / "again.raf", "png8", level=6).single()
    assert np.array_equal(again.attenuation, e.attenuation)
    same = raf.encode(e, tmp_path / "same.raf", "png8").single()
    for p in e.path.rglob("*.png"):
        assert (same.path / p.relative_to(e.path)).read_bytes() == p.read_bytes()


# --------------------------------------------------------------------------- gmm

def _mixture(bins, comps, sigma_fixed=None, seed=0, pixels=60):
    """Pixels of known mixtures of the model's own form; return (F, count, w, mu, sd)."""
    rng = np.random.default_rng(seed)
    k = len(comps)
    count = np.zeros(pixels, np.int64)
    w = np.zeros((pixels, k))
    mu = np.zeros((pixels, k))
    sd = np.zeros((pixels, k))
    for p in range(pixels):
        c = rng.integers(1, k + 1)
        count[p] = c
        for j in range(c):
            lo, hi, s_lo, s_hi = comps[j]
            s = sigma_fixed if sigma_fixed is not None else rng.uniform(s_lo, s_hi)
            mu[p, j], sd[p, j] = rng.uniform(lo, hi), s
            w[p, j] = rng.uniform(0.05, 0.9 / k)
    f = gmm.evaluate(count, w, mu, np.where(sd > 0, sd, 1.0), bins)
    return f, count, w, mu, sd


GMM_CASES = {
    16: [(3.5, 4.5, 0.6, 1.0), (11.5, 12.5, 0.6, 1.0)],
    64: [(8.0, 12.0, 1.0, 2.0), (30.0, 34.0, 1.0, 2.0), (52.0, 56.0, 1.0, 2.0)],
}


@pytest.mark.parametrize("bins", sorted(GMM_CASES))
def test_gmm_recovers_known_mixtures(tmp_path, bins):
    f, count, w, mu, sd = _mixture(bins, GMM_CASES[bins], seed=bins)
    k = len(GMM_CASES[bins])
    got = gmm.fit(f, components=k + 1)
    assert np.array_equal(got[0], count)
    total = f.sum(axis=1, keepdims=True)
    for j in range(k):
        use = count > j
        assert (np.abs(got[1][use, j] - w[use, j]) <= 1e-3 * total[use, 0]).all()
        assert np.abs(got[2][use, j] - mu[use, j]).max() <= 0.01
        assert np.abs(got[3][use, j] / sd[use, j] - 1).max() <= 0.02
    fitted = gmm.evaluate(got[0], got[1], got[2], got[3], bins)
    assert (np.abs(fitted - f) <= 5e-3 * total).all()
    # Through the store: quantised parameters, evaluated at the bin centres.
    height, width = 6, 10
    fl = f.reshape(height, width, bins).astype(np.float32)
    e = raf.write_store(tmp_path / "g.raf", [dict(
        fields(bins=bins, height=height, width=width), attenuation=fl,
        transmittance=1 - fl.sum(axis=2))], encoding="gmm",
        encoding_params={"components": k + 1}).single()
    assert (np.abs(e.attenuation - fl) <= 5e-3 * total.reshape(height, width, 1)).all()
    assert np.array_equal(raf.read_png(e.path / "attenuation" / "count.png"),
                          count.reshape(height, width))


def test_gmm_fixed_recovers_mixtures_of_one_sigma(tmp_path):
    bins, s = 16, 0.9
    f, count, w, mu, _ = _mixture(bins, GMM_CASES[bins], sigma_fixed=s, seed=5)
    fl = f.reshape(6, 10, bins).astype(np.float32)
    data = dict(fields(bins=bins, height=6, width=10), attenuation=fl,
                transmittance=1 - fl.sum(axis=2))
    e = raf.write_store(tmp_path / "g.raf", [data], encoding="gmm-fixed",
                        encoding_params={"sigma": s, "components": 2}).single()
    assert e.meta["arrays"]["attenuation"]["sigma"] == s
    assert "sigma" not in {p.name.split("_")[0] for p in (e.path / "attenuation").iterdir()}
    assert (np.abs(e.attenuation - fl) <= 5e-3 * fl.sum(axis=2, keepdims=True)).all()
    auto = raf.write_store(tmp_path / "a.raf", [data], encoding="gmm-fixed").single()
    chosen = auto.meta["arrays"]["attenuation"]["sigma"]
    assert chosen in gmm.sigma_grid(bins) and abs(chosen / s - 1) < 0.15


def test_gmm_limits_components_and_conserves_light(tmp_path):
    e = write(tmp_path, "gmm", params={"components": 2}, bins=12, inf=False)
    src = fields(bins=12, inf=False)
    count = raf.read_png(e.path / "attenuation" / "count.png")
    assert count.max() <= 2
    rec = e.meta["arrays"]["attenuation"]
    slack = sum(planes.bound(rec["weight"])) + planes.bound(e.meta["arrays"]["transmittance"])[0]
    total = e.attenuation.sum(axis=2, dtype=np.float64) + e.transmittance
    want = src["attenuation"].sum(axis=2) + src["transmittance"]
    assert np.abs(total - want).max() <= slack + 1e-6


def test_gmm_evaluation_is_stable_for_tiny_sigma_and_far_means():
    out = gmm.evaluate(np.array([1, 1]), np.array([[0.5], [0.25]]), np.array([[-40.0], [3.5]]),
                       np.array([[0.01], [1e-6]]), 8)
    assert np.isfinite(out).all()
    assert out[0, 0] == pytest.approx(0.5) and out[1, 3] == pytest.approx(0.25)


# --------------------------------------------------------------------------- kde

def _direct_kde(f, m, h):
    """The format's formulas with plain loops and the unstabilised kernel."""
    n = f.shape[-1]
    c = [k + 0.5 for k in range(n)]
    x = [(i + 0.5) * n / m for i in range(m)]

    def phi(d):
        return np.exp(-d * d / (2 * h * h))

    est = np.zeros(f.shape[:-1] + (m,))
    for i in range(m):
        for k in range(n):
            est[..., i] += f[..., k] * phi(x[i] - c[k]) / sum(phi(xx - c[k]) for xx in x)
    out = np.zeros(f.shape)
    rows = np.zeros(n)
    for k in range(n):
        for i in range(m):
            b = phi(c[k] - x[i]) / sum(phi(cc - x[i]) for cc in c)
            out[..., k] += est[..., i] * b
            rows[k] += b
    return est, out, rows


@pytest.mark.parametrize("bins,m,h", [(16, 8, 1.0), (16, 5, 1.7), (10, 10, 0.6)])
def test_kde_matches_direct_evaluation(tmp_path, bins, m, h):
    src = fields(bins=bins)
    e = write(tmp_path, "kde", params={"estimates": m, "bandwidth": h}, bins=bins)
    est, want, rows = _direct_kde(np.asarray(src["attenuation"], np.float64), m, h)
    rec = e.meta["arrays"]["attenuation"]
    assert rec["bandwidth"] == h and len(rec["estimates"]["files"]) == m
    # Stored estimates: the direct ones within half a quantum.
    stored = np.stack([planes.dequantize(raf.read_png(e.path / name), o, s, 16)
                       for name, o, s in zip(rec["estimates"]["files"],
                                             rec["estimates"]["offset"],
                                             rec["estimates"]["scale"])], axis=2)
    q = np.array(planes.bound(rec["estimates"]))
    assert (np.abs(stored - est) <= q * (1 + 1e-9) + 1e-15).all()
    limit = rows * q.max() * (1 + 1e-9) + F32_EPS * np.abs(want) + 1e-12
    assert (np.abs(e.attenuation - want) <= limit).all()
    # Light is conserved: sum_m E = sum_k F = sum_k F^ (up to quantisation).
    assert np.allclose(est.sum(axis=2), src["attenuation"].sum(axis=2))
    assert np.abs(e.attenuation.sum(axis=2) - src["attenuation"].sum(axis=2)).max() <= (
        q.sum() + 1e-6)


def test_kde_with_one_estimate_per_bin_and_narrow_kernel_is_near_lossless(tmp_path):
    src = fields(bins=8)
    e = write(tmp_path, "kde", params={"estimates": 8, "bandwidth": 0.05}, bins=8)
    q = max(planes.bound(e.meta["arrays"]["attenuation"]["estimates"]))
    assert np.abs(e.attenuation - src["attenuation"]).max() <= q * 1.001 + 1e-7


def test_kde_defaults():
    assert encodings.check_params("kde", None, 16, "x") == {
        "estimates": 8, "bandwidth": 0.6, "bits": 16, "level": 9}
    assert kde.default_estimates(1) == 1 and kde.default_bandwidth(64, 8) == 2.4


# --------------------------------------------------------------------------- API

@pytest.mark.parametrize("encoding", LOSSY)
def test_every_writer_takes_every_encoding(tmp_path, encoding):
    a = raf.write_store(tmp_path / "a.raf", [fields()], encoding=encoding).single()
    with raf.StoreWriter(tmp_path / "b.raf", encoding=encoding) as w:
        w.add(fields())
    b = raf.open(tmp_path / "b.raf").single()
    c = raf.append_entry(tmp_path / "c.raf", **fields(), encoding=encoding)
    d = raf.write_store(tmp_path / "d.raf", raf.EntryData(**fields(), encoding=encoding)).single()
    e = raf.write_store(tmp_path / "e.raf", raf.EntryData(**fields()), encoding=encoding).single()
    for x in (a, b, c, d, e):
        assert x.encoding == encoding and x.meta["encoding"] == encoding
        assert x.meta["format_version"] == 2
        assert np.array_equal(x.attenuation, a.attenuation)
        assert x.attenuation.shape == (6, 7, 8) and x.attenuation.dtype == np.float32
        assert x.ground_truth is not None and np.array_equal(x.ground_truth.rgb, a.ground_truth.rgb)
        img = raf.reconstruct(x, "viridis")
        assert img.shape == (6, 7, 3) and np.isfinite(img).all()


def test_float32_stays_format_version_1(tmp_path):
    e = write(tmp_path, "float32")
    assert e.meta["format_version"] == 1 and "encoding_params" not in e.meta
    assert all("encoding" not in r for r in e.meta["arrays"].values())
    assert json.loads((e.path.parent / "raf.json").read_text())["format_version"] == 1


def test_encode_converts_stores_and_entries(tmp_path, series_path):
    out = raf.encode(series_path, tmp_path / "k.raf", "kde", estimates=2)
    assert len(out) == 4 and {e.encoding for e in out} == {"kde"}
    assert out.entries[0].encoding_params["estimates"] == 2
    one = raf.encode(raf.open(series_path).entries[1], tmp_path / "one.raf", "png16",
                     encoding_params={"level": 1})
    assert len(one) == 1 and one.single().encoding_params == {"level": 1}
    back = raf.encode(tmp_path / "k.raf", tmp_path / "f.raf")  # float32 by default
    assert back.entries[0].encoding == "float32" and back.entries[0].meta["format_version"] == 1
    # A kde entry copied in kde keeps its files: no second smoothing.
    again = raf.encode(tmp_path / "k.raf", tmp_path / "k2.raf", "kde", estimates=2)
    assert np.array_equal(again.entries[0].attenuation, out.entries[0].attenuation)
    nogt = raf.encode(tmp_path / "one.raf", tmp_path / "nogt.raf", "png8", ground_truth=False)
    assert nogt.single().ground_truth is None


def test_encode_refuses_bad_requests(tmp_path, store_path):
    with pytest.raises(raf.RafError, match="unknown encoding 'png12'"):
        raf.encode(store_path, tmp_path / "x.raf", "png12")
    with pytest.raises(raf.RafError, match="takes no parameter 'components'"):
        raf.encode(store_path, tmp_path / "x.raf", "png8", components=3)
    with pytest.raises(raf.RafError, match="'estimates' must be an integer in 1..3"):
        raf.encode(store_path, tmp_path / "x.raf", "kde", estimates=4)
    with pytest.raises(raf.RafError, match="'bandwidth'"):
        raf.encode(store_path, tmp_path / "x.raf", "kde", bandwidth=-1)
    with pytest.raises(raf.RafError, match="'sigma'"):
        raf.encode(store_path, tmp_path / "x.raf", "gmm-fixed", sigma="wide")
    with pytest.raises(raf.RafError, match="onto itself"):
        raf.encode(store_path, store_path, "png8", overwrite=True)
    assert not (tmp_path / "x.raf").exists()
    assert [n for n in listing(tmp_path) if n.startswith(".")] == []


def test_cli_encode(tmp_path, store_path):
    out = tmp_path / "c.raf"
    r = run_cli("encode", store_path, "--encoding", "gmm", "--components", "2", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stdout and raf.open(out).single().encoding_params["components"] == 2
    r = run_cli("encode", store_path, "--encoding", "png8", "--estimates", "3", "-o",
                tmp_path / "bad.raf")
    assert r.returncode == 2 and "takes no parameter 'estimates'" in r.stderr
    assert r.stderr.count("\n") == 1 and not (tmp_path / "bad.raf").exists()
    r = run_cli("encode", store_path, "--encoding", "png8", "-o", out)
    assert r.returncode == 2 and "already exists" in r.stderr
    r = run_cli("encode", tmp_path / "missing.raf", "--encoding", "png8", "-o", tmp_path / "m")
    assert r.returncode == 2 and "missing.raf" in r.stderr


def test_cinema_index(tmp_path, series_path, store_path):
    text = (series_path / "data.csv").read_text().splitlines()
    assert text[0] == "time,time_step,view,phi,theta,FILE,FILE_meta"
    # Every view of the series has the same camera: angles 0. No entry has a ground truth, so
    # each lists its preview.
    assert text[1:] == ["0.0,0,0,0.0,0.0,t000000_v000/preview.png,t000000_v000/meta.json",
                        "0.0,0,1,0.0,0.0,t000000_v001/preview.png,t000000_v001/meta.json",
                        "0.1,1,0,0.0,0.0,t000001_v000/preview.png,t000001_v000/meta.json",
                        "0.1,1,1,0.0,0.0,t000001_v001/preview.png,t000001_v001/meta.json"]
    one = (store_path / "data.csv").read_text().splitlines()
    assert one[1] == "0.0,0,0,0.0,0.0,t000000_v000/ground_truth.png,t000000_v000/meta.json"
    raf.append_entry(store_path, **entry_fields(2, 0))
    assert (store_path / "data.csv").read_text().splitlines()[-1] == (
        "0.2,2,0,0.0,0.0,t000002_v000/preview.png,t000002_v000/meta.json")


def _orbit_camera(phi, theta, up=(0.0, 0.0, 1.0), front=(0.0, -1.0, 0.0), r=4.0):
    """A camera at azimuth ``phi`` and elevation ``theta`` (degrees) about focal point (1, 2, 3),
    the azimuth counted right-handed about ``up`` from ``front``."""
    up, front = np.asarray(up), np.asarray(front)
    side = np.cross(up, front)  # front turned +90 degrees about up
    p, t = np.radians(phi), np.radians(theta)
    d = np.cos(t) * (np.cos(p) * front + np.sin(p) * side) + np.sin(t) * up
    f = np.array([1.0, 2.0, 3.0])
    return {"position": list(f + r * d), "focal_point": list(f), "view_up": list(up),
            "view_angle": 30.0, "parallel_projection": False, "parallel_scale": 1.0}


def test_cinema_view_angles(tmp_path):
    """phi/theta of data.csv are the cameras' azimuth and elevation about the first camera's
    up axis, from its direction (docs/format.md "data.csv"); an entry without one has none."""
    angles = [(0.0, 0.0), (90.0, 0.0), (225.0, 30.0), (300.0, -45.0), (10.0, 89.0)]
    entries = []
    for v, (phi, theta) in enumerate(angles):
        f = entry_fields(0, v)
        f["meta"] = dict(f["meta"], camera=_orbit_camera(phi, theta))
        entries.append(f)
    plain = entry_fields(1, 0)
    plain["meta"] = {k: x for k, x in plain["meta"].items() if k != "camera"}
    raf.write_store(tmp_path / "s.raf", entries + [plain])
    rows = (tmp_path / "s.raf" / "data.csv").read_text().splitlines()[1:]
    for row, (phi, theta) in zip(rows, angles):
        got = row.split(",")
        assert float(got[3]) == pytest.approx(phi, abs=1e-4), row
        assert float(got[4]) == pytest.approx(theta, abs=1e-4), row
    assert rows[-1] == "0.1,1,0,,,t000001_v000/preview.png,t000001_v000/meta.json"


# --------------------------------------------------------------------------- bad input

def _meta(entry):
    return json.loads((entry.path / "meta.json").read_text())


def _set_meta(entry, meta):
    (entry.path / "meta.json").write_text(json.dumps(meta))


@pytest.mark.parametrize("encoding", ["png16", "png8", "gmm", "kde"])
def test_truncated_png_names_file_and_entry(tmp_path, encoding):
    e = write(tmp_path, encoding)
    target = sorted((e.path / "attenuation").iterdir())[1]
    data = target.read_bytes()
    target.write_bytes(data[:len(data) // 2])
    with pytest.raises(raf.RafError) as info:
        raf.open(e.path.parent).single().attenuation
    msg = str(info.value)
    assert target.name in msg and "entry time step 0, view 0" in msg and "truncated" in msg


def test_corrupt_png_names_file_and_entry(tmp_path):
    e = write(tmp_path, "png16")
    target = e.path / "attenuation" / "bin_003.png"
    data = bytearray(target.read_bytes())
    data[45] ^= 0x10  # inside IDAT
    target.write_bytes(bytes(data))
    with pytest.raises(raf.RafError, match=r"bin_003\.png: corrupt PNG \(CRC mismatch.*"):
        raf.open(e.path).attenuation
    # The same corruption with a valid CRC reaches the zlib stream.
    data = bytearray(target.read_bytes())
    length = int.from_bytes(data[33:37], "big")
    payload = bytearray(data[41:41 + length])
    payload[2:6] = b"\xff\xff\xff\xff"
    fixed = bytes(data[:41]) + bytes(payload) + zlib.crc32(b"IDAT" + payload).to_bytes(4, "big") \
        + bytes(data[45 + length:])
    target.write_bytes(fixed)
    with pytest.raises(raf.RafError, match=r"bin_003\.png.*(corrupt|truncated)"):
        raf.open(e.path).attenuation


@pytest.mark.parametrize("encoding,missing", [("png16", "attenuation/bin_002.png"),
                                              ("png8", "transmittance.png"),
                                              ("gmm", "attenuation/count.png"),
                                              ("gmm", "attenuation/sigma_1.png"),
                                              ("kde", "attenuation/estimate_000.png")])
def test_missing_file_is_refused_on_open(tmp_path, encoding, missing):
    e = write(tmp_path, encoding)
    (e.path / missing).unlink()
    with pytest.raises(raf.RafError, match="%s, which does not exist" % missing):
        raf.open(e.path.parent)


def test_unknown_version_and_encoding(tmp_path):
    e = write(tmp_path, "png16")
    meta = _meta(e)
    _set_meta(e, dict(meta, format_version=3))
    with pytest.raises(raf.RafError, match="format_version 3 is not supported.*upgrade"):
        raf.open(e.path)
    _set_meta(e, dict(meta, encoding="png12"))
    with pytest.raises(raf.RafError, match="unknown encoding 'png12'"):
        raf.open(e.path)
    arrays = json.loads(json.dumps(meta["arrays"]))
    arrays["attenuation"]["encoding"] = "jpeg"
    _set_meta(e, dict(meta, arrays=arrays))
    with pytest.raises(raf.RafError, match="arrays.attenuation.encoding: unknown encoding 'jpeg'"):
        raf.open(e.path)
    _set_meta(e, dict(meta, format_version=1))
    with pytest.raises(raf.RafError, match="needs format_version 2"):
        raf.open(e.path)


def test_dims_disagreeing_with_the_payload(tmp_path):
    e = write(tmp_path, "png8")
    target = e.path / "attenuation" / "bin_000.png"
    target.write_bytes(encode_png(np.zeros((6, 8), np.uint8)))
    with pytest.raises(raf.RafError, match=r"bin_000\.png is 8x6, but the entry's size is 7x6"):
        raf.open(e.path)
    target.write_bytes(encode_png(np.zeros((6, 7), np.uint16)))
    with pytest.raises(raf.RafError, match=r"bin_000\.png must be a 8-bit gray PNG"):
        raf.open(e.path)
    meta = _meta(e)
    meta["arrays"]["attenuation"]["shape"] = [6, 7, 9]
    _set_meta(e, meta)
    with pytest.raises(raf.RafError, match=r"shape is \[6, 7, 9\], expected \[6, 7, 8\]"):
        raf.open(e.path)
    meta["arrays"]["attenuation"]["shape"] = [6, 7, 8]
    meta["arrays"]["attenuation"]["files"].pop()
    _set_meta(e, meta)
    with pytest.raises(raf.RafError, match="'files' must list 8 file names"):
        raf.open(e.path)


def test_nan_in_a_float_payload(tmp_path):
    e = write(tmp_path, "float32")
    path = e.path / "attenuation.f32"
    a = np.fromfile(path, "<f4")
    a[17] = np.nan
    a.tofile(path)
    with pytest.raises(raf.RafError, match=r"attenuation\.f32 holds NaN or infinity \(first at "
                                           r"pixel \(2, 0\)\)"):
        raf.open(e.path).attenuation
    tau = e.path / "optical_depth.f32"
    t = np.fromfile(tau, "<f4")
    assert np.isposinf(t).any()  # +inf is allowed in Tau ...
    raf.open(e.path).optical_depth
    t[0] = -np.inf
    t.tofile(tau)
    with pytest.raises(raf.RafError, match="optical_depth.f32 holds NaN or -inf"):
        raf.open(e.path).optical_depth  # ... -inf is not


def test_gmm_count_promising_more_components_than_stored(tmp_path):
    e = write(tmp_path, "gmm", params={"components": 2})
    count = raf.read_png(e.path / "attenuation" / "count.png").copy()
    count[4, 5] = 3
    (e.path / "attenuation" / "count.png").write_bytes(encode_png(count))
    with pytest.raises(raf.RafError) as info:
        raf.open(e.path).attenuation
    msg = str(info.value)
    assert "count.png promises 3 components at pixel (5, 4), but only 2 are stored" in msg
    assert "entry time step 0, view 0" in msg


def test_bad_plane_numbers_in_metadata(tmp_path):
    e = write(tmp_path, "gmm")
    meta = _meta(e)
    bad = json.loads(json.dumps(meta))
    bad["arrays"]["attenuation"]["sigma"]["offset"][0] = 0.0
    _set_meta(e, bad)
    with pytest.raises(raf.RafError, match="sigma: offsets must be > 0"):
        raf.open(e.path)
    bad = json.loads(json.dumps(meta))
    bad["arrays"]["transmittance"]["scale"] = [-1.0]
    _set_meta(e, bad)
    with pytest.raises(raf.RafError, match="scale must be >= 0"):
        raf.open(e.path)
    bad = json.loads(json.dumps(meta))
    bad["arrays"]["transmittance"]["offset"] = [1e39]
    _set_meta(e, bad)
    with pytest.raises(raf.RafError, match="within float32's range"):
        raf.open(e.path)
    bad = json.loads(json.dumps(meta))
    bad["arrays"]["attenuation"]["count"] = "../../etc/passwd"
    _set_meta(e, bad)
    with pytest.raises(raf.RafError, match="relative path inside the directory"):
        raf.open(e.path)


def test_png_decoder_refuses_a_decompression_bomb():
    image = encode_png(np.zeros((4, 4), np.uint8))
    big = zlib.compress(b"\0" * 10 ** 6)
    bomb = (image[:33] + len(big).to_bytes(4, "big") + b"IDAT" + big
            + zlib.crc32(b"IDAT" + big).to_bytes(4, "big") + image[-12:])
    with pytest.raises(raf.RafError, match="more than the 20 bytes"):
        decode_png(bomb, "bomb.png")


def test_adaptive_filter_round_trips_and_picks_per_row():
    rng = np.random.default_rng(1)
    image = np.cumsum(rng.integers(0, 3, (40, 30)), axis=1).astype(np.uint16) * 300
    image[::3] = rng.integers(0, 65535, (14, 30))
    for filters in raf.png.FILTERS:
        data = encode_png(image, filters=filters, level=9)
        assert np.array_equal(decode_png(data), image), filters
    raw = zlib.decompress(encode_png(image, filters="adaptive")[41:-16])
    kinds = {raw[y * 61] for y in range(40)}
    assert kinds <= {0, 1, 2} and len(kinds) > 1


def test_store_copy_of_a_damaged_lossy_entry_fails_cleanly(tmp_path):
    e = write(tmp_path, "kde")
    (e.path / "attenuation" / "estimate_001.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    with pytest.raises(raf.RafError, match="estimate_001.png"):
        raf.encode(tmp_path / "s.raf", tmp_path / "copy.raf", "kde")
    assert not (tmp_path / "copy.raf").exists()
    shutil.rmtree(tmp_path / "s.raf")
