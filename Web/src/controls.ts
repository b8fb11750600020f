// The page's controls other than the editors: store form, time steps, views, playing,
// download, background, keyboard shortcuts; wire() connects every control of the page.

import { el } from "./dom";
import { state, gpu } from "./viewerState";
import { fromHex } from "./tf";
import { setStatus, message, shownText } from "./messages";
import { open, showSelected, entriesOfStep, fillViews } from "./entries";
import { renderNow, requestRedraw, fitCanvas } from "./drawing";
import { wireColours } from "./colours";
import { wireFactors } from "./factors";
import { wireProbe } from "./probe";
import { wireTfEditor } from "./tfEditor";
import { wireOpacityEditor } from "./opacityEditor";

export function setStep(i: number): void {
  if (!state.steps.length) return;
  const n = state.steps.length;
  state.stepIndex = ((i % n) + n) % n;
  el.time.value = String(state.stepIndex);
  fillViews();
  void showSelected();
}

export function nextView(): void {
  const list = entriesOfStep(state.steps[state.stepIndex]);
  if (list.length < 2) return;
  const i = list.findIndex((e) => e.view === state.view);
  state.view = list[(i + 1) % list.length].view;
  el.view.value = String(state.view);
  void showSelected();
}

let playTimer: number | null = null;

export function setPlaying(on: boolean): void {
  state.playing = on && state.steps.length > 1;
  el.play.textContent = state.playing ? "❚❚ Pause" : "▶ Play";
  el.play.setAttribute("aria-pressed", String(state.playing));
  if (playTimer !== null) clearInterval(playTimer);
  playTimer = null;
  if (state.playing) {
    playTimer = window.setInterval(() => {
      if (!state.loading) setStep(state.stepIndex + 1);
    }, 400);
  }
}

export function download(): void {
  const s = state.shown;
  if (!s) return;
  renderNow();
  el.canvas.toBlob((blob) => {
    if (!blob) {
      message("the image could not be turned into a PNG");
      return;
    }
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = `raf_t${s.meta.entry.time_step}_v${s.meta.entry.view}.png`;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  }, "image/png");
}

export function wire(): void {
  el.form.addEventListener("submit", (ev) => {
    ev.preventDefault();
    const u = el.url.value.trim() || "store/";
    const q = new URLSearchParams(location.search);
    q.set("store", u);
    history.replaceState(null, "", `?${q}`);
    void open(u);
  });
  el.cancel.onclick = () => {
    state.gen++;
    gpu.pool?.cancelOthers(state.gen);
    state.loading = false;
    el.progressBox.hidden = true;
    setStatus(state.shown ? `Cancelled; ${shownText()}.` : "Cancelled.");
  };
  el.time.addEventListener("input", () => setStep(Number(el.time.value)));
  el.view.addEventListener("change", () => {
    state.view = Number(el.view.value);
    void showSelected();
  });
  el.play.onclick = () => setPlaying(!state.playing);
  wireColours();
  wireFactors();
  el.background.addEventListener("input", () => {
    state.background = fromHex(el.background.value);
    requestRedraw();
  });
  el.pixelated.addEventListener("change", fitCanvas);
  el.download.onclick = download;
  wireProbe();
  wireTfEditor();
  wireOpacityEditor();

  // shortcuts outside text fields
  document.addEventListener("keydown", (ev) => {
    const t = ev.target as HTMLElement;
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
    if (t && (t.tagName === "INPUT" && (t as HTMLInputElement).type === "text" || t.tagName === "SELECT" || t.tagName === "TEXTAREA")) return;
    if (t === el.tf && ["0", "1"].includes(ev.key)) return;
    switch (ev.key) {
      case "p": setPlaying(!state.playing); break;
      case "[": setStep(state.stepIndex - 1); break;
      case "]": setStep(state.stepIndex + 1); break;
      case "v": nextView(); break;
      case "d": download(); break;
      default: return;
    }
    ev.preventDefault();
  });
  window.addEventListener("resize", () => {
    fitCanvas();
    requestRedraw();
  });
}

