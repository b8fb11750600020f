// The opacity modulation methods for one pixel on the CPU, in double precision: a direct port of
// raf.layers, raf.consistent and raf.depthlayers, used by the pixel probe and, for method
// layered, by the workers (the other methods' images come from the same formulas in the
// fragment shader, renderer.ts).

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

function layerDepths(F: number[], T: number): number[] {
  const n = F.length;
  const tau = new Array<number>(n);
  let reach = T;
  for (let p = n - 1; p >= 0; p--) {
    reach += F[p];
    let a = reach > 0 ? F[p] / reach : 0;
    a = Math.min(1, Math.max(0, a));
    tau[p] = -Math.log1p(-a);
  }
  return tau;
}

function compose(tau: number[]): { F: number[]; T: number } {
  let front = 0;
  const F = tau.map((t) => {
    const f = Math.exp(-front) * -Math.expm1(-t);
    front += t;
    return f;
  });
  return { F, T: Math.exp(-front) };
}

export function depthOrder(F: number[], D: number[]): number[] {
  const z = F.map((f, k) => (f > 0 ? D[k] / f : Infinity));
  return F.map((_, k) => k).sort((a, b) => (z[a] < z[b] ? -1 : z[a] > z[b] ? 1 : a - b));
}

function inOrder(F: number[], T: number, s: number[], order: number[]): { F: number[]; T: number } {
  const Fs = order.map((k) => F[k]);
  const tau = layerDepths(Fs, T);
  const c = compose(tau.map((t, r) => scaled(t, s[order[r]])));
  const out = new Array<number>(F.length);
  order.forEach((k, r) => (out[k] = c.F[r]));
  return { F: out, T: c.T };
}

function exactT(Tau: number[], s: number[]): number {
  return Math.exp(-Tau.reduce((a, t, k) => a + scaled(t, s[k]), 0));
}

/** (F', T') of one pixel under factors ``s`` with ``method``. */
export function modulatePixel(F: number[], T: number, D: number[] | null, Tau: number[] | null,
  s: number[], method: Method): { F: number[]; T: number } {
  const n = F.length;
  if (method === "layers") return inOrder(F, T, s, F.map((_, k) => k));
  const order = depthOrder(F, D!);
  if (method === "depth") {
    const r = inOrder(F, T, s, order);
    if (Tau) r.T = exactT(Tau, s);
    return r;
  }
  // consistent
  const tau = layerDepths(order.map((k) => F[k]), T);
  const total = order.map((k) => Tau![k]);
  const vis = tau.map((t, r) => Math.min(t, total[r]));
  const hid = vis.map((v, r) => (v === total[r] ? 0 : total[r] - v));
  const ss = order.map((k) => s[k]);
  const model = (f: number[]) => {
    const c = compose([...vis.map((v, r) => scaled(v, f[r])), ...hid.map((h, r) => scaled(h, f[r]))]);
    return vis.map((_, r) => c.F[r] + c.F[n + r]);
  };
  const M = model(ss);
  const M1 = model(ss.map(() => 1));
  const out = new Array<number>(n);
  order.forEach((k, r) => {
    const t = Tau![k];
    let own = t > 0 ? Math.expm1(-scaled(t, s[k])) / Math.expm1(-t) : s[k];
    if (Number.isNaN(own)) own = 1;
    const w = Math.min(1, own);
    out[k] = Math.max(0, M[r] + w * (F[k] - M1[r]));
  });
  return { F: out, T: exactT(Tau!, s) };
}

/** The best single-interval method for ``channels``: the one ``layered`` applies to each
 * depth layer (raf.modulation.best_single_method). */
export function bestSingleMethod(channels: string[]): Method {
  for (const m of ["consistent", "depth", "layers"] as Method[]) {
    if (METHOD_NEEDS[m].every((c) => channels.includes(c))) return m;
  }
  return "layers";
}

/** One pixel's depth layers, front first. */
export interface PixelLayer { F: number[]; T: number; D: number[] | null; Tau: number[] | null }

/** Method ``layered`` on one pixel (raf.depthlayers.modulate_blocks): each layer modulated with
 * ``inner``, the modulated layers composed front to back, F' = F'_f + T'_f F'_b, T' = T'_f T'_b. */
export function modulateLayers(layers: PixelLayer[], s: number[], inner: Method): { F: number[]; T: number } {
  let F: number[] | null = null;
  let T = 1;
  for (const l of layers) {
    const r = modulatePixel(l.F, l.T, l.D, l.Tau, s, inner);
    if (!F) {
      F = r.F.slice();
      T = r.T;
    } else {
      for (let k = 0; k < F.length; k++) F[k] += T * r.F[k];
      T *= r.T;
    }
  }
  return { F: F!, T };
}
