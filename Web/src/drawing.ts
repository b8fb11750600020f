// Drawing the image: one reconstruction per animation frame, however many controls moved.

import { el } from "./dom";
import { state, gpu } from "./viewerState";
import { METHOD_IDS } from "./renderer";
import { updateColors } from "./colours";
import { effectiveFactors, resolvedMethod } from "./factors";
import { drawTf } from "./tfEditor";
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
  r.method = METHOD_IDS[m.name];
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

