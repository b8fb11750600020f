"""Fuzzing the readers: random truncations and bit flips of every file of a store, in every
encoding, must only ever raise :class:`raf.RafError` (or read back arrays of the right shape
and dtype). Never another exception, a hang, or a wrongly shaped array.

Seeded, and bounded in time (about 10 s in all): each encoding gets an equal share of
``BUDGET_S``. Besides plain bit flips (which a PNG's CRC catches), some mutations flip bits
inside a PNG chunk and then fix its CRC, so that damaged compressed data and damaged pixel
values (a GMM count above the stored components, say) reach the decoders too.
"""

import json
import time
import zlib

import numpy as np
import pytest

from conftest import entry_fields

import raf

ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde")
BUDGET_S = 10.0
SHAPES = {"attenuation": (5, 6, 4), "transmittance": (5, 6), "depth_moment": (5, 6, 4),
          "optical_depth": (5, 6, 4)}


def _fix_crc(data, rng):
    """Flip bits inside one chunk of a PNG and recompute that chunk's CRC."""
    pos, chunks = 8, []
    while pos + 12 <= len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        if pos + 12 + length > len(data):
            break
        chunks.append((pos, length))
        pos += 12 + length
    if not chunks:
        return data
    pos, length = chunks[rng.integers(len(chunks))]
    out = bytearray(data)
    for _ in range(rng.integers(1, 4)):
        i = pos + 4 + rng.integers(4 + max(length, 1))  # kind or payload
        if i < pos + 8 + length:
            out[i] ^= 1 << rng.integers(8)
    crc = zlib.crc32(bytes(out[pos + 4:pos + 8 + length])) & 0xFFFFFFFF
    out[pos + 8 + length:pos + 12 + length] = crc.to_bytes(4, "big")
    return bytes(out)


def _mutate(data, name, rng):
    kind = rng.integers(4)
    if kind == 0 or not data:  # truncate
        return data[:rng.integers(len(data) + 1)] if data else b"x"
    if kind == 3 and name.endswith(".png"):
        return _fix_crc(data, rng)
    out = bytearray(data)
    for _ in range(rng.integers(1, 4)):
        out[rng.integers(len(out))] ^= 1 << rng.integers(8)
    if kind == 2 and name.endswith(".json"):  # also a change of a digit, which stays JSON
        text = out.decode("latin-1")
        digits = [i for i, c in enumerate(text) if c.isdigit()]
        if digits:
            i = digits[rng.integers(len(digits))]
            text = text[:i] + str(rng.integers(10)) + text[i + 1:]
            out = bytearray(text.encode("latin-1"))
    return bytes(out)


def _read_everything(path):
    """Open and decode all of a store; check shapes when it works."""
    store = raf.open(path)
    for e in store:
        for name, shape in SHAPES.items():
            a = getattr(e, name)
            assert a.shape == shape and a.dtype == np.float32, (name, a.shape, a.dtype)
            if name != "optical_depth":
                assert np.isfinite(a).all(), name
            else:
                assert not np.isnan(a).any() and not np.isneginf(a).any()
        if e.ground_truth is not None:
            assert e.ground_truth.rgb.shape == (5, 6, 3)
            assert e.ground_truth.transmittance.shape == (5, 6)
        raf.reconstruct(e, "viridis")


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_fuzz_store_files(tmp_path, encoding):
    fields = entry_fields(height=5, width=6, bins=4, ground_truth=True, seed=11)
    fields["optical_depth"] = fields["optical_depth"].copy()
    fields["optical_depth"][0, 1, 2] = np.inf
    path = tmp_path / "f.raf"
    raf.write_store(path, [fields], encoding=encoding,
                    encoding_params={"components": 2} if encoding.startswith("gmm") else None)
    _read_everything(path)  # the intact store reads
    files = sorted(p for p in path.rglob("*") if p.is_file())
    originals = {p: p.read_bytes() for p in files}
    rng = np.random.default_rng(sum(map(ord, encoding)))
    deadline = time.monotonic() + BUDGET_S / len(ENCODINGS)
    tried = failed = 0
    while time.monotonic() < deadline or tried < 20:
        target = files[rng.integers(len(files))]
        target.write_bytes(_mutate(originals[target], target.name, rng))
        try:
            start = time.monotonic()
            _read_everything(path)
        except raf.RafError as exc:
            assert str(exc), "an empty error message"
            failed += 1
        except Exception as exc:  # noqa: BLE001 - the point of the test
            pytest.fail("%s: mutating %s raised %s: %s"
                        % (encoding, target.relative_to(path), type(exc).__name__, exc))
        finally:
            target.write_bytes(originals[target])
        assert time.monotonic() - start < 5, "reading a damaged store took too long"
        tried += 1
    assert failed > tried // 4, "most mutations should be detected (%d of %d)" % (failed, tried)


def test_fuzz_png_decoder_directly():
    rng = np.random.default_rng(7)
    images = [raf.encode_png(rng.integers(0, 65535, (9, 7)).astype(np.uint16),
                             filters="adaptive"),
              raf.encode_png(rng.integers(0, 255, (5, 4, 3)).astype(np.uint8), filters="paeth")]
    deadline = time.monotonic() + 1.5
    while time.monotonic() < deadline:
        data = images[rng.integers(len(images))]
        try:
            raf.png.decode_png(_mutate(data, "x.png", rng), "fuzz.png")
        except raf.RafError:
            pass


def test_fuzz_json_is_strict(tmp_path):
    path = tmp_path / "j.raf"
    raf.write_store(path, [entry_fields()], encoding="png8")
    meta = path / "t000000_v000" / "meta.json"
    doc = json.loads(meta.read_text())
    for bad in ({"bins": True}, {"size": [5.0, 4]}, {"encoding": None},
                {"encoding_params": []}, {"arrays": {"attenuation": []}}):
        meta.write_text(json.dumps(dict(doc, **bad)))
        with pytest.raises(raf.RafError):
            _read_everything(path)


def test_fuzz_hostile_corpus(tmp_path):
    """The hostile corpus (Testing/data/hostile) mutated with a fixed seed and count, as the C++
    fuzzer (rafStoreFuzz) does: only RafError, never another exception or a slow read."""
    import shutil
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "data" / "hostile"))
    import make_hostile
    cases = make_hostile.make(tmp_path / "corpus")
    stores = []
    for c in cases:
        root = tmp_path / "corpus" / c["name"]
        items = list(root.rglob("*"))
        if any(p.is_symlink() or not (p.is_file() or p.is_dir()) for p in items):
            continue
        if sum(p.stat().st_size for p in items if p.is_file()) > 1 << 20:
            continue
        stores.append((root, sorted(p for p in items if p.is_file()), c["decision"]))
    valid = [s for s in stores if s[2] == "accept"]
    rng = np.random.default_rng(20261215)
    tried = refused = 0
    for _ in range(600):
        pool = valid if rng.integers(4) else stores
        root, files, _ = pool[rng.integers(len(pool))]
        target = files[rng.integers(len(files))]
        original = target.read_bytes()
        target.write_bytes(_mutate(original, target.name, rng))
        start = time.monotonic()
        try:
            store = raf.open(root)
            for e in store:
                for name in SHAPES:
                    getattr(e, name)
                if e.ground_truth is not None:
                    e.ground_truth.rgb, e.ground_truth.transmittance  # noqa: B018
        except raf.RafError as exc:
            assert str(exc) and "\n" not in str(exc)
            refused += 1
        except Exception as exc:  # noqa: BLE001 - the point of the test
            pytest.fail("mutating %s raised %s: %s" % (target, type(exc).__name__, exc))
        finally:
            target.write_bytes(original)
        assert time.monotonic() - start < 10, "reading a damaged store took too long"
        tried += 1
    shutil.rmtree(tmp_path / "corpus", ignore_errors=True)
    print("python hostile-corpus fuzz: %d cases tried, %d refusals, %d read cleanly"
          % (tried, refused, tried - refused))
    assert refused > tried // 4
