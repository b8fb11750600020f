// Opening a store and showing its entries: loading within the memory budget, a small cache,
// the optional channels arriving after the first image, and the depth order from the workers.

import { Cancelled } from "./pool";
import {
  openStore, fetchMeta, loadEntry, estimateBytes, describeBytes, StoreIndex, LoadedEntry, EntryMeta, IndexEntry, Channels,
} from "./store";
import type { Planes } from "./protocol";
import { el } from "./dom";
import { state, cache, gpu, budgetMB, Shown } from "./viewerState";
import { setStatus, message, shownText, statusOfShown } from "./messages";
import { syncFactorsText, updateMethodOptions } from "./factors";
import { requestRedraw, fitCanvas } from "./drawing";
import { resetOpacityCurve, setTfMode } from "./opacityEditor";
import { viewAngles, viewLabel } from "./viewAngles";

export function entriesOfStep(step: number): IndexEntry[] {
  return state.store ? state.store.entries.filter((e) => e.time_step === step) : [];
}

export function selectedEntry(): IndexEntry | null {
  const list = entriesOfStep(state.steps[state.stepIndex]);
  return list.find((e) => e.view === state.view) || list[0] || null;
}

export async function open(url: string): Promise<void> {
  const gen = ++state.gen;
  gpu.pool?.cancelOthers(gen);
  setStatus(`Opening ${url} …`);
  let store: StoreIndex;
  try {
    store = await openStore(url);
  } catch (e) {
    if (gen !== state.gen) return;
    message(`${(e as Error).message} — ${shownText()}`);
    setStatus(state.shown ? statusOfShown() : "No store open.");
    return;
  }
  if (gen !== state.gen) return;
  state.store = store;
  cache.clear();
  store.notes.forEach((n) => message(n, "warn"));
  state.steps = [...new Set(store.entries.map((e) => e.time_step))].sort((a, b) => a - b);
  state.stepIndex = 0;
  state.view = store.entries[0].view;
  el.time.max = String(state.steps.length - 1);
  el.time.value = "0";
  el.time.disabled = state.steps.length < 2;
  el.play.disabled = state.steps.length < 2;
  el.storeInfo.textContent = `${store.base}\n${store.entries.length} entries, ${state.steps.length} time steps` +
    (store.csv ? `\ndata.csv: ${store.csv.length} rows` : "");
  fillViews();
  await showSelected();
}

export function fillViews(): void {
  const list = entriesOfStep(state.steps[state.stepIndex]);
  el.view.innerHTML = "";
  for (const e of list) {
    const o = document.createElement("option");
    o.value = String(e.view);
    o.textContent = `view ${e.view}`;
    el.view.append(o);
  }
  if (!list.some((e) => e.view === state.view) && list.length) state.view = list[0].view;
  el.view.value = String(state.view);
  el.view.disabled = list.length < 2;
  const e = selectedEntry();
  el.timeLabel.textContent = e ? `${e.time_step} (t = ${e.time})` : "–";
  if (list.length > 1) void labelViews(list);
}

/** The metas the view labels were computed from, by entry path (for the open store). */
const labelMetas = new Map<string, Promise<EntryMeta>>();

/** Put each view's angles (phi, theta) into the view list once they are known. */
async function labelViews(list: IndexEntry[]): Promise<void> {
  const store = state.store!;
  const meta = (e: IndexEntry) => {
    const key = `${store.base}${e.path}`;
    if (!labelMetas.has(key)) labelMetas.set(key, fetchMeta(store, e));
    return labelMetas.get(key)!;
  };
  const angles = await viewAngles(store.csv, list, meta);
  if (state.store !== store) return;
  for (const o of Array.from(el.view.options)) {
    const i = list.findIndex((e) => String(e.view) === o.value);
    if (i >= 0) o.textContent = viewLabel(list[i], angles[i]);
  }
}

export function budgetCheck(m: EntryMeta): { channels: boolean; error: string | null; note: string | null } {
  const budget = budgetMB * (1 << 20);
  const lim = gpu.renderer!.limits();
  const dims = `${m.width} × ${m.height} pixels with ${m.bins} bins (${m.encoding})`;
  if (m.width > lim.maxTexture || m.height > lim.maxTexture) {
    return { channels: false, error: `${m.where}: ${dims} is larger than this device's GPU allows (${lim.maxTexture} pixels a side); not loaded`, note: null };
  }
  if (m.bins > lim.maxBins || Math.ceil(m.bins / 4) > lim.maxLayers) {
    return { channels: false, error: `${m.where}: ${m.bins} bins are more than this device's GPU allows (${Math.min(lim.maxBins, 4 * lim.maxLayers)})`, note: null };
  }
  const full = estimateBytes(m, true);
  if (full <= budget) return { channels: true, error: null, note: null };
  const bare = estimateBytes(m, false);
  const extras = [...m.channels, ...(m.layers && m.layers.count > 1 ? ["the depth layers"] : [])];
  if (bare <= budget && extras.length) {
    return {
      channels: false, error: null,
      note: `${m.where}: ${dims} needs ${describeBytes(full)} with its depth channels, more than the ${describeBytes(budget)} this viewer allows itself here; loaded without ${extras.join(" and ")} (${describeBytes(bare)}), so only the layers method is available`,
    };
  }
  return {
    channels: false, note: null,
    error: `${m.where}: too large for this device: ${dims} needs ${describeBytes(bare)} of memory, and this viewer allows itself ${describeBytes(budget)} here. Not loaded. ` +
      `Make a smaller store (fewer bins, a smaller --size, or png8), or recolour it with: python -m raf recolor`,
  };
}

export function cacheBytes(): number {
  let b = 0;
  cache.forEach((s) => (b += s.bytes));
  return b;
}

export function remember(key: string, s: Shown): void {
  cache.delete(key);
  cache.set(key, s);
  const limit = (budgetMB * (1 << 20)) / 2;
  for (const [k, v] of cache) {
    if (cacheBytes() <= limit || cache.size <= 1) break;
    if (v !== state.shown) cache.delete(k);
  }
}

export async function showSelected(): Promise<void> {
  const store = state.store;
  const entry = selectedEntry();
  if (!store || !entry) return;
  const gen = ++state.gen;
  gpu.pool!.cancelOthers(gen);
  const key = entry.path;
  const cached = cache.get(key);
  if (cached) {
    if (cached.ordering) {
      setStatus("Waiting for the depth order of that entry …");
      await cached.ordering;
      if (gen !== state.gen) return;
    }
    display(cached);
    return;
  }
  state.loading = true;
  setStatus(`Loading time step ${entry.time_step}, view ${entry.view} …`);
  try {
    const meta = await fetchMeta(store, entry);
    if (gen !== state.gen) return;
    const check = budgetCheck(meta);
    if (check.error) throw new Error(check.error);
    if (check.note) message(check.note, "warn");
    el.progress.value = 0;
    el.progressBox.hidden = false;
    let shown: Shown | null = null;
    const load = loadEntry(gpu.pool!, gen, store, meta, {
      channels: check.channels,
      onProgress: (done, total) => {
        if (gen !== state.gen) return;
        if (!shown) {
          el.progress.value = done / total;
          setStatus(`Loading time step ${entry.time_step}, view ${entry.view}: ${done} of ${total} files …`);
        } else if (state.shown === shown) {
          setStatus(`${statusOfShown()} · channels ${done} of ${total} files`);
        }
      },
    });
    let loaded: LoadedEntry;
    try {
      loaded = await load.base;
    } catch (e) {
      gpu.pool!.cancel(gen); // the channels are not wanted either
      load.channels.catch(() => undefined);
      throw e;
    }
    if (gen !== state.gen) {
      load.channels.catch(() => undefined);
      return;
    }
    const hasLayers = !!meta.layers && meta.layers.count > 1;
    const s: Shown = {
      ...loaded, order: null, orderState: "none", layers: null,
      channelsPending: check.channels && (meta.channels.length > 0 || hasLayers),
    };
    shown = s;
    remember(key, s);
    display(s);
    load.channels.then((ch) => attachChannels(s, ch)).catch((e) => {
      s.channelsPending = false;
      if (e instanceof Cancelled) {
        if (cache.get(key) === s) cache.delete(key); // load it whole next time
      } else {
        message(`${meta.where}: ${(e as Error).message}`);
      }
      if (state.shown === s) setStatus(statusOfShown());
    });
  } catch (e) {
    if (e instanceof Cancelled || gen !== state.gen) return;
    message(`${(e as Error).message} — ${shownText()}`);
    setStatus(state.shown ? statusOfShown() : "Nothing loaded.");
  } finally {
    if (gen === state.gen) {
      state.loading = false;
      el.progressBox.hidden = true;
    }
  }
}

export function attachChannels(s: Shown, ch: Channels): void {
  s.D = ch.D;
  s.Tau = ch.Tau;
  s.layers = ch.layers;
  s.bytes += ch.bytes;
  s.channelsPending = false;
  ch.warnings.forEach((w) => message(w, "warn"));
  if (s.D) s.orderState = "pending";
  if (state.shown === s) {
    if (s.Tau) gpu.renderer!.setTau(s.Tau);
    updateMethodOptions();
    setStatus(statusOfShown());
    requestRedraw();
  }
  computeOrder(s);
}

export function display(s: Shown): void {
  const r = gpu.renderer!;
  const previous = state.shown;
  r.setEntry({ width: s.meta.width, height: s.meta.height, bins: s.meta.bins, F: s.F, T: s.T, Tau: s.Tau });
  el.progressBox.hidden = true;
  if (s.order) r.setOrder(s.order);
  state.shown = s;
  const newBins = !previous || previous.meta.bins !== s.meta.bins;
  if (newBins) {
    state.factors = new Float64Array(s.meta.bins).fill(1);
    state.selectedBin = 0;
    syncFactorsText();
  }
  if (newBins || JSON.stringify(previous!.meta.opacity) !== JSON.stringify(s.meta.opacity)) resetOpacityCurve();
  if (state.tfMode === "opacity") setTfMode("opacity"); // the factors against this entry's opacity
  if (state.probe && (state.probe.x >= s.meta.width || state.probe.y >= s.meta.height)) state.probe = null;
  el.download.disabled = false;
  updateMethodOptions();
  setStatus(statusOfShown());
  fitCanvas();
  requestRedraw();
  if (s.orderState === "pending") computeOrder(s);
}

export function computeOrder(s: Shown): void {
  if (!s.D || s.orderState !== "pending" || s.ordering) return;
  const px = s.meta.width * s.meta.height;
  // The planes go to the worker and come back (no copy); the probe waits meanwhile.
  const transfer = [...s.F.planes, ...s.D.planes].map((p) => p.buffer);
  s.ordering = gpu.pool!.run({ type: "order", F: s.F, D: s.D, pixels: px }, -1, transfer, (done) => {
    if (state.shown === s) setStatus(`${statusOfShown().replace(" · computing depth order…", "")} · computing depth order… ${Math.round(done * 100)} %`);
  }).then((reply) => {
    const r = reply as { order: Uint8Array[]; F: Planes; D: Planes };
    s.F = r.F;
    s.D = r.D;
    s.order = r.order;
    s.orderState = "ready";
    s.bytes += r.order.reduce((a, p) => a + p.byteLength, 0);
    if (state.shown === s) {
      gpu.renderer!.setOrder(r.order);
      setStatus(statusOfShown());
      updateMethodOptions();
      requestRedraw();
    }
  }).catch((e) => {
    s.orderState = "failed";
    cache.delete(s.meta.entry.path); // its planes stayed in the worker: load it afresh next time
    message(`${s.meta.where}: the depth order could not be computed (${(e as Error).message}); the depth methods are off`);
    if (state.shown === s) {
      setStatus(statusOfShown());
      updateMethodOptions();
    }
  }).finally(() => {
    s.ordering = undefined;
  });
}

