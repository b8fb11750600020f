// Bin colours: the colour map or the custom colour points the user edits.

import { el } from "./dom";
import { state } from "./viewerState";
import {
  colormapNames, colormapPoints, sampleColors, editablePoints, toHex, fromHex, ColorPoint, paraviewName,
} from "./tf";
import { requestRedraw } from "./drawing";

export function currentPoints(): ColorPoint[] {
  return state.colormap === "custom" ? state.points : colormapPoints(state.colormap);
}

export function updateColors(): void {
  const s = state.shown;
  if (!s) return;
  state.colors = sampleColors(currentPoints(), s.meta.bins, s.meta.range);
}

export function fillPoints(): void {
  const pts = state.points;
  el.point.innerHTML = "";
  pts.forEach((p, i) => {
    const o = document.createElement("option");
    o.value = String(i);
    o.textContent = `${i + 1}: ${p[0].toFixed(2)}`;
    el.point.append(o);
  });
  state.selectedPoint = Math.min(state.selectedPoint, pts.length - 1);
  el.point.value = String(state.selectedPoint);
  const p = pts[state.selectedPoint];
  el.pointColor.value = toHex([p[1], p[2], p[3]]);
  el.pointX.value = p[0].toFixed(3);
  el.pointRemove.disabled = pts.length <= 2;
}

export function movePoint(i: number, x: number): void {
  const pts = state.points;
  const p = pts[i];
  p[0] = Math.min(1, Math.max(0, x));
  pts.sort((a, b) => a[0] - b[0]);
  state.selectedPoint = pts.indexOf(p);
  fillPoints();
  requestRedraw();
}

export function wireColours(): void {
  for (const name of colormapNames()) {
    const o = document.createElement("option");
    o.value = name;
    o.textContent = name === paraviewName(name) ? name : `${name} (${paraviewName(name)})`;
    el.colormap.append(o);
  }
  const custom = document.createElement("option");
  custom.value = "custom";
  custom.textContent = "custom (edit points)";
  el.colormap.append(custom);
  el.colormap.value = state.colormap;
  el.colormap.addEventListener("change", () => {
    const v = el.colormap.value;
    if (v === "custom" && state.colormap !== "custom") {
      state.points = editablePoints(state.colormap);
      state.selectedPoint = 0;
    }
    state.colormap = v;
    el.points.hidden = v !== "custom";
    if (v === "custom") fillPoints();
    requestRedraw();
  });
  el.point.addEventListener("change", () => {
    state.selectedPoint = Number(el.point.value);
    fillPoints();
    requestRedraw();
  });
  el.pointColor.addEventListener("input", () => {
    const [r, g, b] = fromHex(el.pointColor.value);
    const p = state.points[state.selectedPoint];
    p[1] = r;
    p[2] = g;
    p[3] = b;
    requestRedraw();
  });
  el.pointX.addEventListener("change", () => {
    const x = Number(el.pointX.value);
    if (!Number.isFinite(x)) return;
    movePoint(state.selectedPoint, x);
  });
  el.pointAdd.onclick = () => {
    const pts = state.points;
    const i = state.selectedPoint;
    const a = pts[i];
    const b = pts[Math.min(pts.length - 1, i + 1)];
    const mid: ColorPoint = a === b ? [Math.max(0, a[0] - 0.05), a[1], a[2], a[3]]
      : [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2, (a[3] + b[3]) / 2];
    pts.push(mid);
    pts.sort((p, q) => p[0] - q[0]);
    state.selectedPoint = pts.indexOf(mid);
    fillPoints();
    requestRedraw();
  };
  el.pointRemove.onclick = () => {
    if (state.points.length <= 2) return;
    state.points.splice(state.selectedPoint, 1);
    fillPoints();
    requestRedraw();
  };
}
