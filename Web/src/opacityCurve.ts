// Per-bin opacity factors from a new opacity function, exactly as
// raf.modulation.opacity_scale_from_opacity derives them (contract section 9): the factor that
// turns an old sample of value v into a new one is tau(a_new(v)) / tau(a_old(v)) with
// tau(a) = -ln(1 - a), taken at the bin centre; where the old opacity is 0 at the centre, the
// ratio of the bin means of tau (33 evenly spaced points, ends included) is used instead, and a
// bin with no old opacity at all keeps factor 1 (the RAF holds nothing of it).

/** (v, a) points in data units, sorted by v. */
export type OpacityPoint = [number, number];

/** Largest opacity used for optical depths (raf.modulation.MAX_OPACITY). */
export const MAX_OPACITY = 1 - 1e-6;
const BIN_SAMPLES = 33;

/** numpy.interp: piecewise linear through the points, constant beyond the ends. */
export function opacityAt(points: OpacityPoint[], v: number): number {
  const n = points.length;
  if (v <= points[0][0]) return points[0][1];
  if (v >= points[n - 1][0]) return points[n - 1][1];
  // numpy.interp picks the interval with xp[j] <= v < xp[j + 1]
  let j = 0;
  for (let m = 0; m < n - 1; m++) if (points[m][0] <= v) j = m;
  const [x0, a0] = points[j];
  const [x1, a1] = points[j + 1];
  if (x1 === x0) return a1;
  return a0 + ((v - x0) * (a1 - a0)) / (x1 - x0);
}

const tau = (a: number) => -Math.log1p(-Math.min(MAX_OPACITY, Math.max(0, a)));

/** ``(factors, unseen)`` for ``bins`` bins over ``range``: see the file's comment. */
export function factorsFromOpacity(old: OpacityPoint[], next: OpacityPoint[], bins: number,
  range: [number, number]): { factors: Float64Array; unseen: number[] } {
  const [s0, s1] = range;
  const step = (s1 - s0) / bins;
  const factors = new Float64Array(bins).fill(1);
  const unseen: number[] = [];
  for (let k = 0; k < bins; k++) {
    const c = s0 + (k + 0.5) * step;
    const tOld = tau(opacityAt(old, c));
    if (tOld > 0) {
      factors[k] = tau(opacityAt(next, c)) / tOld;
      continue;
    }
    const e0 = s0 + k * step;
    const e1 = k + 1 === bins ? s1 : s0 + (k + 1) * step;
    let mOld = 0;
    let mNew = 0;
    for (let i = 0; i < BIN_SAMPLES; i++) {
      const v = e0 + (i / (BIN_SAMPLES - 1)) * (e1 - e0);
      mOld += tau(opacityAt(old, v));
      mNew += tau(opacityAt(next, v));
    }
    mOld /= BIN_SAMPLES;
    mNew /= BIN_SAMPLES;
    if (mOld > 0) factors[k] = mNew / mOld;
    else if (mNew > 0) unseen.push(k);
  }
  return { factors, unseen };
}

/** "v a, v a, …" (the editor's text field) to sorted points, or an error message. */
export function parseOpacityPoints(text: string): OpacityPoint[] | string {
  const nums = text.split(/[\s,;]+/).filter(Boolean).map(Number);
  if (nums.length < 4 || nums.length % 2) return "give pairs of numbers: value opacity, value opacity, … (at least two)";
  if (nums.some((v) => !Number.isFinite(v))) return "not a number";
  const pts: OpacityPoint[] = [];
  for (let i = 0; i < nums.length; i += 2) {
    if (nums[i + 1] < 0 || nums[i + 1] > 1) return `opacity ${nums[i + 1]} is not in [0, 1]`;
    pts.push([nums[i], nums[i + 1]]);
  }
  pts.sort((a, b) => a[0] - b[0]);
  return pts;
}

export function formatOpacityPoints(points: OpacityPoint[]): string {
  return points.map(([v, a]) => `${Number(v.toPrecision(6))} ${Number(a.toPrecision(6))}`).join(", ");
}
