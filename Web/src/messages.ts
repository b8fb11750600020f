// The status line and the list of messages above the image.

import { el } from "./dom";
import { state } from "./viewerState";

export function setStatus(text: string): void {
  el.status.textContent = text;
}

export function message(text: string, kind: "error" | "warn" = "error"): void {
  const li = document.createElement("li");
  li.className = kind;
  const close = document.createElement("button");
  close.type = "button";
  close.textContent = "×";
  close.setAttribute("aria-label", "Dismiss");
  close.onclick = () => li.remove();
  li.append(close, document.createTextNode(text));
  el.messages.prepend(li);
  while (el.messages.children.length > 8) el.messages.lastElementChild!.remove();
  if (kind === "error") state.lastError = text;
}

export function shownText(): string {
  const s = state.shown;
  if (!s) return "nothing is shown yet";
  const e = s.meta.entry;
  return `the image shown is still time step ${e.time_step}, view ${e.view}`;
}

export function statusOfShown(): string {
  const s = state.shown;
  if (!s) return "";
  const m = s.meta;
  const order = s.channelsPending ? " · loading channels…" : s.orderState === "pending" ? " · computing depth order…" : "";
  return `Time step ${m.entry.time_step}, view ${m.entry.view}: ${m.width} × ${m.height}, ${m.bins} bins, ${m.encoding}` +
    (s.D || s.Tau ? `, channels ${[s.D ? "depth_moment" : "", s.Tau ? "optical_depth" : ""].filter(Boolean).join(", ")}` : "") +
    (s.layers ? `, ${s.layers.length} depth layers${s.layers.every((l) => l.M1 && l.M2) ? " with optical-depth moments" : ""}` : "") + order;
}

