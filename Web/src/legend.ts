// The colour legend under the image: the bin colours in order over the bin range [s0, s1],
// with the array's name and the ends of the range.

import { el } from "./dom";
import { state } from "./viewerState";
import { toHex } from "./tf";

const fmt = (v: number) => Number(v.toPrecision(4)).toString();

export function drawLegend(): void {
  const s = state.shown;
  el.legend.hidden = !s;
  if (!s) return;
  const n = s.meta.bins;
  const c = el.legendBar;
  const g = c.getContext("2d")!;
  g.clearRect(0, 0, c.width, c.height);
  const colors = state.colors;
  for (let k = 0; k < n; k++) {
    const x0 = Math.round((k * c.width) / n);
    const x1 = Math.round(((k + 1) * c.width) / n);
    g.fillStyle = toHex([colors[3 * k], colors[3 * k + 1], colors[3 * k + 2]]);
    g.fillRect(x0, 0, x1 - x0, c.height);
  }
  const [s0, s1] = s.meta.range;
  const name = typeof s.meta.raw.array === "string" ? `${s.meta.raw.array}: ` : "";
  el.legendText.textContent = `${name}${fmt(s0)} … ${fmt(s1)} (${n} bins of ${fmt((s1 - s0) / n)})`;
}
