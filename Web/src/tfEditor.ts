// The transfer-function editor: bars of the mean attenuation per bin, the factor line painted
// with the pointer or nudged with keys (or, in opacity-curve mode, the points of a new opacity
// function: opacityEditor.ts), and the colour strip with its draggable points.

import { el } from "./dom";
import { state } from "./viewerState";
import { toHex } from "./tf";
import { effectiveFactors, formatFactor, setFactor, syncFactorsText } from "./factors";
import { fillPoints, movePoint } from "./colours";
import { requestRedraw } from "./drawing";
import { drawOpacityCurve, opacityDrag, opacityInfo, opacityKey, opacityPointerDown } from "./opacityEditor";

// transfer-function editor: histogram bars, factor dots, colour strip
export const TF = { strip: 26, pad: 6, top: 8 };

export function tfGeom() {
  const c = el.tf;
  const w = c.width;
  const h = c.height;
  const n = state.factors.length;
  const plotH = h - TF.strip - TF.pad - TF.top;
  return { w, h, n, plotH, barW: w / n, stripY: h - TF.strip };
}

export const yOfFactor = (s: number) => s / (1 + s); // 1 in the middle, 0 at the bottom
export const factorOfY = (y: number) => {
  const t = Math.min(0.95, Math.max(0, y));
  return t / (1 - t);
};

export function drawTf(): void {
  const s = state.shown;
  const c = el.tf;
  const dpr = window.devicePixelRatio || 1;
  const want = Math.round((c.clientWidth || 360) * dpr);
  const wantH = Math.round((c.clientHeight || 190) * dpr);
  if (c.width !== want || c.height !== wantH) {
    c.width = want;
    c.height = wantH;
  }
  const g = c.getContext("2d")!;
  const { w, h, n, plotH, barW, stripY } = tfGeom();
  g.clearRect(0, 0, w, h);
  if (!s) return;
  const hist = s.histogram;
  const max = Math.max(...hist, 1e-30);
  const colors = state.colors;
  const f = effectiveFactors();
  for (let k = 0; k < n; k++) {
    const v = Math.sqrt(hist[k] / max);
    const bh = v * plotH;
    g.fillStyle = toHex([colors[3 * k], colors[3 * k + 1], colors[3 * k + 2]]);
    g.globalAlpha = 0.75;
    g.fillRect(k * barW + 0.5, TF.top + plotH - bh, Math.max(1, barW - 1), bh);
    g.globalAlpha = 1;
  }
  const y1 = TF.top + plotH * (1 - yOfFactor(1));
  if (state.tfMode === "opacity") {
    drawOpacityCurve(g, { w, plotH, top: TF.top }, dpr);
  } else {
    // s = 1 line
    g.strokeStyle = "#888";
    g.setLineDash([4 * dpr, 4 * dpr]);
    g.beginPath();
    g.moveTo(0, y1);
    g.lineTo(w, y1);
    g.stroke();
    g.setLineDash([]);
    // factors
    g.strokeStyle = "#fff";
    g.lineWidth = 1.5 * dpr;
    g.beginPath();
    for (let k = 0; k < n; k++) {
      const y = TF.top + plotH * (1 - yOfFactor(f[k]));
      if (k === 0) g.moveTo(k * barW, y);
      else g.lineTo(k * barW, y);
      g.lineTo((k + 1) * barW, y);
    }
    g.stroke();
  }
  // selected bin
  const sb = state.selectedBin;
  g.strokeStyle = "#5fa8ff";
  g.lineWidth = 2 * dpr;
  g.strokeRect(sb * barW + 1, TF.top, Math.max(2, barW - 2), plotH);
  // colour strip
  for (let k = 0; k < n; k++) {
    g.fillStyle = toHex([colors[3 * k], colors[3 * k + 1], colors[3 * k + 2]]);
    g.fillRect(k * barW, stripY, barW + 0.5, TF.strip);
  }
  if (state.colormap === "custom") {
    state.points.forEach((p, i) => {
      const x = p[0] * w;
      g.fillStyle = toHex([p[1], p[2], p[3]]);
      g.strokeStyle = i === state.selectedPoint ? "#5fa8ff" : "#fff";
      g.lineWidth = 2 * dpr;
      g.beginPath();
      g.moveTo(x, stripY - 2);
      g.lineTo(x - 6 * dpr, stripY + 10 * dpr);
      g.lineTo(x + 6 * dpr, stripY + 10 * dpr);
      g.closePath();
      g.fill();
      g.stroke();
    });
  }
  g.fillStyle = "#aaa";
  g.font = `${11 * dpr}px sans-serif`;
  if (state.tfMode === "opacity") {
    g.fillText("opacity 1", 2, TF.top + 10 * dpr);
    g.fillText("0", 2, TF.top + plotH - 2);
  } else {
    g.fillText("4", 2, TF.top + plotH * (1 - yOfFactor(4)) + 4 * dpr);
    g.fillText("1", 2, y1 - 2);
    g.fillText("0", 2, TF.top + plotH - 2);
  }
  const [s0, s1] = s.meta.range;
  const lo = s0 + (sb * (s1 - s0)) / n;
  const hi = s0 + ((sb + 1) * (s1 - s0)) / n;
  el.tfInfo.textContent = state.tfMode === "opacity" ? `bin ${sb}: [${lo.toPrecision(4)}, ${hi.toPrecision(4)}); ${opacityInfo(sb)}`
    : `bin ${sb}: [${lo.toPrecision(4)}, ${hi.toPrecision(4)}), mean F ${hist[sb].toPrecision(3)}, factor ${formatFactor(state.factors[sb])}` +
    (state.gain !== 1 ? ` × ${formatFactor(state.gain)}` : "") + " (bars: √ of the mean attenuation per bin)";
}


export function tfBinAt(ev: PointerEvent): { k: number; yFrac: number; strip: boolean; xFrac: number } {
  const rect = el.tf.getBoundingClientRect();
  const g = tfGeom();
  const sx = ((ev.clientX - rect.left) / rect.width) * g.w;
  const sy = ((ev.clientY - rect.top) / rect.height) * g.h;
  const k = Math.min(g.n - 1, Math.max(0, Math.floor(sx / g.barW)));
  return { k, yFrac: 1 - (sy - TF.top) / g.plotH, strip: sy >= g.stripY - 4, xFrac: Math.min(1, Math.max(0, sx / g.w)) };
}

export function wireTfEditor(): void {
  // transfer-function editor: paint factors, drag colour points
  let painting: { last: number; point: number | null; curve?: number } | null = null;
  const canvasXY = (ev: PointerEvent) => {
    const rect = el.tf.getBoundingClientRect();
    const g = tfGeom();
    return { x: ((ev.clientX - rect.left) / rect.width) * g.w, y: ((ev.clientY - rect.top) / rect.height) * g.h,
      geom: { w: g.w, plotH: g.plotH, top: TF.top } };
  };
  el.tf.addEventListener("pointerdown", (ev) => {
    if (!state.shown) return;
    el.tf.setPointerCapture(ev.pointerId);
    const b = tfBinAt(ev);
    if (b.strip && state.colormap === "custom") {
      let best = 0;
      state.points.forEach((p, i) => {
        if (Math.abs(p[0] - b.xFrac) < Math.abs(state.points[best][0] - b.xFrac)) best = i;
      });
      state.selectedPoint = best;
      painting = { last: b.k, point: best };
      fillPoints();
    } else if (state.tfMode === "opacity" && !b.strip) {
      const p = canvasXY(ev);
      state.selectedBin = b.k;
      painting = { last: b.k, point: null, curve: opacityPointerDown(p.x, p.y, p.geom, window.devicePixelRatio || 1) };
    } else if (state.tfMode === "opacity") {
      painting = null;
      state.selectedBin = b.k;
    } else {
      painting = { last: b.k, point: null };
      state.selectedBin = b.k;
      setFactor(b.k, factorOfY(b.yFrac) / state.gain);
      syncFactorsText();
    }
    requestRedraw();
  });
  el.tf.addEventListener("pointermove", (ev) => {
    if (!painting) return;
    const b = tfBinAt(ev);
    if (painting.curve !== undefined) {
      const p = canvasXY(ev);
      painting.curve = opacityDrag(painting.curve, p.x, p.y, p.geom);
      state.selectedBin = b.k;
      return;
    }
    if (painting.point !== null) {
      movePoint(painting.point, b.xFrac);
      painting.point = state.selectedPoint;
      return;
    }
    const v = factorOfY(b.yFrac) / state.gain;
    const [a, c] = painting.last < b.k ? [painting.last, b.k] : [b.k, painting.last];
    for (let k = a; k <= c; k++) setFactor(k, v);
    painting.last = b.k;
    state.selectedBin = b.k;
    syncFactorsText();
    requestRedraw();
  });
  const stop = () => (painting = null);
  el.tf.addEventListener("pointerup", stop);
  el.tf.addEventListener("pointercancel", stop);
  el.tf.addEventListener("keydown", (ev) => {
    if (state.tfMode === "opacity" && opacityKey(ev.key)) {
      ev.preventDefault();
      return;
    }
    if (state.tfMode === "opacity" && !["ArrowLeft", "ArrowRight", "Home", "End"].includes(ev.key)) return;
    const n = state.factors.length;
    const k = state.selectedBin;
    const nudge = (dy: number) => {
      const idx = ev.shiftKey ? Array.from({ length: n }, (_, i) => i) : [k];
      for (const i of idx) setFactor(i, factorOfY(yOfFactor(state.factors[i]) + dy));
    };
    switch (ev.key) {
      case "ArrowLeft": state.selectedBin = Math.max(0, k - 1); break;
      case "ArrowRight": state.selectedBin = Math.min(n - 1, k + 1); break;
      case "Home": state.selectedBin = 0; break;
      case "End": state.selectedBin = n - 1; break;
      case "ArrowUp": nudge(0.02); break;
      case "ArrowDown": nudge(-0.02); break;
      case "0": setFactor(k, 0); break;
      case "1": setFactor(k, 1); break;
      default: return;
    }
    ev.preventDefault();
    syncFactorsText();
    requestRedraw();
  });

}
