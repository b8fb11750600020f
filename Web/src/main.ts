// The RAF viewer page: opens a store, shows one entry at a time, and redraws the reconstruction
// whenever a control moves. See docs/web.md. The page is cut by feature: dom (elements),
// viewerState (state, cache), messages, entries (store and loading), factors (opacity factors
// and methods), colours, drawing, tfEditor, probe and controls.

import { WorkerPool } from "./pool";
import { Renderer } from "./renderer";
import { el } from "./dom";
import { state, gpu, params, budgetMB } from "./viewerState";
import { message, setStatus } from "./messages";
import { open } from "./entries";
import { renderNow } from "./drawing";
import { wire } from "./controls";
import { layeredSettled } from "./layered";

function workerUrl(): string {
  const script = document.currentScript as HTMLScriptElement | null;
  return new URL("worker.js", script?.src || location.href).href;
}

const WORKER_URL = workerUrl();

function start(): void {
  wire();
  try {
    gpu.renderer = new Renderer(el.canvas);
  } catch (e) {
    message((e as Error).message);
    setStatus("This browser cannot show RAF images.");
    return;
  }
  el.canvas.addEventListener("webglcontextlost", () => message("the GPU context was lost (too much memory?); reload the page"));
  const cores = navigator.hardwareConcurrency || 2;
  gpu.pool = new WorkerPool(WORKER_URL, Math.max(1, Math.min(4, cores)));
  const url = params.get("store") || "store/";
  el.url.value = url;
  void open(url);
}

// The page's handle for tests and benchmarks (documented in docs/web.md).
(window as unknown as { rafViewer: unknown }).rafViewer = {
  state,
  get renderer() { return gpu.renderer; },
  renderNow,
  finish: () => gpu.renderer?.finish(),
  readPixels: () => gpu.renderer?.readPixels(),
  idle: () => !state.loading && !state.layeredPending &&
    (!state.shown || (!state.shown.channelsPending && state.shown.orderState !== "pending")) && layeredSettled(),
  budgetMB,
};

start();
