// Method layered (raf.depthlayers): each depth layer of the shown entry modulated with the best
// single-layer method and the layers composed exactly. It runs in a worker on the CPU (in
// double precision, like the probe), one job per set of factors; the image waits for the result
// with the layers method meanwhile, then the renderer draws the returned F' and T'.

import { state, gpu, Shown } from "./viewerState";
import type { Method } from "./modulate";
import type { WorkerReply } from "./protocol";
import { message } from "./messages";
import { Cancelled } from "./pool";
import { requestRedraw } from "./drawing";
import { effectiveFactors, innerMethod, resolvedMethod } from "./factors";

interface Result { key: string; F: Float32Array[]; T: Float32Array }

let done: { shown: Shown; result: Result } | null = null;
let running: { shown: Shown; key: string } | null = null;

const keyOf = (f: Float64Array, inner: Method) => `${inner}:${Array.from(f).join(",")}`;

/** F' and T' of the shown entry under factors ``f``, or null while they are being computed
 * (the job is started here; a redraw is requested when it ends). */
export function layeredResult(s: Shown, f: Float64Array, inner: Method): Result | null {
  const key = keyOf(f, inner);
  if (done && done.shown === s && done.result.key === key) return done.result;
  if (running && running.shown === s && running.key === key) return null;
  if (!s.layers) return null;
  const job = { shown: s, key };
  running = job;
  state.layeredPending = true;
  gpu.pool!.run({
    type: "layered", layers: s.layers, factors: Array.from(f), inner: inner as "layers" | "depth" | "consistent",
    pixels: s.meta.width * s.meta.height,
  }, state.gen).then((reply) => {
    const r = reply as Extract<WorkerReply, { type: "layered"; ok: true }>;
    done = { shown: s, result: { key, F: r.F, T: r.T } };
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
