// The spread model of one depth interval (Python: raf.spread), in double precision: each bin's
// optical depth spread uniformly over [mu - sqrt(3) sd, mu + sqrt(3) sd] from its first two
// moments along the view (optical_depth_moment1 / 2), the light of every stretch of constant
// modulated extinction shared among its bins, the RAF's own F carried over with the weight
// min(s, 1/s) and the light rescaled to the exact 1 - T'. Method ``layered`` uses it in every
// interval when the layers carry the moments. A per-pixel port of the numpy code: the same
// stable sort of the 2N extent ends, the same sequential running sums, so the same numbers up
// to the rounding of the per-pixel sums of Tau.

/** Smallest half-width of a bin's spread, relative to the pixel's largest |mu| + half
 * (raf.spread.MIN_HALF_WIDTH). */
export const MIN_HALF_WIDTH = 1e-7;

const FLOAT64_MAX = Number.MAX_VALUE;

/** Scratch arrays for one bin count, so that the per-pixel loops allocate nothing. */
class Scratch {
  mu: Float64Array;
  half: Float64Array;
  dens: Float64Array;
  ends: Float64Array;
  order: Int32Array;
  rank: Int32Array;
  cumG: Float64Array;
  Ms: Float64Array;
  M1: Float64Array;
  ones: Float64Array;
  constructor(n: number) {
    this.mu = new Float64Array(n);
    this.half = new Float64Array(n);
    this.dens = new Float64Array(n);
    this.ends = new Float64Array(2 * n);
    this.order = new Int32Array(2 * n);
    this.rank = new Int32Array(2 * n);
    this.cumG = new Float64Array(2 * n);
    this.Ms = new Float64Array(n);
    this.M1 = new Float64Array(n);
    this.ones = new Float64Array(n).fill(1);
  }
}

const scratches = new Map<number, Scratch>();
function scratchFor(n: number): Scratch {
  let s = scratches.get(n);
  if (!s) scratches.set(n, (s = new Scratch(n)));
  return s;
}

/** numpy's nan_to_num on one value. */
const nanToNum = (v: number) => (Number.isNaN(v) ? 0 : v === Infinity ? FLOAT64_MAX : v === -Infinity ? -FLOAT64_MAX : v);

/** Mean and half-width of each bin's optical depth (raf.spread.moments_to_extent) into
 * ``mu`` and ``half``. */
export function momentsToExtent(Tau: ArrayLike<number>, M1: ArrayLike<number>, M2: ArrayLike<number>,
  n: number, mu: Float64Array, half: Float64Array): void {
  let scale = -Infinity;
  for (let k = 0; k < n; k++) {
    const t = Tau[k];
    const m = t > 0 ? M1[k] / t : 0;
    const v = t > 0 ? M2[k] / t - m * m : 0;
    mu[k] = m;
    half[k] = Math.sqrt(3 * Math.max(nanToNum(v), 0));
    const reach = Math.abs(m) + half[k];
    // np.max propagates NaN
    scale = Number.isNaN(reach) || Number.isNaN(scale) ? NaN : Math.max(scale, reach);
  }
  const least = MIN_HALF_WIDTH * (scale > 0 ? scale : 1);
  for (let k = 0; k < n; k++) half[k] = Math.max(half[k], least);
}

/** The 2N ends of the bins' extents, ``mu - half`` then ``mu + half``, into ``ends``, their
 * stable argsort (numpy's kind="stable") into ``order`` and each end's place in it into
 * ``rank``. They do not depend on the factors, so both sweeps of a pixel share them. */
function sortEnds(sc: Scratch, n: number): void {
  const { mu, half, ends, order, rank } = sc;
  for (let k = 0; k < n; k++) {
    ends[k] = mu[k] - half[k];
    ends[n + k] = mu[k] + half[k];
  }
  // insertion sort: only strictly greater ends move, so equal ends keep their index order
  const m = 2 * n;
  for (let j = 0; j < m; j++) {
    const v = ends[j];
    let i = j - 1;
    while (i >= 0 && ends[order[i]] > v) {
      order[i + 1] = order[i];
      i--;
    }
    order[i + 1] = j;
  }
  for (let r = 0; r < m; r++) rank[order[r]] = r;
}

/** Per-bin light M_k(s) of the spread model (raf.spread.model_attenuation) into ``out``: a
 * sweep over the 2N sorted ends of the bins' extents (``sortEnds`` first). */
function modelAttenuation(Tau: ArrayLike<number>, f: ArrayLike<number>, sc: Scratch, n: number, out: Float64Array): void {
  const { half, dens, ends, order, rank, cumG } = sc;
  for (let k = 0; k < n; k++) dens[k] = Tau[k] > 0 ? (f[k] * Tau[k]) / (2 * half[k]) : 0;
  // segment r lies between sorted ends r and r + 1
  const m = 2 * n;
  let e = 0;
  let live = 0;
  let front = 0;
  cumG[0] = 0;
  for (let r = 0; r < m - 1; r++) {
    const j = order[r];
    const k = j < n ? j : j - n;
    const lit = dens[k] > 0 ? 1 : 0;
    e += j < n ? dens[k] : -dens[k];
    live += j < n ? lit : -lit;
    const ee = live > 0 ? Math.max(e, 0) : 0;
    const length = ends[order[r + 1]] - ends[j];
    const S = ee * length;
    const G = ee > 0 ? (Math.exp(-front) * -Math.expm1(-S)) / ee : Math.exp(-front) * length;
    cumG[r + 1] = cumG[r] + G;
    front += S;
  }
  for (let k = 0; k < n; k++) {
    const collected = cumG[rank[n + k]] - cumG[rank[k]];
    out[k] = Math.max(dens[k] * collected, 0);
  }
}

const scaled = (tau: number, s: number) => (s === 0 ? 0 : s * tau);

/** The spread model of one interval (raf.spread.modulate) for one pixel: F' into ``out``,
 * returns T'. A pixel whose Tau or moments are not all finite (an opaque sample) keeps the
 * light of its bins, scaled to 1 - T'. */
export function spreadInto(F: ArrayLike<number>, Tau: ArrayLike<number>, M1: ArrayLike<number>, M2: ArrayLike<number>,
  f: ArrayLike<number>, out: Float64Array): number {
  const n = F.length;
  let sum = 0;
  let finite = true;
  for (let k = 0; k < n; k++) {
    sum += scaled(Tau[k], f[k]);
    if (!Number.isFinite(Tau[k]) || !Number.isFinite(M1[k]) || !Number.isFinite(M2[k])) finite = false;
  }
  const Tp = Math.exp(-sum);
  if (finite) {
    const sc = scratchFor(n);
    momentsToExtent(Tau, M1, M2, n, sc.mu, sc.half);
    sortEnds(sc, n);
    modelAttenuation(Tau, f, sc, n, sc.Ms);
    modelAttenuation(Tau, sc.ones, sc, n, sc.M1);
    for (let k = 0; k < n; k++) {
      const ratio = sc.M1[k] > 0 && F[k] > 0 ? F[k] / sc.M1[k] : 1;
      const w = f[k] > 0 ? Math.min(f[k], 1 / f[k]) : 0;
      out[k] = sc.Ms[k] * Math.pow(ratio, w);
    }
  } else {
    for (let k = 0; k < n; k++) out[k] = f[k] > 0 ? F[k] : 0;
  }
  let total = 0;
  for (let k = 0; k < n; k++) total += out[k];
  const norm = total > 0 ? (1 - Tp) / total : 0;
  for (let k = 0; k < n; k++) out[k] *= norm;
  return Tp;
}

/** The moments back from the form a quantising encoding stores them in (raf.encodings
 * moments_from_forms; docs/format.md): ``mean`` = M1 / Tau and ``sd`` = sqrt(M2 / Tau - mu^2)
 * of each bin, times the decoded Tau: M1 = Tau mu, M2 = Tau (sd^2 + mu^2), in double and
 * rounded to float32 as the Python reader's arrays; 0 where Tau is 0, +inf where it is +inf.
 * ``M1`` holds the means and ``M2`` the sds on entry, the moments on return. */
export function momentsFromForms(Tau: ArrayLike<number>, M1: Float64Array, M2: Float64Array, n: number): void {
  for (let k = 0; k < n; k++) {
    const t = Tau[k];
    if (t === Infinity) {
      M1[k] = M2[k] = Infinity;
    } else if (Number.isFinite(t) && t > 0) {
      const mu = M1[k];
      const sd = M2[k];
      M1[k] = Math.fround(t * mu);
      M2[k] = Math.fround(t * (sd * sd + mu * mu));
    } else {
      M1[k] = M2[k] = 0;
    }
  }
}
