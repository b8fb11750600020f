// What the page shows and the settings of its controls: one shared state object, the entry
// cache, and the GPU renderer and worker pool once they exist.

import type { WorkerPool } from "./pool";
import type { LayerPlanes, LoadedEntry, StoreIndex } from "./store";
import type { Renderer } from "./renderer";
import { editablePoints } from "./tf";
import type { Method } from "./modulate";
import type { OpacityPoint } from "./opacityCurve";

export interface Shown extends LoadedEntry {
  order: Uint8Array[] | null;
  orderState: "none" | "pending" | "ready" | "failed";
  ordering?: Promise<void>; // while its planes are in the worker
  channelsPending: boolean; // depth_moment / optical_depth / depth layers still loading
  layers: LayerPlanes[] | null; // the depth layers (entries with more than one)
}

export const params = new URLSearchParams(location.search);
export const budgetMB = Number(params.get("budget")) || defaultBudgetMB();

export function defaultBudgetMB(): number {
  const dm = (navigator as { deviceMemory?: number }).deviceMemory;
  const mb = dm ? (dm * 1024) / 4 : 1536;
  return Math.min(2048, Math.max(256, mb));
}

export const state = {
  store: null as StoreIndex | null,
  steps: [] as number[],
  stepIndex: 0,
  view: 0,
  shown: null as Shown | null,
  colormap: "viridis",
  points: editablePoints("viridis"),
  selectedPoint: 0,
  factors: new Float64Array(1).fill(1) as Float64Array,
  gain: 1,
  method: "auto" as "auto" | Method,
  background: [0, 0, 0] as [number, number, number],
  probe: null as { x: number; y: number } | null,
  selectedBin: 0,
  gen: 0,
  loading: false,
  playing: false,
  frames: 0,
  firstImageMs: null as number | null,
  lastError: null as string | null,
  colors: new Float64Array(3) as Float64Array,
  layeredPending: false, // method layered computing in a worker
  tfMode: "factors" as "factors" | "opacity", // what the histogram editor edits
  opacityPoints: null as OpacityPoint[] | null, // the new opacity function (opacity mode)
  selectedOpacity: 0,
  opacityUnseen: [] as number[], // bins the new function makes visible where the RAF saw nothing
};


export const cache = new Map<string, Shown>();

/** The renderer and the decoding workers (null until the page has started). */
export const gpu = {
  renderer: null as Renderer | null,
  pool: null as WorkerPool | null,
};
