// Bin colours (Python: raf.tf). Named colour maps are the ParaView presets of
// Python/raf/colormaps.json (256 samples on [0, 1], interpolated linearly in RGB), rescaled to
// the store's range; the colour of bin k is the map at the bin centre s0 + (k + 0.5)(s1 - s0)/N.

import maps from "../../Python/raf/colormaps.json";
import { ColorSpace, evaluate } from "./colorspace";

export type ColorPoint = [number, number, number, number]; // x, r, g, b

interface MapDoc {
  paraview_name: string;
  RGBPoints: number[];
}

const MAPS = (maps as { maps: Record<string, MapDoc> }).maps;

export function colormapNames(): string[] {
  return Object.keys(MAPS);
}

export function paraviewName(name: string): string {
  return MAPS[name]?.paraview_name ?? name;
}

/** The (x, r, g, b) points of a named map, x in [0, 1]. */
export function colormapPoints(name: string): ColorPoint[] {
  const m = MAPS[name];
  if (!m) throw new Error(`unknown colour map ${name}`);
  const out: ColorPoint[] = [];
  for (let i = 0; i < m.RGBPoints.length; i += 4) {
    out.push([m.RGBPoints[i], m.RGBPoints[i + 1], m.RGBPoints[i + 2], m.RGBPoints[i + 3]]);
  }
  return out;
}

/** numpy.interp: piecewise linear through (xp, fp), constant beyond the ends. */
export function interp(x: number, xp: ArrayLike<number>, fp: ArrayLike<number>): number {
  const n = xp.length;
  if (x <= xp[0]) return fp[0];
  if (x >= xp[n - 1]) return fp[n - 1];
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (xp[mid] <= x) lo = mid;
    else hi = mid;
  }
  const dx = xp[hi] - xp[lo];
  if (dx === 0) return fp[hi];
  const slope = (fp[hi] - fp[lo]) / dx;
  return slope * (x - xp[lo]) + fp[lo];
}

export function binCenters(bins: number, range: [number, number]): Float64Array {
  const [s0, s1] = range;
  const step = (s1 - s0) / bins;
  const c = new Float64Array(bins);
  for (let k = 0; k < bins; k++) c[k] = s0 + (k + 0.5) * step;
  return c;
}

/** The N x 3 bin colours for points defined on [0, 1] (rescaled to ``range``), interpolated in
 * ``space`` as vtkColorTransferFunction does (RGB for the named maps, which are sampled finely). */
export function sampleColors(points: ColorPoint[], bins: number, range: [number, number],
  space: ColorSpace = "RGB", hsvWrap = false): Float64Array {
  const [s0, s1] = range;
  const sorted = [...points].sort((a, b) => a[0] - b[0]);
  const centers = binCenters(bins, range);
  const out = new Float64Array(bins * 3);
  if (space === "RGB") {
    const xp = sorted.map((p) => s0 + p[0] * (s1 - s0));
    for (let c = 0; c < 3; c++) {
      const fp = sorted.map((p) => p[c + 1]);
      for (let k = 0; k < bins; k++) out[3 * k + c] = interp(centers[k], xp, fp);
    }
    return out;
  }
  const scaled = sorted.map((p) => [s0 + p[0] * (s1 - s0), p[1], p[2], p[3]] as ColorPoint);
  for (let k = 0; k < bins; k++) out.set(evaluate(scaled, centers[k], space, hsvWrap), 3 * k);
  return out;
}

/** A few points of a map to start editing from (evenly spaced samples of it). */
export function editablePoints(name: string, count = 7): ColorPoint[] {
  const pts = colormapPoints(name);
  const xp = pts.map((p) => p[0]);
  const out: ColorPoint[] = [];
  for (let i = 0; i < count; i++) {
    const x = i / (count - 1);
    out.push([x, interp(x, xp, pts.map((p) => p[1])), interp(x, xp, pts.map((p) => p[2])), interp(x, xp, pts.map((p) => p[3]))]);
  }
  return out;
}

export function toHex(rgb: ArrayLike<number>): string {
  return "#" + [0, 1, 2].map((i) => Math.round(Math.min(1, Math.max(0, rgb[i])) * 255).toString(16).padStart(2, "0")).join("");
}

export function fromHex(hex: string): [number, number, number] {
  const m = /^#?([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(hex.trim());
  if (!m) throw new Error(`not a colour: ${hex}`);
  return [parseInt(m[1], 16) / 255, parseInt(m[2], 16) / 255, parseInt(m[3], 16) / 255];
}
