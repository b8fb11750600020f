// The opacity-curve mode of the histogram editor: the user drags the points of a new opacity
// function over the bin range (or types them), and the page turns it into per-bin factors
// against the opacity the RAF was computed with (meta.json "opacity"), as
// raf.modulation.opacity_scale_from_opacity does (opacityCurve.ts).

import { el } from "./dom";
import { state } from "./viewerState";
import { syncFactorsText } from "./factors";
import { requestRedraw } from "./drawing";
import { factorsFromOpacity, formatOpacityPoints, OpacityPoint, parseOpacityPoints } from "./opacityCurve";

/** The entry's own opacity function, or null when its meta.json has none. */
export function oldOpacity(): OpacityPoint[] | null {
  const o = state.shown?.meta.opacity;
  return o && o.length ? o.map((p) => [p[0], p[1]] as OpacityPoint) : null;
}

/** Start the curve from the entry's own function (called when an entry with other bins or
 * another opacity is shown, and by Reset). */
export function resetOpacityCurve(): void {
  const o = oldOpacity();
  state.opacityPoints = o ? o.map((p) => [p[0], p[1]] as OpacityPoint) : null;
  state.selectedOpacity = 0;
  syncOpacityText();
}

export function syncOpacityText(): void {
  el.opacityPoints.value = state.opacityPoints ? formatOpacityPoints(state.opacityPoints) : "";
}

/** The factors of the current curve, into state.factors. */
export function applyOpacityCurve(): void {
  const s = state.shown;
  const old = oldOpacity();
  if (!s || !old || !state.opacityPoints) return;
  const r = factorsFromOpacity(old, state.opacityPoints, s.meta.bins, s.meta.range);
  state.factors = r.factors;
  state.opacityUnseen = r.unseen;
  syncFactorsText();
  syncOpacityText();
  requestRedraw();
}

/** Show or hide the curve's controls for the editor's mode. */
export function setTfMode(mode: "factors" | "opacity"): void {
  if (mode === "opacity" && !oldOpacity()) {
    el.tfMode.value = "factors";
    el.opacityHelp.textContent = "This entry's meta.json has no opacity function, so a new one cannot be turned into factors.";
    el.opacityRow.hidden = true;
    state.tfMode = "factors";
    return;
  }
  state.tfMode = mode;
  el.tfMode.value = mode;
  el.opacityRow.hidden = mode !== "opacity";
  el.opacityHelp.textContent = mode === "opacity"
    ? "Drag the white points (opacity over the bin range; grey: the stored function); click to add a point, Delete removes the selected one."
    : "";
  if (mode === "opacity") {
    if (!state.opacityPoints) resetOpacityCurve();
    applyOpacityCurve();
  }
  requestRedraw();
}

interface Geom { w: number; plotH: number; top: number }

const xOf = (v: number, g: Geom) => {
  const [s0, s1] = state.shown!.meta.range;
  return ((Math.min(s1, Math.max(s0, v)) - s0) / (s1 - s0)) * g.w;
};
const yOf = (a: number, g: Geom) => g.top + g.plotH * (1 - a);

function polyline(ctx: CanvasRenderingContext2D, pts: OpacityPoint[], g: Geom): void {
  ctx.beginPath();
  ctx.moveTo(0, yOf(pts[0][1], g));
  for (const p of pts) ctx.lineTo(xOf(p[0], g), yOf(p[1], g));
  ctx.lineTo(g.w, yOf(pts[pts.length - 1][1], g));
  ctx.stroke();
}

/** The stored function (grey) and the new one with its points (white), over the histogram. */
export function drawOpacityCurve(ctx: CanvasRenderingContext2D, g: Geom, dpr: number): void {
  const old = oldOpacity();
  const pts = state.opacityPoints;
  if (!old || !pts) return;
  ctx.strokeStyle = "#999";
  ctx.lineWidth = 1.5 * dpr;
  ctx.setLineDash([4 * dpr, 3 * dpr]);
  polyline(ctx, old, g);
  ctx.setLineDash([]);
  ctx.strokeStyle = "#fff";
  ctx.lineWidth = 2 * dpr;
  polyline(ctx, pts, g);
  pts.forEach((p, i) => {
    ctx.fillStyle = i === state.selectedOpacity ? "#5fa8ff" : "#fff";
    ctx.beginPath();
    ctx.arc(xOf(p[0], g), yOf(p[1], g), 4.5 * dpr, 0, 2 * Math.PI);
    ctx.fill();
  });
}

/** The text under the editor in opacity mode. */
export function opacityInfo(bin: number): string {
  const unseen = state.opacityUnseen.length
    ? `; bins ${state.opacityUnseen.join(", ")} get opacity where the RAF saw none (they stay invisible)` : "";
  return `opacity curve: factor of bin ${bin} = τ(a_new) / τ(a_old) at its centre = ${Number(state.factors[bin].toPrecision(4))}${unseen}`;
}

/** Pointer down at canvas position (x, y) in canvas pixels: pick the nearest point within
 * reach, or add one there; returns the index being dragged. */
export function opacityPointerDown(x: number, y: number, g: Geom, dpr: number): number {
  const pts = state.opacityPoints!;
  let best = -1;
  let bestD = 12 * dpr;
  pts.forEach((p, i) => {
    const d = Math.hypot(xOf(p[0], g) - x, yOf(p[1], g) - y);
    if (d < bestD) {
      best = i;
      bestD = d;
    }
  });
  if (best < 0) {
    const p: OpacityPoint = [valueOf(x, g), opacityOf(y, g)];
    pts.push(p);
    pts.sort((a, b) => a[0] - b[0]);
    best = pts.indexOf(p);
  }
  state.selectedOpacity = best;
  applyOpacityCurve();
  return best;
}

function valueOf(x: number, g: Geom): number {
  const [s0, s1] = state.shown!.meta.range;
  return s0 + Math.min(1, Math.max(0, x / g.w)) * (s1 - s0);
}

function opacityOf(y: number, g: Geom): number {
  return Math.min(1, Math.max(0, 1 - (y - g.top) / g.plotH));
}

/** Drag point ``i`` to canvas position (x, y); returns its index after re-sorting. */
export function opacityDrag(i: number, x: number, y: number, g: Geom): number {
  const pts = state.opacityPoints!;
  const p = pts[i];
  p[0] = valueOf(x, g);
  p[1] = opacityOf(y, g);
  pts.sort((a, b) => a[0] - b[0]);
  state.selectedOpacity = pts.indexOf(p);
  applyOpacityCurve();
  return state.selectedOpacity;
}

/** Keys in opacity mode: Delete / Backspace remove the selected point (two stay at least). */
export function opacityKey(key: string): boolean {
  const pts = state.opacityPoints;
  if (!pts || (key !== "Delete" && key !== "Backspace")) return false;
  if (pts.length > 2) {
    pts.splice(state.selectedOpacity, 1);
    state.selectedOpacity = Math.min(state.selectedOpacity, pts.length - 1);
    applyOpacityCurve();
  }
  return true;
}

export function wireOpacityEditor(): void {
  el.tfMode.addEventListener("change", () => setTfMode(el.tfMode.value as "factors" | "opacity"));
  const apply = () => {
    const r = parseOpacityPoints(el.opacityPoints.value);
    if (typeof r === "string") {
      el.opacityHelp.textContent = `Opacity points not applied: ${r}.`;
      el.opacityPoints.setAttribute("aria-invalid", "true");
      return;
    }
    el.opacityPoints.removeAttribute("aria-invalid");
    state.opacityPoints = r;
    state.selectedOpacity = 0;
    applyOpacityCurve();
  };
  el.opacityPoints.addEventListener("change", apply);
  el.opacityPoints.addEventListener("keydown", (ev) => {
    if (ev.key === "Enter") apply();
  });
}
