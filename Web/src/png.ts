// A strict decoder for the gray PNG planes of a RAF store (docs/format.md, "PNG planes").
//
// Browsers turn 16-bit PNGs into 8 bits when they go through <img> or a 2D canvas, so the
// viewer decodes the bytes itself: chunks with their CRCs, the zlib stream (the browser's own
// DecompressionStream when it has one, else fflate), and the five row filters. Everything the
// format lets a reader refuse is refused with a message that says what is wrong.

import { unzlibSync } from "fflate";

export class PngError extends Error {}

export interface PngHeader {
  width: number;
  height: number;
  bitDepth: number;
  colorType: number;
  interlace: number;
}

const SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];
const COLOR_TYPES: Record<number, string> = {
  0: "gray", 2: "RGB", 3: "palette", 4: "gray + alpha", 6: "RGBA",
};

let crcTable: Uint32Array | null = null;

function crc32(bytes: Uint8Array, start: number, end: number): number {
  if (!crcTable) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  let c = 0xffffffff;
  for (let i = start; i < end; i++) c = crcTable[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

function u32(b: Uint8Array, i: number): number {
  return ((b[i] << 24) | (b[i + 1] << 16) | (b[i + 2] << 8) | b[i + 3]) >>> 0;
}

/** The header and the concatenated IDAT data of a PNG, every chunk's CRC checked. */
export function parsePng(bytes: Uint8Array): { header: PngHeader; idat: Uint8Array } {
  if (bytes.length < 8 || SIGNATURE.some((v, i) => bytes[i] !== v)) {
    throw new PngError("not a PNG file (bad signature)");
  }
  let pos = 8;
  let header: PngHeader | null = null;
  const parts: Uint8Array[] = [];
  let total = 0;
  let ended = false;
  while (pos < bytes.length) {
    if (pos + 12 > bytes.length) throw new PngError("truncated PNG (chunk header cut off)");
    const length = u32(bytes, pos);
    const type = String.fromCharCode(bytes[pos + 4], bytes[pos + 5], bytes[pos + 6], bytes[pos + 7]);
    const dataStart = pos + 8;
    const dataEnd = dataStart + length;
    if (dataEnd + 4 > bytes.length) throw new PngError(`truncated PNG (chunk ${type} cut off)`);
    if (crc32(bytes, pos + 4, dataEnd) !== u32(bytes, dataEnd)) {
      throw new PngError(`corrupt PNG: CRC mismatch in chunk ${type}`);
    }
    if (type === "IHDR") {
      if (length !== 13) throw new PngError("corrupt PNG: IHDR of the wrong length");
      header = {
        width: u32(bytes, dataStart),
        height: u32(bytes, dataStart + 4),
        bitDepth: bytes[dataStart + 8],
        colorType: bytes[dataStart + 9],
        interlace: bytes[dataStart + 12],
      };
    } else if (type === "IDAT") {
      parts.push(bytes.subarray(dataStart, dataEnd));
      total += length;
    } else if (type === "IEND") {
      ended = true;
      break;
    }
    pos = dataEnd + 4;
  }
  if (!header) throw new PngError("corrupt PNG: no IHDR chunk");
  if (!ended) throw new PngError("truncated PNG (no IEND chunk)");
  if (!parts.length) throw new PngError("corrupt PNG: no image data (IDAT)");
  const idat = parts.length === 1 ? parts[0] : new Uint8Array(total);
  if (parts.length > 1) {
    let o = 0;
    for (const p of parts) {
      idat.set(p, o);
      o += p.length;
    }
  }
  return { header, idat };
}

/** Inflate a zlib stream that must give exactly ``expected`` bytes. */
export async function inflate(data: Uint8Array, expected: number): Promise<Uint8Array> {
  let out: Uint8Array;
  if (typeof DecompressionStream !== "undefined") {
    out = new Uint8Array(expected);
    let filled = 0;
    try {
      const stream = new Blob([data as BlobPart]).stream().pipeThrough(new DecompressionStream("deflate"));
      const reader = stream.getReader();
      for (;;) {
        const { done, value } = await reader.read();
        if (done) break;
        if (filled + value.length > expected) {
          await reader.cancel();
          throw new PngError(`corrupt PNG: the image data is longer than the header promises (${expected} bytes)`);
        }
        out.set(value, filled);
        filled += value.length;
      }
    } catch (e) {
      if (e instanceof PngError) throw e;
      throw new PngError(`corrupt PNG: bad zlib stream (${(e as Error).message || e})`);
    }
    if (filled !== expected) {
      throw new PngError(`corrupt PNG: the image data holds ${filled} bytes, the header promises ${expected}`);
    }
    return out;
  }
  try {
    out = unzlibSync(data);
  } catch (e) {
    throw new PngError(`corrupt PNG: bad zlib stream (${(e as Error).message || e})`);
  }
  if (out.length !== expected) {
    throw new PngError(`corrupt PNG: the image data holds ${out.length} bytes, the header promises ${expected}`);
  }
  return out;
}

/** Undo the row filters of a gray 8- or 16-bit image; returns one sample per pixel. */
export function unfilter(raw: Uint8Array, h: PngHeader): Uint8Array | Uint16Array {
  const bpp = h.bitDepth / 8;
  const stride = h.width * bpp;
  const img = new Uint8Array(stride * h.height);
  let prev = new Uint8Array(stride); // the row above the first is zeros
  for (let y = 0; y < h.height; y++) {
    const f = raw[y * (stride + 1)];
    const src = y * (stride + 1) + 1;
    const dst = y * stride;
    const cur = img.subarray(dst, dst + stride);
    switch (f) {
      case 0:
        cur.set(raw.subarray(src, src + stride));
        break;
      case 1:
        for (let i = 0; i < stride; i++) cur[i] = raw[src + i] + (i >= bpp ? cur[i - bpp] : 0);
        break;
      case 2:
        for (let i = 0; i < stride; i++) cur[i] = raw[src + i] + prev[i];
        break;
      case 3:
        for (let i = 0; i < stride; i++) {
          cur[i] = raw[src + i] + (((i >= bpp ? cur[i - bpp] : 0) + prev[i]) >> 1);
        }
        break;
      case 4:
        for (let i = 0; i < stride; i++) {
          const a = i >= bpp ? cur[i - bpp] : 0;
          const b = prev[i];
          const c = i >= bpp ? prev[i - bpp] : 0;
          const p = a + b - c;
          const pa = Math.abs(p - a);
          const pb = Math.abs(p - b);
          const pc = Math.abs(p - c);
          cur[i] = raw[src + i] + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
        }
        break;
      default:
        throw new PngError(`corrupt PNG: unknown row filter ${f} in row ${y}`);
    }
    prev = cur;
  }
  if (bpp === 1) return img;
  const out = new Uint16Array(h.width * h.height);
  for (let i = 0, j = 0; i < out.length; i++, j += 2) out[i] = (img[j] << 8) | img[j + 1];
  return out;
}

/** Decode a gray PNG plane ``width`` pixels wide and one of ``heights`` high at ``bits`` bits. */
export async function decodeGrayPngRows(
  bytes: Uint8Array, width: number, heights: number[], bits: number,
): Promise<Uint8Array | Uint16Array> {
  const { header } = parsePng(bytes);
  const height = heights.includes(header.height) ? header.height : heights[0];
  return decodeGrayPng(bytes, width, height, bits);
}

/** Decode a gray PNG plane that must be ``width`` x ``height`` at ``bits`` bits. */
export async function decodeGrayPng(
  bytes: Uint8Array, width: number, height: number, bits: number,
): Promise<Uint8Array | Uint16Array> {
  const { header, idat } = parsePng(bytes);
  if (header.colorType !== 0) {
    throw new PngError(`not a gray PNG (colour type ${header.colorType}, ${COLOR_TYPES[header.colorType] || "unknown"})`);
  }
  if (header.bitDepth !== bits) {
    throw new PngError(`bit depth ${header.bitDepth}, the metadata says ${bits}`);
  }
  if (header.width !== width || header.height !== height) {
    throw new PngError(`${header.width} x ${header.height} pixels, the metadata says ${width} x ${height}`);
  }
  if (header.interlace !== 0) throw new PngError("interlaced PNG (the format allows none)");
  const raw = await inflate(idat, height * (width * (bits / 8) + 1));
  return unfilter(raw, header);
}
