// The decoding worker: fetches payload files and turns them into planes, off the main thread so
// the page stays responsive however large the store. Messages: see ``protocol.ts``.

import { decodeGrayPng, decodeGrayPngRows, PngError } from "./png";
import { computeDepthOrder, planeValue } from "./order";
import { decodeDepth, decodeLightF, decodeLightT, dequantize, dequantizeLog, evaluateGmm, evaluateKde, joinLightCodes } from "./decoders";
import { modulateLayersInto, PixelLayer } from "./modulate";
import { momentsFromForms } from "./spread";
import type { CodeFile, LayeredRequest, ModelRequest, Planes, WorkerRequest, WorkerReply } from "./protocol";

const aborts = new Map<number, AbortController>();

async function fetchBytes(url: string, id: number): Promise<Uint8Array> {
  const ctl = new AbortController();
  aborts.set(id, ctl);
  let res: Response;
  try {
    res = await fetch(url, { signal: ctl.signal, cache: "no-cache" });
  } catch (e) {
    if (ctl.signal.aborted) throw new Error("cancelled");
    throw new Error(`could not be fetched (${(e as Error).message || e})`);
  }
  if (res.status === 404) throw new Error("missing file (HTTP 404)");
  if (!res.ok) throw new Error(`could not be fetched (HTTP ${res.status} ${res.statusText})`);
  try {
    return new Uint8Array(await res.arrayBuffer());
  } catch (e) {
    if (ctl.signal.aborted) throw new Error("cancelled");
    throw new Error(`download broke off (${(e as Error).message || e})`);
  } finally {
    aborts.delete(id);
  }
}

/** The codes of one gray PNG plane, its failures named by the file. */
async function codesOf(url: string, id: number, width: number, height: number, bits: number): Promise<Uint8Array | Uint16Array> {
  const bytes = await fetchBytes(url, id);
  try {
    return await decodeGrayPng(bytes, width, height, bits);
  } catch (e) {
    const name = url.replace(/^.*\/([^/]+\/[^/]+)$/, "$1");
    if (e instanceof PngError) throw new Error(`${name}: ${e.message}`);
    throw e;
  }
}

async function decodeModel(msg: ModelRequest): Promise<Float32Array[]> {
  const { width, height } = msg;
  const plane = async (f: CodeFile) => dequantize(await codesOf(f.url, msg.id, width, height, f.bits), f.offset, f.scale, f.bits, f.posinf);
  // png-light and png-depth: 8-bit planes of W x H or W x 2H (low bytes, then high bytes),
  // docs/format.md "png-light"
  const splitCodes = async (f: CodeFile) => {
    const bytes = await fetchBytes(f.url, msg.id);
    try {
      return joinLightCodes(await decodeGrayPngRows(bytes, width, [height, 2 * height], 8) as Uint8Array, width * height);
    } catch (e) {
      const name = f.url.replace(/^.*\/([^/]+\/[^/]+)$/, "$1");
      if (e instanceof PngError) throw new Error(`${name}: ${e.message}`);
      throw e;
    }
  };
  if (msg.encoding === "png-light") {
    const light = msg.light!;
    if (msg.files.length === 1) return [decodeLightT(await splitCodes(msg.files[0]), light.step, light.power, light.knee)];
    const q = await splitCodes(msg.files[0]);
    const qT = await splitCodes(msg.files[1]);
    return [decodeLightF(q, qT, light.step, light.power, light.knee)];
  }
  if (msg.encoding === "png-depth") {
    const codes: Uint16Array[] = [];
    for (const f of msg.files) codes.push(await splitCodes(f));
    const { F, T } = decodeDepth(codes, msg.depth!.step);
    return msg.depth!.transmittance ? [T] : F;
  }
  if (msg.encoding === "png16-log") {
    const f = msg.files[0];
    return [dequantizeLog(await codesOf(f.url, msg.id, width, height, f.bits), f.offset, f.scale, f.bits, f.posinf)];
  }
  if (msg.encoding === "kde") {
    const est: Float64Array[] = [];
    for (const f of msg.files) est.push(await plane(f));
    return evaluateKde(est, msg.bins, msg.bandwidth!);
  }
  const k = msg.components!;
  const count = (await codesOf(msg.count!, msg.id, width, height, 8)) as Uint8Array;
  const values: Float64Array[] = [];
  for (const f of msg.files) values.push(await plane(f));
  const sigma = msg.encoding === "gmm" ? values.slice(2 * k, 3 * k) : msg.sigma!;
  return evaluateGmm(count, values.slice(0, k), values.slice(k, 2 * k), sigma, msg.bins);
}

function modulateLayered(msg: LayeredRequest): { F: Float32Array[]; T: Float32Array } {
  const n = msg.factors.length;
  const px = msg.pixels;
  const F = Array.from({ length: n }, () => new Float32Array(px));
  const T = new Float32Array(px);
  const s = Float64Array.from(msg.factors);
  // one pixel's values of every layer, decoded as the Python reader decodes them
  const layers: PixelLayer[] = msg.layers.map((l) => ({
    F: new Float64Array(n), T: 0, D: l.D ? new Float64Array(n) : null, Tau: l.Tau ? new Float64Array(n) : null,
    M1: l.M1 ? new Float64Array(n) : null, M2: l.M2 ? new Float64Array(n) : null,
  }));
  const fill = (p: Planes, i: number, into: Float64Array) => {
    for (let k = 0; k < n; k++) into[k] = planeValue(p, k, i);
  };
  const out = new Float64Array(n);
  const one = new Float64Array(n);
  const step = Math.max(1, Math.floor(px / 20));
  for (let i = 0; i < px; i++) {
    msg.layers.forEach((l, j) => {
      const v = layers[j];
      fill(l.F, i, v.F as Float64Array);
      v.T = planeValue(l.T, 0, i);
      if (l.D) fill(l.D, i, v.D as Float64Array);
      if (l.Tau) fill(l.Tau, i, v.Tau as Float64Array);
      if (l.M1) fill(l.M1, i, v.M1 as Float64Array);
      if (l.M2) fill(l.M2, i, v.M2 as Float64Array);
      if (l.M1?.form) momentsFromForms(v.Tau!, v.M1 as Float64Array, v.M2 as Float64Array, n);
    });
    T[i] = modulateLayersInto(layers, s, msg.inner, out, one);
    for (let k = 0; k < n; k++) F[k][i] = out[k];
    if (i % step === 0) (self as unknown as Worker).postMessage({ type: "progress", id: msg.id, done: i / px });
  }
  return { F, T };
}

async function handle(msg: WorkerRequest): Promise<[WorkerReply, Transferable[]]> {
  if (msg.type === "png") {
    const bytes = await fetchBytes(msg.url, msg.id);
    let codes: Uint8Array | Uint16Array;
    try {
      codes = await decodeGrayPng(bytes, msg.width, msg.height, msg.bits);
    } catch (e) {
      if (e instanceof PngError) throw new Error(e.message);
      throw e;
    }
    // Sum of codes (for the histogram) and how many are the +inf code.
    const top = (1 << msg.bits) - 1;
    let sum = 0;
    let inf = 0;
    for (let i = 0; i < codes.length; i++) {
      const q = codes[i];
      if (msg.posinf && q === top) inf++;
      else sum += q;
    }
    return [{ type: "png", id: msg.id, ok: true, codes, sum, inf }, [codes.buffer]];
  }
  if (msg.type === "f32") {
    const bytes = await fetchBytes(msg.url, msg.id);
    const count = msg.shape.reduce((a, b) => a * b, 1);
    if (bytes.length !== 4 * count) {
      throw new Error(`holds ${bytes.length} bytes, shape [${msg.shape.join(", ")}] needs ${4 * count}`);
    }
    const all = new Float32Array(bytes.buffer, bytes.byteOffset, count);
    const n = msg.shape.length === 3 ? msg.shape[2] : 1;
    const pixels = count / n;
    const planes: Float32Array[] = [];
    const sums: number[] = [];
    for (let k = 0; k < n; k++) planes.push(new Float32Array(pixels));
    for (let k = 0; k < n; k++) sums.push(0);
    for (let p = 0, i = 0; p < pixels; p++) {
      for (let k = 0; k < n; k++, i++) {
        const v = all[i];
        if (!Number.isFinite(v) && !(msg.allowPosinf && v === Infinity)) {
          const y = Math.floor(p / msg.shape[1]);
          throw new Error(`holds ${Number.isNaN(v) ? "NaN" : v > 0 ? "+inf" : "-inf"} (first at row ${y})`);
        }
        planes[k][p] = v;
        if (v !== Infinity) sums[k] += v;
      }
    }
    return [{ type: "f32", id: msg.id, ok: true, planes, sums }, planes.map((p) => p.buffer)];
  }
  if (msg.type === "model") {
    const planes = await decodeModel(msg);
    const sums = planes.map((p) => {
      let s = 0;
      for (let i = 0; i < p.length; i++) if (p[i] !== Infinity) s += p[i];
      return s;
    });
    return [{ type: "model", id: msg.id, ok: true, planes, sums }, planes.map((p) => p.buffer)];
  }
  if (msg.type === "layered") {
    const r = modulateLayered(msg);
    return [{ type: "layered", id: msg.id, ok: true, F: r.F, T: r.T }, [...r.F.map((p) => p.buffer), r.T.buffer]];
  }
  if (msg.type === "order") {
    const order = computeDepthOrder(msg.F, msg.D, msg.pixels, (done) => {
      (self as unknown as Worker).postMessage({ type: "progress", id: msg.id, done });
    });
    // Hand the inputs back too: the main thread keeps them for the probe.
    const back = [...msg.F.planes, ...msg.D.planes].map((p) => p.buffer);
    return [{ type: "order", id: msg.id, ok: true, order, F: msg.F, D: msg.D },
      [...order.map((p) => p.buffer), ...back]];
  }
  throw new Error("unknown request");
}

self.onmessage = async (ev: MessageEvent) => {
  const msg = ev.data as WorkerRequest | { type: "cancel"; id: number };
  if (msg.type === "cancel") {
    aborts.get(msg.id)?.abort();
    return;
  }
  try {
    const [reply, transfer] = await handle(msg);
    (self as unknown as Worker).postMessage(reply, transfer);
  } catch (e) {
    (self as unknown as Worker).postMessage({
      type: msg.type, id: msg.id, ok: false, error: (e as Error).message || String(e),
    } as WorkerReply);
  }
};
