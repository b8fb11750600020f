// Opacity factors and the modulation method: the factor text field, the gain slider, which
// methods the shown entry's channels allow, and which one draws the image.

import { el } from "./dom";
import { state } from "./viewerState";
import { bestMethod, Inner, LAYER_MOMENTS, layeredInner, Method, METHOD_HELP, METHOD_NEEDS } from "./modulate";
import { requestRedraw } from "./drawing";
import { applyOpacityCurve, resetOpacityCurve } from "./opacityEditor";

export function loadedChannels(): string[] {
  const s = state.shown;
  if (!s) return [];
  return [...(s.D ? ["depth_moment"] : []), ...(s.Tau ? ["optical_depth"] : []), ...(s.layers ? ["depth_layers"] : []),
    ...(s.layers && s.layers.every((l) => l.Tau && l.M1 && l.M2) ? [LAYER_MOMENTS] : [])];
}

/** The channels the shown entry will have once loaded (the pseudo-channel depth_layers
 * for more than one depth layer, as raf.modulation.channels_of). */
function promisedChannels(): string[] {
  const m = state.shown!.meta;
  const layered = !!m.layers && m.layers.count > 1;
  return [...m.channels, ...(layered ? ["depth_layers"] : []), ...(layered && m.moments ? [LAYER_MOMENTS] : [])];
}

export function updateMethodOptions(): void {
  // while the channels load, the methods that will have them stay selectable
  const ch = state.shown?.channelsPending ? promisedChannels() : loadedChannels();
  for (const o of Array.from(el.method.options)) {
    if (o.value === "auto") continue;
    const need = METHOD_NEEDS[o.value as Method];
    const missing = need.filter((c) => !ch.includes(c));
    const ordered = need.length > 0 && o.value !== "layered";
    o.disabled = missing.length > 0 || (ordered && state.shown?.orderState === "failed");
    o.textContent = o.value + (missing.length ? ` (needs ${missing.map((c) => c.replace("_", " ")).join(" and ")})` : "");
  }
  if (state.method !== "auto" && el.method.selectedOptions[0]?.disabled) {
    state.method = "auto";
    el.method.value = "auto";
  }
}

export function effectiveFactors(): Float64Array {
  const s = new Float64Array(state.factors.length);
  for (let k = 0; k < s.length; k++) s[k] = state.factors[k] * state.gain;
  return s;
}

/** What ``layered`` applies to each layer of the shown entry: the spread model when the
 * layers carry the optical-depth moments, else the best single-layer method. */
export function innerMethod(): Inner {
  return layeredInner(loadedChannels());
}

export function resolvedMethod(s: Float64Array): { name: "plain" | Method; note: string } {
  if (s.every((v) => v === 1)) return { name: "plain", note: "factors all 1: the stored image, I = Σ C(k) F(k) + T B" };
  const pending = !!state.shown?.channelsPending;
  const wanted: Method = state.method === "auto" ? bestMethod(pending ? promisedChannels() : loadedChannels()) : state.method;
  if (wanted !== "layers" && pending) {
    return { name: "layers", note: `${wanted} needs the depth channels, still loading; layers meanwhile` };
  }
  if (wanted === "layered") {
    const inner = innerMethod();
    const what = inner === "spread" ? "the spread model of the optical-depth moments (raf.spread)" : inner;
    return { name: "layered", note: `layered (${what} in each of ${state.shown!.layers!.length} depth layers): ${METHOD_HELP.layered}` };
  }
  if (wanted !== "layers" && state.shown?.orderState !== "ready") {
    return { name: "layers", note: `${wanted} needs the depth order, still being computed; layers meanwhile` };
  }
  return { name: wanted, note: `${wanted}: ${METHOD_HELP[wanted]}` };
}

export function formatFactor(v: number): string {
  return Number(v.toPrecision(4)).toString();
}

export function syncFactorsText(): void {
  const f = state.factors;
  el.factors.value = f.every((v) => v === f[0]) ? formatFactor(f[0]) : Array.from(f, formatFactor).join(", ");
}

export function parseFactors(text: string): Float64Array | string {
  const n = state.factors.length;
  const parts = text.split(/[\s,;]+/).filter(Boolean);
  if (!parts.length) return "give one number or N numbers";
  const vals = parts.map(Number);
  if (vals.some((v) => !Number.isFinite(v))) return `not a number: ${parts[vals.findIndex((v) => !Number.isFinite(v))]}`;
  if (vals.some((v) => v < 0)) return "factors must be ≥ 0";
  if (vals.length === 1) return new Float64Array(n).fill(vals[0]);
  if (vals.length !== n) return `the entry has ${n} bins but ${vals.length} factors were given (give 1 or ${n})`;
  return Float64Array.from(vals);
}

export function setFactor(k: number, v: number): void {
  state.factors[k] = v;
}

export function wireFactors(): void {
  el.gain.addEventListener("input", () => {
    const v = Number(el.gain.value);
    state.gain = v === 0 ? 1 : Math.pow(2, v);
    el.gainLabel.textContent = formatFactor(state.gain);
    requestRedraw();
  });
  el.gain.addEventListener("dblclick", () => {
    el.gain.value = "0";
    el.gain.dispatchEvent(new Event("input"));
  });
  const applyFactors = () => {
    const r = parseFactors(el.factors.value);
    if (typeof r === "string") {
      el.factorsHelp.textContent = `Factors not applied: ${r}.`;
      el.factors.setAttribute("aria-invalid", "true");
      return;
    }
    el.factors.removeAttribute("aria-invalid");
    el.factorsHelp.textContent = "Per-bin opacity factors applied.";
    state.factors = r;
    requestRedraw();
  };
  el.factors.addEventListener("change", applyFactors);
  el.factors.addEventListener("keydown", (ev) => {
    if (ev.key === "Enter") applyFactors();
  });
  el.factorsReset.onclick = () => {
    state.factors.fill(1);
    el.gain.value = "0";
    state.gain = 1;
    el.gainLabel.textContent = "1";
    resetOpacityCurve();
    if (state.tfMode === "opacity") applyOpacityCurve();
    syncFactorsText();
    requestRedraw();
  };
  el.method.addEventListener("change", () => {
    state.method = el.method.value as "auto" | Method;
    requestRedraw();
  });
}
