"""PNG files with nothing but ``zlib`` and ``struct``.

The package must run in a bare ``pvpython`` and in CI without PIL, and the images it handles
are simple (ground truth, reconstructions, heat maps, screenshots to compare), so it carries
its own small codec: it writes 8-bit (and 16-bit) gray, RGB and RGBA, and reads every
non-interlaced PNG of bit depth 8 or 16 in any colour type, plus 8-bit palette images, with all
five row filters. Interlaced (Adam7) files and bit depths below 8 are refused with a clear
error rather than decoded wrongly. Rows are returned and written top row first, like the store.

The store's compact encodings (``docs/format.md``) keep every bin of a RAF as a gray PNG, so
both directions are vectorised: filters None, Sub and Up are undone with array operations over
whole rows (Average and Paeth, which the package never writes, byte by byte), and the
decompressed size is bounded by what the header promises, so a corrupt or hostile file cannot
make the reader allocate more than the image it describes.
"""

import struct
import zlib
from pathlib import Path

import numpy as np

from . import atomic
from .errors import RafError
from .image import to_uint8

SIGNATURE = b"\x89PNG\r\n\x1a\n"

#: PNG colour type -> (samples per pixel, allowed bit depths, name).
_COLOR_TYPES = {
    0: (1, (8, 16), "gray"),
    2: (3, (8, 16), "RGB"),
    3: (1, (8,), "palette"),
    4: (2, (8, 16), "gray+alpha"),
    6: (4, (8, 16), "RGBA"),
}
_TYPE_OF_CHANNELS = {1: 0, 2: 4, 3: 2, 4: 6}


def _chunk(kind, data):
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def _image_array(image, what):
    """``image`` as an (H, W, C) uint8 or uint16 array ready to encode."""
    a = np.asarray(image)
    if a.dtype != np.uint16:
        a = to_uint8(a, what)
    if a.ndim == 2:
        a = a[..., None]
    if a.ndim != 3 or a.shape[2] not in _TYPE_OF_CHANNELS or a.shape[0] < 1 or a.shape[1] < 1:
        raise RafError("%s: expected an image of shape (H, W), (H, W, 1), (H, W, 2), (H, W, 3) "
                       "or (H, W, 4), got %r" % (what, np.shape(image)))
    if a.shape[0] >= 2 ** 31 or a.shape[1] >= 2 ** 31:
        raise RafError("%s: %dx%d is too large for PNG" % (what, a.shape[1], a.shape[0]))
    return a


#: Filter names accepted by :func:`encode_png` -> PNG filter types tried on every row.
FILTERS = {"none": (0,), "sub": (1,), "up": (2,), "average": (3,), "paeth": (4,),
           "adaptive": (0, 1, 2)}


def _filtered(rows, bpp, kind):
    """Rows (H, stride) uint8 filtered with PNG filter ``kind`` (section 9 of the PNG spec).

    The encoder predicts from the *original* bytes, so every filter, Paeth included, is one
    vectorised expression here; only decoding needs the reconstructed neighbours.
    """
    if kind == 0:
        return rows.copy()
    r = rows.astype(np.int16)
    a = np.zeros_like(r)
    a[:, bpp:] = r[:, :-bpp]
    b = np.zeros_like(r)
    b[1:] = r[:-1]
    if kind == 1:
        pred = a
    elif kind == 2:
        pred = b
    elif kind == 3:
        pred = (a + b) >> 1
    else:
        c = np.zeros_like(r)
        c[1:, bpp:] = r[:-1, :-bpp]
        pa, pb, pc = np.abs(b - c), np.abs(a - c), np.abs(a + b - 2 * c)
        pred = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
    return ((r - pred) & 0xFF).astype(np.uint8)


def encode_png(image, what="image", *, filters="up", level=6, strategy=None):
    """The bytes of a PNG holding ``image``.

    ``image`` is (H, W) or (H, W, 1) gray, (H, W, 2) gray+alpha, (H, W, 3) RGB or (H, W, 4)
    RGBA, row 0 at the top. uint8 is written as 8-bit, uint16 as 16-bit (big-endian, as PNG
    stores it), floats as 8-bit by ``round(clamp(c, 0, 1) * 255)``.

    ``filters`` names the row filter (``FILTERS``): a fixed one, or ``"adaptive"``, which picks
    for every row the one of None, Sub and Up with the smallest sum of absolute (signed) filtered
    bytes, libpng's heuristic. The default "Up" is one subtraction and suits renderings; the
    store's bin images use ``"adaptive"`` with ``level=9`` and ``strategy=zlib.Z_FILTERED``,
    which measured smallest among the filters the package decodes fast
    (``Benchmarks/compression/png_filters.py``). ``level`` is zlib's 0..9.
    """
    a = _image_array(image, what)
    if filters not in FILTERS:
        raise RafError("%s: unknown PNG filter %r; one of %s"
                       % (what, filters, ", ".join(FILTERS)))
    if not (isinstance(level, int) and 0 <= level <= 9):
        raise RafError("%s: zlib level must be an integer 0..9, got %r" % (what, level))
    height, width, channels = a.shape
    depth = 16 if a.dtype == np.uint16 else 8
    rows = np.ascontiguousarray(a.astype(">u2") if depth == 16 else a)
    rows = rows.view(np.uint8).reshape(height, -1)
    bpp = channels * depth // 8
    kinds = FILTERS[filters]
    filtered = np.empty((height, rows.shape[1] + 1), np.uint8)
    if len(kinds) == 1:
        filtered[:, 0] = kinds[0]
        filtered[:, 1:] = _filtered(rows, bpp, kinds[0])
    else:
        candidates = [_filtered(rows, bpp, k) for k in kinds]
        cost = np.stack([np.abs(c.view(np.int8).astype(np.int32)).sum(axis=1)
                         for c in candidates])
        best = np.argmin(cost, axis=0)
        filtered[:, 0] = np.asarray(kinds, np.uint8)[best]
        for i, c in enumerate(candidates):
            chosen = best == i
            filtered[chosen, 1:] = c[chosen]
    header = struct.pack(">IIBBBBB", width, height, depth, _TYPE_OF_CHANNELS[channels], 0, 0, 0)
    compressor = zlib.compressobj(level, zlib.DEFLATED, 15, 9,
                                  zlib.Z_DEFAULT_STRATEGY if strategy is None else strategy)
    idat = compressor.compress(filtered.tobytes()) + compressor.flush()
    return b"".join((SIGNATURE, _chunk(b"IHDR", header), _chunk(b"IDAT", idat),
                     _chunk(b"IEND", b"")))


def write_png(path, image):
    """Write ``image`` (see :func:`encode_png`) to ``path`` atomically: the file appears
    complete or not at all, and the image is validated before anything is created."""
    data = encode_png(image, str(path))
    atomic.write_file(path, lambda f: f.write(data))


def _chunks(data, where):
    """Yield (kind, payload) for every chunk, checking lengths and CRCs."""
    pos = len(SIGNATURE)
    while pos < len(data):
        if pos + 8 > len(data):
            raise RafError("%s: truncated PNG (incomplete chunk header at byte %d)" % (where, pos))
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        end = pos + 12 + length
        if end > len(data):
            raise RafError("%s: truncated PNG (chunk %r at byte %d needs %d bytes, %d left)"
                           % (where, kind.decode("latin-1"), pos, length + 12, len(data) - pos))
        payload = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[end - 4:end])
        if zlib.crc32(kind + payload) & 0xFFFFFFFF != crc:
            raise RafError("%s: corrupt PNG (CRC mismatch in chunk %r at byte %d)"
                           % (where, kind.decode("latin-1"), pos))
        yield kind, payload
        pos = end


def _unfilter_avg(line, prior, bpp):
    out = bytearray(line)
    for i in range(min(bpp, len(out))):
        out[i] = (line[i] + (prior[i] >> 1)) & 0xFF
    for i in range(bpp, len(out)):
        out[i] = (line[i] + ((out[i - bpp] + prior[i]) >> 1)) & 0xFF
    return out


def _unfilter_paeth(line, prior, bpp):
    out = bytearray(line)
    for i in range(min(bpp, len(out))):  # a = c = 0, so the predictor is b
        out[i] = (line[i] + prior[i]) & 0xFF
    for i in range(bpp, len(out)):
        a, b, c = out[i - bpp], prior[i], prior[i - bpp]
        pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
        if pa <= pb and pa <= pc:
            pred = a
        elif pb <= pc:
            pred = b
        else:
            pred = c
        out[i] = (line[i] + pred) & 0xFF
    return out


def _unfilter(raw, height, stride, bpp, where):
    """Undo the per-row filters of the decompressed image data; return (H, stride) uint8.

    None, Sub and Up are vectorised (Sub is a running sum per byte position, which wraps
    modulo 256 in uint8); Average and Paeth depend on the reconstructed left neighbour through
    a non-linear step, so they run byte by byte.
    """
    if len(raw) != height * (stride + 1):
        raise RafError("%s: image data holds %d bytes, expected %d for %d rows of %d bytes"
                       "%s" % (where, len(raw), height * (stride + 1), height, stride + 1,
                               " - truncated?" if len(raw) < height * (stride + 1) else ""))
    rows = np.frombuffer(raw, np.uint8).reshape(height, stride + 1)
    kinds = rows[:, 0]
    if kinds.max(initial=0) > 4:
        y = int(np.argmax(kinds > 4))
        raise RafError("%s: corrupt PNG (row %d has filter type %d; only 0..4 exist)"
                       % (where, y, kinds[y]))
    if (kinds == 2).all():  # every row Up: a running sum down the columns (mod 256)
        return np.cumsum(rows[:, 1:], axis=0, dtype=np.uint8)
    if (kinds == 0).all():
        return rows[:, 1:].copy()
    out = np.empty((height, stride), np.uint8)
    prior = np.zeros(stride, np.uint8)
    for y in range(height):
        line, kind = rows[y, 1:], kinds[y]
        if kind == 0:
            out[y] = line
        elif kind == 1:
            out[y] = np.cumsum(line.reshape(-1, bpp), axis=0, dtype=np.uint8).reshape(-1)
        elif kind == 2:
            np.add(line, prior, out=out[y])
        elif kind == 3:
            out[y] = np.frombuffer(_unfilter_avg(line.tobytes(), prior.tobytes(), bpp), np.uint8)
        else:
            out[y] = np.frombuffer(_unfilter_paeth(line.tobytes(), prior.tobytes(), bpp), np.uint8)
        prior = out[y]
    return out


def read_png(path):
    """Read a PNG; return its pixels, row 0 at the top.

    Shape (H, W) for gray, (H, W, 2) gray+alpha, (H, W, 3) RGB, (H, W, 4) RGBA; dtype uint8 for
    8-bit files, uint16 for 16-bit ones. Palette images come back as RGB, or RGBA when they
    have a ``tRNS`` chunk. Anything unreadable raises :class:`~raf.RafError` naming the file.
    """
    where = str(path)
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise RafError("%s: file not found" % where) from None
    except IsADirectoryError:
        raise RafError("%s: is a directory, not a PNG file" % where) from None
    except OSError as exc:
        raise RafError("%s: cannot read: %s" % (where, exc.strerror)) from None
    return decode_png(data, where)


def _header(payload, where):
    """Validate an IHDR payload; return (width, height, depth, color_type)."""
    width, height, depth, color_type, compression, filtering, interlace = struct.unpack(
        ">IIBBBBB", payload)
    if color_type not in _COLOR_TYPES:
        raise RafError("%s: corrupt PNG (colour type %d does not exist)" % (where, color_type))
    channels, depths, type_name = _COLOR_TYPES[color_type]
    if depth not in depths:
        raise RafError("%s: %s PNGs of bit depth %d are not supported (supported: %s)"
                       % (where, type_name, depth, ", ".join(map(str, depths))))
    if compression != 0 or filtering != 0:
        raise RafError("%s: corrupt PNG (unknown compression %d or filter method %d)"
                       % (where, compression, filtering))
    if interlace == 1:
        raise RafError("%s: interlaced (Adam7) PNGs are not supported; save it without "
                       "interlacing" % where)
    if interlace != 0:
        raise RafError("%s: corrupt PNG (interlace method %d does not exist)" % (where, interlace))
    if width == 0 or height == 0 or width >= 2 ** 31 or height >= 2 ** 31:
        raise RafError("%s: corrupt PNG (size %dx%d)" % (where, width, height))
    return width, height, depth, color_type


def read_png_header(path):
    """The (width, height, bit depth, colour type) of a PNG, from its first 33 bytes only.

    The store reader checks every bin image against ``meta.json`` this way when an entry is
    opened, without decompressing anything. Raises :class:`~raf.RafError` naming the file.
    """
    where = str(path)
    try:
        with open(path, "rb") as f:
            data = f.read(33)
    except FileNotFoundError:
        raise RafError("%s: file not found" % where) from None
    except IsADirectoryError:
        raise RafError("%s: is a directory, not a PNG file" % where) from None
    except OSError as exc:
        raise RafError("%s: cannot read: %s" % (where, exc.strerror)) from None
    return parse_png_header(data, where)


def parse_png_header(data, where):
    """The (width, height, bit depth, colour type) of the PNG whose first bytes are ``data``
    (at least 33 of them: signature, IHDR and its CRC)."""
    if not data.startswith(SIGNATURE):
        raise RafError("%s: not a PNG file (bad signature)" % where)
    if len(data) < 33:
        raise RafError("%s: truncated PNG (no complete IHDR chunk)" % where)
    length, kind = struct.unpack(">I4s", data[8:16])
    if kind != b"IHDR" or length != 13:
        raise RafError("%s: corrupt PNG (first chunk is not a 13-byte IHDR)" % where)
    (crc,) = struct.unpack(">I", data[29:33])
    if zlib.crc32(data[12:29]) & 0xFFFFFFFF != crc:
        raise RafError("%s: corrupt PNG (CRC mismatch in chunk 'IHDR' at byte 8)" % where)
    return _header(data[16:29], where)


def _inflate(idat, expected, where):
    """Decompress the joined IDAT data, refusing more than ``expected`` bytes of output."""
    inflater = zlib.decompressobj()
    try:
        raw = inflater.decompress(idat, expected + 1)
    except zlib.error as exc:
        raise RafError("%s: corrupt PNG (image data does not decompress: %s)"
                       % (where, exc)) from None
    if len(raw) > expected:
        raise RafError("%s: corrupt PNG (image data decompresses to more than the %d bytes "
                       "its header promises)" % (where, expected))
    if not inflater.eof:
        raise RafError("%s: truncated PNG (image data holds %d bytes, expected %d - the "
                       "compressed stream ends early)" % (where, len(raw), expected))
    return raw


def decode_png(data, where="PNG data"):
    """Decode the bytes of a PNG file (see :func:`read_png`); ``where`` names it in errors."""
    if not data.startswith(SIGNATURE):
        raise RafError("%s: not a PNG file (bad signature)" % where)
    header = palette = transparency = None
    idat, ended = [], False
    for kind, payload in _chunks(data, where):
        if header is None:
            if kind != b"IHDR" or len(payload) != 13:
                raise RafError("%s: corrupt PNG (first chunk is not a 13-byte IHDR)" % where)
            header = _header(payload, where)
        elif kind == b"IDAT":
            idat.append(payload)
        elif kind == b"PLTE":
            palette = payload
        elif kind == b"tRNS":
            transparency = payload
        elif kind == b"IEND":
            ended = True
            break
        elif not kind[0] & 0x20:  # an unknown critical chunk (upper-case first letter)
            raise RafError("%s: unsupported critical PNG chunk %r"
                           % (where, kind.decode("latin-1")))
    if header is None:
        raise RafError("%s: truncated PNG (no IHDR chunk)" % where)
    if not ended:
        raise RafError("%s: truncated PNG (no IEND chunk)" % where)
    width, height, depth, color_type = header
    channels = _COLOR_TYPES[color_type][0]
    if not idat:
        raise RafError("%s: corrupt PNG (no IDAT chunk)" % where)
    bpp = channels * depth // 8
    raw = _inflate(b"".join(idat), height * (width * bpp + 1), where)
    pixels = _unfilter(raw, height, width * bpp, bpp, where)
    if depth == 16:
        image = pixels.view(">u2").astype(np.uint16).reshape(height, width, channels)
    else:
        image = pixels.reshape(height, width, channels)
    if color_type == 3:
        image = _apply_palette(image[..., 0], palette, transparency, where)
    elif channels == 1:
        image = image[..., 0]
    return image


def _apply_palette(indices, palette, transparency, where):
    if palette is None or len(palette) % 3 or not palette:
        raise RafError("%s: corrupt PNG (palette image without a valid PLTE chunk)" % where)
    table = np.frombuffer(palette, np.uint8).reshape(-1, 3)
    if transparency is not None:
        alpha = np.full(len(table), 255, np.uint8)
        given = np.frombuffer(transparency, np.uint8)[:len(table)]
        alpha[:len(given)] = given
        table = np.concatenate([table, alpha[:, None]], axis=1)
    if indices.max() >= len(table):
        raise RafError("%s: corrupt PNG (palette index %d beyond the %d colours of PLTE)"
                       % (where, indices.max(), len(table)))
    return table[indices]
