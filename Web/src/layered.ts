// Method layered (raf.depthlayers): each depth layer of the shown entry modulated with the best
// single-layer method and the layers composed exactly. It runs in the workers on the CPU (in
// double precision, like the probe): for each set of factors one job per worker, each on a
// band of pixels. The image is drawn with the layers method until the result is in, then the
// renderer draws the returned F' and T'.

import { state, gpu, Shown } from "./viewerState";
import type { Inner } from "./modulate";
import type { Planes, WorkerReply } from "./protocol";
import { message } from "./messages";
import { Cancelled } from "./pool";
import { requestRedraw } from "./drawing";
import { effectiveFactors, innerMethod, resolvedMethod } from "./factors";

interface Result { key: string; F: Float32Array[]; T: Float32Array }

let done: { shown: Shown; result: Result } | null = null;
let running: { shown: Shown; key: string } | null = null;

const keyOf = (f: Float64Array, inner: Inner) => `${inner}:${Array.from(f).join(",")}`;

/** F' and T' of the shown entry under factors ``f``, or null while they are being computed
 * (the job is started here; a redraw is requested when it ends). */
export function layeredResult(s: Shown, f: Float64Array, inner: Inner): Result | null {
  const key = keyOf(f, inner);
  if (done && done.shown === s && done.result.key === key) return done.result;
  if (running && running.shown === s && running.key === key) return null;
  if (!s.layers) return null;
  const job = { shown: s, key };
  running = job;
  state.layeredPending = true;
  // one job per worker, each on a band of pixels (its slices of the layers' planes)
  const px = s.meta.width * s.meta.height;
  const parts = Math.max(1, Math.min(gpu.pool!.size, Math.ceil(px / 4096)));
  const bands = Array.from({ length: parts }, (_, i) => [Math.floor((i * px) / parts), Math.floor(((i + 1) * px) / parts)]);
  const cut = (p: Planes | null, a: number, b: number): Planes | null => (p ? { ...p, planes: p.planes.map((q) => q.slice(a, b)) } : null);
  const layers = s.layers;
  Promise.all(bands.map(([a, b]) => gpu.pool!.run({
    type: "layered", factors: Array.from(f), inner, pixels: b - a,
    layers: layers.map((l) => ({
      F: cut(l.F, a, b)!, T: cut(l.T, a, b)!, D: inner === "spread" ? null : cut(l.D, a, b), Tau: cut(l.Tau, a, b),
      M1: inner === "spread" ? cut(l.M1, a, b) : null, M2: inner === "spread" ? cut(l.M2, a, b) : null,
    })),
  }, state.gen))).then((replies) => {
    const rs = replies as Extract<WorkerReply, { type: "layered"; ok: true }>[];
    const F = Array.from({ length: s.meta.bins }, (_, k) => {
      const out = new Float32Array(px);
      rs.forEach((r, i) => out.set(r.F[k], bands[i][0]));
      return out;
    });
    const T = new Float32Array(px);
    rs.forEach((r, i) => T.set(r.T, bands[i][0]));
    done = { shown: s, result: { key, F, T } };
  }).catch((e) => {
    if (e instanceof Cancelled) return; // another entry was chosen
    message(`${s.meta.where}: method layered failed (${(e as Error).message})`);
  }).finally(() => {
    if (running === job) {
      running = null;
      state.layeredPending = false;
    }
    if (state.shown === s) requestRedraw();
  });
  return null;
}

/** False while the image would still wait for method layered (starting its job if needed):
 * the page's idle() includes it, so that a read-back after idle() has the layered image. */
export function layeredSettled(): boolean {
  const s = state.shown;
  if (!s) return true;
  const f = effectiveFactors();
  if (resolvedMethod(f).name !== "layered") return true;
  return layeredResult(s, f, innerMethod()) !== null;
}
