// The pixel probe: the RAF of one pixel as bars, its modulated F' as a line, and its numbers.

import { el } from "./dom";
import { state, gpu, Shown } from "./viewerState";
import { toHex } from "./tf";
import { modulateLayers, modulatePixel, PixelLayer } from "./modulate";
import { momentsFromForms } from "./spread";
import { planeValue } from "./order";
import type { Planes } from "./protocol";
import { effectiveFactors, innerMethod, resolvedMethod } from "./factors";

// pixel probe
export function probeValues(s: Shown, x: number, y: number) {
  const i = y * s.meta.width + x;
  const n = s.meta.bins;
  const detached = s.F.planes[0].byteLength === 0;
  if (detached) return null;
  const F = Array.from({ length: n }, (_, k) => planeValue(s.F, k, i));
  const T = planeValue(s.T, 0, i);
  const D = s.D ? Array.from({ length: n }, (_, k) => planeValue(s.D!, k, i)) : null;
  const Tau = s.Tau ? Array.from({ length: n }, (_, k) => planeValue(s.Tau!, k, i)) : null;
  return { F, T, D, Tau };
}

/** Pixel ``i`` of every depth layer of ``s`` (front first). */
function layerValues(s: Shown, i: number): PixelLayer[] {
  const n = s.meta.bins;
  const all = (p: Planes | null) => (p ? Array.from({ length: n }, (_, k) => planeValue(p, k, i)) : null);
  return s.layers!.map((l) => {
    const v = { F: all(l.F)!, T: planeValue(l.T, 0, i), D: all(l.D), Tau: all(l.Tau), M1: all(l.M1), M2: all(l.M2) };
    if (l.M1?.form && v.Tau && v.M1 && v.M2) {
      const m1 = Float64Array.from(v.M1);
      const m2 = Float64Array.from(v.M2);
      momentsFromForms(v.Tau, m1, m2, n);
      return { ...v, M1: Array.from(m1), M2: Array.from(m2) };
    }
    return v;
  });
}

export function drawProbe(): void {
  const s = state.shown;
  const c = el.probe;
  const dpr = window.devicePixelRatio || 1;
  const want = Math.round((c.clientWidth || 360) * dpr);
  const wantH = Math.round((c.clientHeight || 150) * dpr);
  if (c.width !== want || c.height !== wantH) {
    c.width = want;
    c.height = wantH;
  }
  const g = c.getContext("2d")!;
  g.clearRect(0, 0, c.width, c.height);
  placeMarker();
  if (!s || !state.probe) return;
  const { x, y } = state.probe;
  const v = probeValues(s, x, y);
  if (!v) {
    el.probeInfo.textContent = `pixel (${x}, ${y}): busy computing the depth order…`;
    return;
  }
  const n = s.meta.bins;
  const f = effectiveFactors();
  const m = resolvedMethod(f);
  const i = y * s.meta.width + x;
  const mod = m.name === "plain" ? null
    : m.name === "layered" ? modulateLayers(layerValues(s, i), Array.from(f), innerMethod())
      : modulatePixel(v.F, v.T, v.D, v.Tau, Array.from(f), m.name);
  const w = c.width;
  const h = c.height;
  const top = 6 * dpr;
  const bottom = h - 16 * dpr;
  const max = Math.max(1e-6, ...v.F, ...(mod ? mod.F : []));
  const bw = w / n;
  for (let k = 0; k < n; k++) {
    const bh = (v.F[k] / max) * (bottom - top);
    g.fillStyle = toHex([state.colors[3 * k], state.colors[3 * k + 1], state.colors[3 * k + 2]]);
    g.fillRect(k * bw + 0.5, bottom - bh, Math.max(1, bw - 1), bh);
  }
  if (mod) {
    g.strokeStyle = "#fff";
    g.lineWidth = 1.5 * dpr;
    g.beginPath();
    for (let k = 0; k < n; k++) {
      const yy = bottom - (mod.F[k] / max) * (bottom - top);
      if (k === 0) g.moveTo(0, yy);
      else g.lineTo(k * bw, yy);
      g.lineTo((k + 1) * bw, yy);
    }
    g.stroke();
  }
  g.fillStyle = "#aaa";
  g.font = `${10 * dpr}px sans-serif`;
  g.fillText(`bins 0..${n - 1}   max F ${max.toPrecision(3)}`, 2, h - 4 * dpr);
  const px = new Uint8Array(4);
  const gl = gpu.renderer!.gl;
  gl.readPixels(x, s.meta.height - 1 - y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const sumF = v.F.reduce((a, b) => a + b, 0);
  let depth = "";
  if (v.D) {
    const z = v.D.reduce((a, b) => a + b, 0);
    depth = sumF > 0 ? `, mean depth ${(z / sumF).toPrecision(4)}` : "";
  }
  el.probeInfo.textContent = `pixel (${x}, ${y}): ΣF ${sumF.toPrecision(4)}, T ${v.T.toPrecision(4)}` +
    (mod ? `, modulated ΣF' ${mod.F.reduce((a, b) => a + b, 0).toPrecision(4)}, T' ${mod.T.toPrecision(4)} (white line)` : "") +
    `${depth}; colour (${px[0]}, ${px[1]}, ${px[2]})`;
}

export function placeMarker(): void {
  const s = state.shown;
  if (!s || !state.probe) {
    el.marker.hidden = true;
    return;
  }
  const rect = el.canvas.getBoundingClientRect();
  const box = el.canvasBox.getBoundingClientRect();
  el.marker.hidden = false;
  el.marker.style.left = `${rect.left - box.left + ((state.probe.x + 0.5) / s.meta.width) * rect.width}px`;
  el.marker.style.top = `${rect.top - box.top + ((state.probe.y + 0.5) / s.meta.height) * rect.height}px`;
}

export function pixelOfEvent(ev: PointerEvent | MouseEvent): { x: number; y: number } | null {
  const s = state.shown;
  if (!s) return null;
  const rect = el.canvas.getBoundingClientRect();
  const x = Math.floor(((ev.clientX - rect.left) / rect.width) * s.meta.width);
  const y = Math.floor(((ev.clientY - rect.top) / rect.height) * s.meta.height);
  if (x < 0 || y < 0 || x >= s.meta.width || y >= s.meta.height) return null;
  return { x, y };
}

export function wireProbe(): void {
  // image: probe with pointer and keys
  el.canvas.addEventListener("pointerdown", (ev) => {
    const p = pixelOfEvent(ev);
    if (p) {
      state.probe = p;
      drawProbe();
    }
    el.canvas.focus();
  });
  el.canvas.addEventListener("keydown", (ev) => {
    const s = state.shown;
    if (!s) return;
    const step = ev.shiftKey ? 10 : 1;
    const d: Record<string, [number, number]> = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
    const m = d[ev.key];
    if (!m) return;
    ev.preventDefault();
    const p = state.probe || { x: s.meta.width >> 1, y: s.meta.height >> 1 };
    state.probe = {
      x: Math.min(s.meta.width - 1, Math.max(0, p.x + m[0])),
      y: Math.min(s.meta.height - 1, Math.max(0, p.y + m[1])),
    };
    drawProbe();
  });

}
