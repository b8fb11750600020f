// Turning the codes of a store's PNG planes into float32 values, for the encodings whose values
// the shader does not decode itself: png16-log planes (uniform in ln v), and the model
// encodings of F (gmm, gmm-fixed: Gaussian mixtures over the bin axis; kde: kernel estimates).
// Direct ports of the Python reader (raf/encodings/planes.py, gmm.py, kde.py): the codes are
// dequantised in double precision, the model is evaluated in double precision, and the result
// is rounded to float32 as the Python reader's arrays are.

/** One set of quantised planes as the worker received it. */
export interface CodePlanes {
  codes: (Uint8Array | Uint16Array)[];
  offset: number[];
  scale: number[];
  bits: number;
  posinf: boolean;
}

const levels = (bits: number, posinf: boolean) => (1 << bits) - (posinf ? 2 : 1);

/** Linear dequantisation: ``offset + q * scale / Qf`` (float64). */
export function dequantize(codes: Uint8Array | Uint16Array, offset: number, scale: number, bits: number,
  posinf: boolean): Float64Array {
  const qf = levels(bits, posinf);
  const top = (1 << bits) - 1;
  const out = new Float64Array(codes.length);
  for (let i = 0; i < codes.length; i++) {
    const q = codes[i];
    out[i] = posinf && q === top ? Infinity : offset + (q * scale) / qf;
  }
  return out;
}

/** png16-log: code 0 is 0, code q >= 1 is ``exp(offset + (q - 1) * scale / Qf)`` with Qf one
 * less than the linear planes' (``docs/format.md``, "png16-log"), +inf for the reserved code.
 * Throws when a code decodes beyond float32's range (a damaged record). */
export function dequantizeLog(codes: Uint8Array | Uint16Array, offset: number, scale: number, bits: number,
  posinf: boolean): Float32Array {
  const qf = levels(bits, posinf) - 1;
  const top = (1 << bits) - 1;
  const out = new Float32Array(codes.length);
  for (let i = 0; i < codes.length; i++) {
    const q = codes[i];
    if (q === 0) out[i] = 0;
    else if (posinf && q === top) out[i] = Infinity;
    else {
      const v = Math.exp(offset + ((q - 1) * scale) / qf);
      if (v > 3.4028234663852886e38) throw new Error(`codes decode beyond float32's range (offset ${offset}, scale ${scale})`);
      out[i] = v;
    }
  }
  return out;
}

/** gmm / gmm-fixed (raf/encodings/gmm.py ``evaluate``): per pixel the sum over its ``count``
 * components of ``w_j g_j(k) / sum_i g_j(i)``, ``g_j(k) = exp(-(k + 0.5 - mu_j)^2 / (2 sigma_j^2))``,
 * each Gaussian taken relative to its largest value over the bins. Returns N float32 planes. */
export function evaluateGmm(count: Uint8Array, w: Float64Array[], mu: Float64Array[],
  sigma: Float64Array[] | number, bins: number): Float32Array[] {
  const px = count.length;
  const k = w.length;
  for (let i = 0; i < px; i++) {
    if (count[i] > k) {
      throw new Error(`promises ${count[i]} components at pixel ${i}, but only ${k} are stored`);
    }
  }
  const out: Float32Array[] = [];
  for (let b = 0; b < bins; b++) out.push(new Float32Array(px));
  const acc = new Float64Array(bins);
  const e = new Float64Array(bins);
  for (let i = 0; i < px; i++) {
    acc.fill(0);
    const c = count[i];
    for (let j = 0; j < c; j++) {
      const s = typeof sigma === "number" ? sigma : sigma[j][i];
      const m = mu[j][i];
      const den = 2 * s * s;
      let min = Infinity;
      for (let b = 0; b < bins; b++) {
        const d = b + 0.5 - m;
        e[b] = (d * d) / den;
        if (e[b] < min) min = e[b];
      }
      let sum = 0;
      for (let b = 0; b < bins; b++) {
        e[b] = Math.exp(-(e[b] - min));
        sum += e[b];
      }
      const f = w[j][i] / sum;
      for (let b = 0; b < bins; b++) acc[b] += e[b] * f;
    }
    for (let b = 0; b < bins; b++) {
      if (!Number.isFinite(acc[b])) throw new Error(`the mixture decodes to NaN or infinity (first at pixel ${i})`);
      out[b][i] = acc[b];
    }
  }
  return out;
}

/** B[k][m] of raf/encodings/kde.py ``decode_matrix``: bins from M estimates, each column taken
 * relative to its largest term and normalised to sum 1. */
export function kdeDecodeMatrix(bins: number, estimates: number, bandwidth: number): Float64Array[] {
  const c = Array.from({ length: bins }, (_, k) => k + 0.5);
  const x = Array.from({ length: estimates }, (_, m) => (m + 0.5) * (bins / estimates));
  const B = c.map(() => new Float64Array(estimates));
  for (let m = 0; m < estimates; m++) {
    let min = Infinity;
    const e = c.map((ck) => {
      const d = ck - x[m];
      const v = (d * d) / (2 * bandwidth * bandwidth);
      if (v < min) min = v;
      return v;
    });
    let sum = 0;
    const g = e.map((v) => {
      const t = Math.exp(-(v - min));
      sum += t;
      return t;
    });
    for (let k = 0; k < bins; k++) B[k][m] = g[k] / sum;
  }
  return B;
}

/** kde: ``F^(k) = sum_m B[k, m] E_m`` over the decoded estimates (float64), as float32 planes. */
export function evaluateKde(est: Float64Array[], bins: number, bandwidth: number): Float32Array[] {
  const m = est.length;
  const px = est[0].length;
  const B = kdeDecodeMatrix(bins, m, bandwidth);
  const out: Float32Array[] = [];
  for (let k = 0; k < bins; k++) {
    const row = B[k];
    const o = new Float32Array(px);
    for (let i = 0; i < px; i++) {
      let v = 0;
      for (let j = 0; j < m; j++) v += row[j] * est[j][i];
      if (!Number.isFinite(v)) throw new Error(`the estimates decode to NaN or infinity (first at pixel ${i})`);
      o[i] = v;
    }
    out.push(o);
  }
  return out;
}

/** png-light (raf/encodings/light.py): the light curve ``G(x) = x^a`` up to the knee x0, then a
 * straight line of the same slope, and its inverse. */
function lightInverse(y: number, a: number, knee: number): number {
  const g0 = Math.pow(knee, a);
  if (y <= 0) return 0;
  if (y <= g0) return Math.pow(y, 1 / a);
  return knee + (y - g0) / (a * Math.pow(knee, a - 1));
}

/** The codes of a png-light plane from its 8-bit image: W x H, or W x 2H (low bytes, then high). */
export function joinLightCodes(image: Uint8Array, pixels: number): Uint16Array {
  const out = new Uint16Array(pixels);
  const wide = image.length === 2 * pixels;
  for (let i = 0; i < pixels; i++) out[i] = wide ? image[i] | (image[pixels + i] << 8) : image[i];
  return out;
}

/** T^ = G^-1(qT w), as float32. */
export function decodeLightT(qT: Uint16Array, step: number, a: number, knee: number): Float32Array {
  const out = new Float32Array(qT.length);
  for (let i = 0; i < qT.length; i++) out[i] = lightInverse(qT[i] * step, a, knee);
  return out;
}

/** F^_k = G^-1((qT + q) w) - G^-1(qT w) (0 for code 0), as float32. */
export function decodeLightF(q: Uint16Array, qT: Uint16Array, step: number, a: number, knee: number): Float32Array {
  const out = new Float32Array(q.length);
  for (let i = 0; i < q.length; i++) {
    if (q[i] === 0) continue;
    const v = lightInverse((qT[i] + q[i]) * step, a, knee) - lightInverse(qT[i] * step, a, knee);
    if (!Number.isFinite(v)) throw new Error(`codes decode beyond float32's range (pixel ${i})`);
    out[i] = v > 0 ? v : 0;
  }
  return out;
}

/** png-depth (raf/encodings/depth.py, docs/format.md "png-depth"): the constants of the code
 * curve phi of an optical depth (correctly rounded e, exp(-1) and ln 10, as the Python and C++
 * readers write them). */
const E = 2.718281828459045;
const E1 = 0.36787944117144233;
const LN10 = 2.302585092994046;
const PHI_1 = 1 - E1;
const PHI_2 = PHI_1 + LN10 / E;
const PHI_INF = PHI_2 + E1;

function depthPhiInverse(u: number): number {
  if (u <= PHI_1) return -0.5 * Math.log1p(-u);
  if (u <= PHI_2) return 0.5 * Math.exp((u - PHI_1) * E);
  return -5 * Math.log(Math.max(PHI_INF - u, 1e-300));
}

/** F (one plane per bin) and T of png-depth's code planes, front to back from L = 1:
 * scale = L^0.2 / step, code >= ceil(PHI_INF scale) is opaque, else tau = phi^-1(code / scale);
 * F_k = L (1 - exp(-tau)), L *= exp(-tau); T is the light left. As float32. */
export function decodeDepth(codes: Uint16Array[], step: number): { F: Float32Array[]; T: Float32Array } {
  const px = codes.length ? codes[0].length : 0;
  const F = codes.map(() => new Float32Array(px));
  const T = new Float32Array(px);
  for (let i = 0; i < px; i++) {
    let reach = 1;
    for (let k = 0; k < codes.length; k++) {
      const scale = Math.pow(Math.max(reach, 1e-300), 0.2) / step;
      const q = codes[k][i];
      const tau = q >= Math.ceil(PHI_INF * scale) ? Infinity : depthPhiInverse(q / scale);
      F[k][i] = reach * -Math.expm1(-tau);
      reach = reach * Math.exp(-tau);
    }
    T[i] = reach;
  }
  return { F, T };
}
