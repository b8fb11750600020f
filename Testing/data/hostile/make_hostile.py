"""Write the hostile-store corpus of the reader contract (docs/format.md, "Reading hostile
stores") into OUTDIR, with OUTDIR/manifest.json describing every case:

    /usr/bin/python3 Testing/data/hostile/make_hostile.py OUTDIR

Each case is a small store (a few KB; the large claims are made by the metadata, not the
files) that the Python reader, the C++ reader and the ParaView reader must all treat alike:
``decision`` is "accept" (every array decodes) or "refuse", ``keyword`` a phrase every reader's
one-line refusal contains (the message class), and ``names`` the file the message must name.
The corpus is generated, not committed, because some cases are links, FIFOs and sparse files
that git cannot hold; the same script also serves as the seed corpus of the mutation fuzzer.
"""

import json
import os
import shutil
import struct
import sys
import zlib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "Python"))

import raf  # noqa: E402

ENTRY = "t000000_v000"
CASES = []


def case(name, decision, keyword="", names="", open_path=None):
    CASES.append({"name": name, "decision": decision, "keyword": keyword, "names": names,
                  "path": open_path or name})


def fields(width=4, height=3, bins=2, seed=1, ground_truth=False):
    rng = np.random.default_rng(seed)
    F = rng.uniform(0.0, 0.3, (height, width, bins)).astype(np.float32)
    T = (1.0 - F.sum(axis=2)).astype(np.float32)
    out = dict(time_step=0, time=0.0, view=0, attenuation=F, transmittance=T,
               meta={"range": [0.0, 1.0]})
    if ground_truth:
        out["ground_truth"] = {"rgb": np.repeat(F.sum(axis=2)[..., None], 3, axis=2),
                               "transmittance": T, "color": [[0.0, 1.0, 1.0, 1.0]],
                               "opacity": [[0.0, 0.0], [1.0, 0.5]], "background": [0, 0, 0]}
    return out


def store(root, name, encoding="float32", **kw):
    path = root / name
    params = {"components": 2} if encoding.startswith("gmm") else None
    raf.write_store(path, [fields(**kw)], encoding=encoding, encoding_params=params)
    return path


def edit_meta(path, change, raw=None):
    meta = path / ENTRY / "meta.json"
    if raw is not None:
        meta.write_bytes(raw)
        return meta
    doc = json.loads(meta.read_text())
    change(doc)
    meta.write_text(json.dumps(doc))
    return meta


def png_chunk(kind, data):
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def tiny_png(width, height, bits=16):
    """A valid-looking PNG header claiming width x height, with a few bytes of image data."""
    ihdr = struct.pack(">IIBBBBB", width, height, bits, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr)
            + png_chunk(b"IDAT", zlib.compress(b"\0" * 64)) + png_chunk(b"IEND", b""))


def make(root):
    root = Path(root)
    if root.exists():
        shutil.rmtree(root)
    root.mkdir(parents=True)
    outside = root / "outside"
    outside.mkdir()

    for enc in ("float32", "png16", "gmm", "kde"):
        store(root, "valid_%s" % enc, enc, ground_truth=enc == "float32")
        case("valid_%s" % enc, "accept")

    # Claimed sizes: overflow-safe arithmetic against the documented limits.
    p = store(root, "huge_size")
    edit_meta(p, lambda d: d.update(size=[2 ** 28, 2 ** 28], bins=256) or [
        d["arrays"][k].update(shape=[2 ** 28, 2 ** 28] + ([256] if k != "transmittance" else []))
        for k in d["arrays"]])
    (p / ENTRY / "attenuation.f32").write_bytes(b"")
    case("huge_size", "refuse", "'size' must be", "meta.json")

    p = store(root, "too_many_values")
    edit_meta(p, lambda d: d.update(size=[65536, 65536], bins=1))
    case("too_many_values", "refuse", "values per array", "meta.json")

    p = store(root, "size_wraps_int32")
    edit_meta(p, lambda d: d.update(size=[2 ** 32 + 4, 3]))
    case("size_wraps_int32", "refuse", "'size' must be", "meta.json")

    p = store(root, "png_claims_more_than_it_holds", "png16", width=4, height=3, bins=2)
    w, h = 40000, 40000

    def big(d):
        d["size"] = [w, h]
        d["bins"] = 1
        for name, rec in d["arrays"].items():
            rec["shape"] = [h, w] + ([1] if name != "transmittance" else [])
            rec["files"] = rec["files"][:1]
            rec["offset"], rec["scale"] = rec["offset"][:1], rec["scale"][:1]
    edit_meta(p, big)
    for f in (p / ENTRY).rglob("*.png"):
        f.write_bytes(tiny_png(w, h))
    case("png_claims_more_than_it_holds", "refuse", "more than its", ".png")

    # JSON: depth, strictness, encoding.
    p = store(root, "deep_json")
    edit_meta(p, None, raw=b"[" * 200000 + b"]" * 200000)
    case("deep_json", "refuse", "not valid JSON", "meta.json")

    p = store(root, "deep_valid_json")
    edit_meta(p, lambda d: d.update(extra=json.loads("[" * 70 + "]" * 70)))
    case("deep_valid_json", "refuse", "not valid JSON", "meta.json")

    p = store(root, "deep_index_json")
    (p / "raf.json").write_text("{\"x\": " + "{\"a\": " * 100 + "1" + "}" * 100 + "}")
    case("deep_index_json", "refuse", "not valid JSON", "raf.json")

    for token in ("NaN", "Infinity", "-Infinity"):
        p = store(root, "token_%s" % token.strip("-").lower() + ("_neg" if "-" in token else ""))
        text = (p / ENTRY / "meta.json").read_text().replace('"time": 0.0', '"time": %s' % token)
        assert token in text
        edit_meta(p, None, raw=text.encode())
        case(p.name, "refuse", "not valid JSON", "meta.json")

    p = store(root, "utf8_bom")
    edit_meta(p, None, raw=b"\xef\xbb\xbf" + (p / ENTRY / "meta.json").read_bytes())
    case("utf8_bom", "accept")

    p = store(root, "not_utf8")
    edit_meta(p, None, raw=(p / ENTRY / "meta.json").read_bytes().replace(b'"range"', b'"r\xffe"', 1))
    case("not_utf8", "refuse", "not valid JSON", "meta.json")

    p = store(root, "empty_meta")
    edit_meta(p, None, raw=b"")
    case("empty_meta", "refuse", "not valid JSON", "meta.json")

    p = store(root, "array_top_level")
    edit_meta(p, None, raw=b"[1, 2]")
    case("array_top_level", "refuse", "must hold a JSON object", "meta.json")

    p = store(root, "duplicate_key_last_wins")
    text = (p / ENTRY / "meta.json").read_text()
    edit_meta(p, None, raw=text.replace('{', '{"bins": 999, ', 1).encode())
    case("duplicate_key_last_wins", "accept")

    p = store(root, "bins_float")
    edit_meta(p, lambda d: d.update(bins=2.0))
    case("bins_float", "refuse", "'bins' must be", "meta.json")

    p = store(root, "number_overflow")
    edit_meta(p, None, raw=(p / ENTRY / "meta.json").read_text()
              .replace('"time": 0.0', '"time": 1e400').encode())
    case("number_overflow", "refuse", "", "meta.json")

    p = store(root, "oversized_meta")
    meta = p / ENTRY / "meta.json"
    with open(meta, "r+b") as f:  # sparse: 17 MiB claimed, nothing written
        f.truncate(17 * 1024 * 1024)
    case("oversized_meta", "refuse", "more than the", "meta.json")

    # Names: one rule for both languages.
    for label, bad in (("trailing_slash", "attenuation.f32/"), ("dot_component", "./attenuation.f32"),
                       ("double_slash", "sub//attenuation.f32"), ("absolute", "/etc/passwd"),
                       ("dotdot", "../outside/x.f32"), ("nul_in_name", "atten\u0000uation.f32"),
                       ("backslash", "sub\\attenuation.f32")):
        p = store(root, "name_" + label)
        edit_meta(p, lambda d, bad=bad: d["arrays"]["attenuation"].update(file=bad))
        case(p.name, "refuse", "relative path inside the directory", "meta.json")

    p = store(root, "index_path_trailing_slash")
    doc = json.loads((p / "raf.json").read_text())
    doc["entries"][0]["path"] = ENTRY + "/"
    (p / "raf.json").write_text(json.dumps(doc))
    case(p.name, "refuse", "relative path inside the directory", "raf.json")

    # Links, FIFOs, devices.
    data = (root / "valid_float32" / ENTRY / "attenuation.f32").read_bytes()
    (outside / "attenuation.f32").write_bytes(data)
    p = store(root, "symlink_payload_out")
    (p / ENTRY / "attenuation.f32").unlink()
    os.symlink(outside / "attenuation.f32", p / ENTRY / "attenuation.f32")
    case(p.name, "refuse", "symbolic link", "attenuation.f32")

    p = store(root, "symlink_payload_in")
    os.rename(p / ENTRY / "attenuation.f32", p / ENTRY / "real.f32")
    os.symlink("real.f32", p / ENTRY / "attenuation.f32")
    case(p.name, "refuse", "symbolic link", "attenuation.f32")

    p = store(root, "symlink_png_plane", "png16")
    plane = p / ENTRY / "attenuation" / "bin_000.png"
    shutil.copy(plane, outside / "bin_000.png")
    plane.unlink()
    os.symlink(outside / "bin_000.png", plane)
    case(p.name, "refuse", "symbolic link", "bin_000.png")

    p = store(root, "symlink_plane_directory", "png16")
    shutil.move(str(p / ENTRY / "attenuation"), str(outside / "attenuation_planes"))
    os.symlink(outside / "attenuation_planes", p / ENTRY / "attenuation")
    case(p.name, "refuse", "symbolic link", "attenuation")

    p = store(root, "symlink_entry_directory")
    shutil.move(str(p / ENTRY), str(outside / "entry"))
    os.symlink(outside / "entry", p / ENTRY)
    case(p.name, "refuse", "symbolic link", ENTRY)

    p = store(root, "symlink_meta_dev_zero")
    (p / ENTRY / "meta.json").unlink()
    os.symlink("/dev/zero", p / ENTRY / "meta.json")
    case(p.name, "refuse", "symbolic link", "meta.json")

    p = store(root, "symlink_index")
    shutil.move(str(p / "raf.json"), str(outside / "raf.json"))
    os.symlink(outside / "raf.json", p / "raf.json")
    case(p.name, "refuse", "symbolic link", "raf.json")

    p = store(root, "fifo_meta")
    (p / ENTRY / "meta.json").unlink()
    os.mkfifo(p / ENTRY / "meta.json")
    case(p.name, "refuse", "a FIFO", "meta.json")

    p = store(root, "fifo_payload")
    (p / ENTRY / "attenuation.f32").unlink()
    os.mkfifo(p / ENTRY / "attenuation.f32")
    case(p.name, "refuse", "a FIFO", "attenuation.f32")

    p = store(root, "directory_as_payload")
    (p / ENTRY / "attenuation.f32").unlink()
    (p / ENTRY / "attenuation.f32").mkdir()
    case(p.name, "refuse", "a directory", "attenuation.f32")

    p = store(root, "gt_png_symlink", ground_truth=True)
    png = p / ENTRY / "ground_truth.png"
    shutil.copy(png, outside / "ground_truth.png")
    png.unlink()
    os.symlink(outside / "ground_truth.png", png)
    case(p.name, "refuse", "symbolic link", "ground_truth.png")

    # Damage the decoders must catch.
    p = store(root, "float32_truncated")
    f = p / ENTRY / "attenuation.f32"
    f.write_bytes(f.read_bytes()[:-4])
    case(p.name, "refuse", "bytes, expected", "attenuation.f32")

    p = store(root, "png_crc", "png16")
    f = p / ENTRY / "attenuation" / "bin_001.png"
    b = bytearray(f.read_bytes())
    b[40] ^= 0x10
    f.write_bytes(bytes(b))
    case(p.name, "refuse", "PNG", "bin_001.png")

    p = store(root, "gmm_count_too_high", "gmm")
    count = p / ENTRY / "attenuation" / "count.png"
    count.write_bytes(raf.encode_png(np.full((3, 4), 9, np.uint8)))
    case(p.name, "refuse", "promises", "count.png")

    # Depth layers (docs/format.md): their records and files under the same rules.
    def layered(name, encoding="float32"):
        path = root / name
        layers = []
        for seed in (2, 3):
            f = fields(seed=seed)
            layers.append({"attenuation": f["attenuation"], "transmittance": f["transmittance"]})
        raf.write_store(path, [dict(time_step=0, time=0.0, view=0, layers=layers,
                                    layer_boundaries=[0.0, 1.0, 2.0],
                                    meta={"range": [0.0, 1.0]})], encoding=encoding)
        return path

    for enc in ("float32", "png16"):
        layered("valid_layered_%s" % enc, enc)
        case("valid_layered_%s" % enc, "accept")

    p = layered("layer_name_dotdot")
    edit_meta(p, lambda d: d["depth_layers"]["arrays"][1]["attenuation"].update(
        file="../outside/x.f32"))
    case(p.name, "refuse", "relative path inside the directory", "meta.json")

    p = layered("layer_file_symlink")
    f = p / ENTRY / "layer_01" / "attenuation.f32"
    shutil.copy(f, outside / "layer_attenuation.f32")
    f.unlink()
    os.symlink(outside / "layer_attenuation.f32", f)
    case(p.name, "refuse", "symbolic link", "attenuation.f32")

    p = layered("layer_truncated")
    f = p / ENTRY / "layer_00" / "transmittance.f32"
    f.write_bytes(f.read_bytes()[:-4])
    case(p.name, "refuse", "bytes, expected", "transmittance.f32")

    p = layered("layer_count_mismatch")
    edit_meta(p, lambda d: d["depth_layers"].update(count=3, boundaries=[0.0, 1.0, 2.0, 3.0]))
    case(p.name, "refuse", "one per layer", "meta.json")

    p = store(root, "time_step_mismatch")
    edit_meta(p, lambda d: d.update(time_step=5))
    case(p.name, "refuse", "lists time step 0", "raf.json")

    (root / "manifest.json").write_text(json.dumps(CASES, indent=1))
    return CASES


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: make_hostile.py OUTDIR")
    print("%d cases in %s" % (len(make(sys.argv[1])), sys.argv[1]))
