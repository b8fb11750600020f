// Drawing the image: one reconstruction per animation frame, however many controls moved.

import { el } from "./dom";
import { state, gpu } from "./viewerState";
import { METHOD_IDS } from "./renderer";
import { updateColors } from "./colours";
import { effectiveFactors, innerMethod, resolvedMethod } from "./factors";
import { layeredResult } from "./layered";
import { drawTf } from "./tfEditor";
import { drawLegend } from "./legend";
import { drawProbe, placeMarker } from "./probe";

let redrawQueued = false;

export function requestRedraw(): void {
  if (redrawQueued) return;
  redrawQueued = true;
  requestAnimationFrame(() => {
    redrawQueued = false;
    renderNow();
  });
}

export function renderNow(): void {
  const s = state.shown;
  const r = gpu.renderer;
  if (!s || !r || !r.ready) return;
  updateColors();
  const f = effectiveFactors();
  const m = resolvedMethod(f);
  if (m.name === "layered") {
    // computed by a worker; the layers method draws meanwhile
    const res = layeredResult(s, f, innerMethod());
    r.setModulated(res, res?.F, res?.T);
    r.method = METHOD_IDS.layers;
    if (!res) m.note = "layered: computing in a worker…; layers meanwhile";
  } else {
    r.setModulated(null);
    r.method = METHOD_IDS[m.name];
  }
  r.background = state.background;
  r.setBins(state.colors, f);
  r.render();
  state.frames++;
  el.methodInfo.textContent = m.note;
  if (state.firstImageMs === null) {
    state.firstImageMs = performance.now();
    performance.mark("raf-first-image");
  }
  drawTf();
  drawLegend();
  drawProbe();
  document.dispatchEvent(new CustomEvent("raf-rendered"));
}

/** Show the image as large as the box allows (and at most 80 % of the window's height). */
export function fitCanvas(): void {
  el.canvas.classList.toggle("pixelated", el.pixelated.checked);
  const s = state.shown;
  if (s) {
    const boxW = el.canvasBox.clientWidth || s.meta.width;
    const maxH = Math.max(120, window.innerHeight * 0.8);
    const scale = Math.min(boxW / s.meta.width, maxH / s.meta.height);
    el.canvas.style.width = `${Math.floor(s.meta.width * scale)}px`;
    el.canvas.style.height = `${Math.floor(s.meta.height * scale)}px`;
  }
  placeMarker();
}

