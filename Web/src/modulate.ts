// The opacity modulation methods for one pixel on the CPU, in double precision: a direct port of
// raf.layers, raf.consistent and raf.depthlayers (and, in each depth interval that carries the
// optical-depth moments, raf.spread: spread.ts), used by the pixel probe and, for method
// layered, by the workers (the other methods' images come from the same formulas in the
// fragment shader, renderer.ts).

import { spreadInto } from "./spread";

export type Method = "layers" | "depth" | "consistent" | "layered";

export const METHOD_NEEDS: Record<Method, string[]> = {
  layers: [],
  depth: ["depth_moment"],
  consistent: ["depth_moment", "optical_depth"],
  layered: ["depth_layers"],
};

export const METHOD_HELP: Record<Method, string> = {
  layers: "bins as layers in ascending scalar order (baseline; F and T only)",
  depth: "bins as layers in mean-depth order D/F; exact T' with optical_depth",
  consistent: "mean-depth layers reconciled with Tau, model residual carried over",
  layered: "each depth layer modulated with the best single-layer method, layers composed exactly",
};

export function bestMethod(channels: string[]): Method {
  for (const m of ["layered", "consistent", "depth", "layers"] as Method[]) {
    if (METHOD_NEEDS[m].every((c) => channels.includes(c))) return m;
  }
  return "layers";
}

const scaled = (tau: number, s: number) => (s === 0 ? 0 : s * tau);

/** Scratch arrays for one bin count, so that the workers' per-pixel loops allocate nothing. */
class Scratch {
  order: Int32Array;
  z: Float64Array;
  Fs: Float64Array;
  tau: Float64Array;
  vis: Float64Array;
  hid: Float64Array;
  M: Float64Array;
  M1: Float64Array;
  constructor(n: number) {
    this.order = new Int32Array(n);
    this.z = new Float64Array(n);
    this.Fs = new Float64Array(n);
    this.tau = new Float64Array(n);
    this.vis = new Float64Array(n);
    this.hid = new Float64Array(n);
    this.M = new Float64Array(n);
    this.M1 = new Float64Array(n);
  }
}

const scratches = new Map<number, Scratch>();
function scratchFor(n: number): Scratch {
  let s = scratches.get(n);
  if (!s) scratches.set(n, (s = new Scratch(n)));
  return s;
}

/** Optical depths of the layers ``Fs`` (front first) over transmittance T, into ``tau``. */
function layerDepths(Fs: Float64Array, T: number, tau: Float64Array, n: number): void {
  let reach = T;
  for (let p = n - 1; p >= 0; p--) {
    reach += Fs[p];
    let a = reach > 0 ? Fs[p] / reach : 0;
    a = Math.min(1, Math.max(0, a));
    tau[p] = -Math.log1p(-a);
  }
}

/** The bins in order of mean depth D/F (stable; bins with F = 0 last), into ``s.order``. */
function depthOrderInto(F: ArrayLike<number>, D: ArrayLike<number>, s: Scratch, n: number): void {
  const z = s.z;
  for (let k = 0; k < n; k++) {
    z[k] = F[k] > 0 ? D[k] / F[k] : Infinity;
    s.order[k] = k;
  }
  s.order.sort((a, b) => (z[a] < z[b] ? -1 : z[a] > z[b] ? 1 : a - b));
}

export function depthOrder(F: number[], D: number[]): number[] {
  const s = new Scratch(F.length);
  depthOrderInto(F, D, s, F.length);
  return Array.from(s.order);
}

/** Layers met in ``s.order``, each scaled by its bin's factor and composed: F' into ``out``,
 * returns T'. */
function inOrder(F: ArrayLike<number>, T: number, f: ArrayLike<number>, s: Scratch, n: number, out: Float64Array): number {
  const { order, Fs, tau } = s;
  for (let r = 0; r < n; r++) Fs[r] = F[order[r]];
  layerDepths(Fs, T, tau, n);
  let front = 0;
  for (let r = 0; r < n; r++) {
    const t = scaled(tau[r], f[order[r]]);
    out[order[r]] = Math.exp(-front) * -Math.expm1(-t);
    front += t;
  }
  return Math.exp(-front);
}

function exactT(Tau: ArrayLike<number>, f: ArrayLike<number>, n: number): number {
  let sum = 0;
  for (let k = 0; k < n; k++) sum += scaled(Tau[k], f[k]);
  return Math.exp(-sum);
}

/** The consistent model's layers (visible parts in depth order, then the hidden remainders)
 * composed with factors ``f`` of the ordered bins (all 1 when ``ones``): M(r) into ``M``. */
function model(s: Scratch, f: ArrayLike<number>, ones: boolean, n: number, M: Float64Array): void {
  const { vis, hid, order } = s;
  let front = 0;
  for (let r = 0; r < n; r++) {
    const x = ones ? vis[r] : scaled(vis[r], f[order[r]]);
    M[r] = Math.exp(-front) * -Math.expm1(-x);
    front += x;
  }
  for (let r = 0; r < n; r++) {
    const y = ones ? hid[r] : scaled(hid[r], f[order[r]]);
    M[r] += Math.exp(-front) * -Math.expm1(-y);
    front += y;
  }
}

/** (F', T') of one pixel under factors ``f`` with a single-layer ``method``, F' into ``out``;
 * returns T'. D and Tau are needed as the method says (METHOD_NEEDS); ``depth`` uses Tau for
 * an exact T' when given. */
export function modulateInto(F: ArrayLike<number>, T: number, D: ArrayLike<number> | null, Tau: ArrayLike<number> | null,
  f: ArrayLike<number>, method: Method, out: Float64Array): number {
  const n = F.length;
  const s = scratchFor(n);
  if (method === "layers") {
    for (let k = 0; k < n; k++) s.order[k] = k;
    return inOrder(F, T, f, s, n, out);
  }
  depthOrderInto(F, D!, s, n);
  if (method === "depth") {
    const t = inOrder(F, T, f, s, n, out);
    return Tau ? exactT(Tau, f, n) : t;
  }
  // consistent
  const { order, Fs, tau, vis, hid, M, M1 } = s;
  for (let r = 0; r < n; r++) Fs[r] = F[order[r]];
  layerDepths(Fs, T, tau, n);
  for (let r = 0; r < n; r++) {
    const total = Tau![order[r]];
    vis[r] = Math.min(tau[r], total);
    hid[r] = vis[r] === total ? 0 : total - vis[r];
  }
  model(s, f, false, n, M);
  model(s, f, true, n, M1);
  for (let r = 0; r < n; r++) {
    const k = order[r];
    const t = Tau![k];
    let own = t > 0 ? Math.expm1(-scaled(t, f[k])) / Math.expm1(-t) : f[k];
    if (Number.isNaN(own)) own = 1;
    const w = Math.min(1, own);
    out[k] = Math.max(0, M[r] + w * (F[k] - M1[r]));
  }
  return exactT(Tau!, f, n);
}

/** (F', T') of one pixel under factors ``s`` with ``method``. */
export function modulatePixel(F: number[], T: number, D: number[] | null, Tau: number[] | null,
  s: number[], method: Method): { F: number[]; T: number } {
  const out = new Float64Array(F.length);
  const t = modulateInto(F, T, D, Tau, s, method, out);
  return { F: Array.from(out), T: t };
}

/** The best single-interval method for ``channels``: the one ``layered`` applies to each
 * depth layer (raf.modulation.best_single_method). */
export function bestSingleMethod(channels: string[]): Method {
  for (const m of ["consistent", "depth", "layers"] as Method[]) {
    if (METHOD_NEEDS[m].every((c) => channels.includes(c))) return m;
  }
  return "layers";
}

/** What ``layered`` applies to each depth interval: the spread model (raf.spread) when the
 * intervals carry optical depth and its two moments, else a single-layer method. */
export type Inner = "layers" | "depth" | "consistent" | "spread";

/** The pseudo-channel of layers that carry optical_depth_moment1 and optical_depth_moment2. */
export const LAYER_MOMENTS = "layer_moments";

/** The method ``layered`` applies to each layer of an entry with ``channels`` (the pseudo-
 * channels depth_layers and layer_moments included). */
export function layeredInner(channels: string[]): Inner {
  if (channels.includes(LAYER_MOMENTS) && channels.includes("optical_depth")) return "spread";
  return bestSingleMethod(channels) as Inner; // never "layered"
}

/** One pixel's depth layers, front first (M1, M2: the optical-depth moments, when carried). */
export interface PixelLayer {
  F: ArrayLike<number>; T: number; D: ArrayLike<number> | null; Tau: ArrayLike<number> | null;
  M1?: ArrayLike<number> | null; M2?: ArrayLike<number> | null;
}

/** Method ``layered`` on one pixel (raf.depthlayers.modulate_blocks): each layer modulated with
 * ``inner``, the modulated layers composed front to back, F' = F'_f + T'_f F'_b, T' = T'_f T'_b.
 * F' goes into ``out`` (and ``one`` is scratch of the same length); returns T'. */
export function modulateLayersInto(layers: PixelLayer[], s: ArrayLike<number>, inner: Inner,
  out: Float64Array, one: Float64Array): number {
  let T = 1;
  layers.forEach((l, i) => {
    const into = i === 0 ? out : one;
    const t = inner === "spread" ? spreadInto(l.F, l.Tau!, l.M1!, l.M2!, s, into)
      : modulateInto(l.F, l.T, l.D, l.Tau, s, inner, into);
    if (i > 0) for (let k = 0; k < out.length; k++) out[k] += T * one[k];
    T = i === 0 ? t : T * t;
  });
  return T;
}

export function modulateLayers(layers: PixelLayer[], s: number[], inner: Inner): { F: number[]; T: number } {
  const n = layers[0].F.length;
  const out = new Float64Array(n);
  const T = modulateLayersInto(layers, s, inner, out, new Float64Array(n));
  return { F: Array.from(out), T };
}
