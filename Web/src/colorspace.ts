// Colour interpolation between two control points as vtkColorTransferFunction does it (Python:
// raf.colorspace, which a test holds to VTK's own class): RGB, HSV (VTK's hue in [0, 1), HSVWrap
// off as in ParaView's colour maps unless asked), CIE L*a*b* (sRGB gamma, D65 white, the result
// clipped into the RGB cube as VTK clips it) and Moreland's Diverging (Msh, a white midpoint
// between distinct saturated ends).

export type RGB = [number, number, number];
export const SPACES = ["RGB", "HSV", "Lab", "Diverging"] as const;
export type ColorSpace = (typeof SPACES)[number];

export function checkSpace(name: string): ColorSpace {
  const s = SPACES.find((x) => x.toLowerCase() === String(name).toLowerCase());
  if (!s) throw new Error(`colour space ${name} is not supported; use one of ${SPACES.join(", ")}`);
  return s;
}

const WHITE: RGB = [0.9505, 1.0, 1.089];

function rgbToXyz(c: RGB): RGB {
  const l = c.map((v) => (v > 0.04045 ? Math.pow((v + 0.055) / 1.055, 2.4) : v / 12.92));
  return [
    l[0] * 0.4124 + l[1] * 0.3576 + l[2] * 0.1805,
    l[0] * 0.2126 + l[1] * 0.7152 + l[2] * 0.0722,
    l[0] * 0.0193 + l[1] * 0.1192 + l[2] * 0.9505,
  ];
}

function xyzToLab(xyz: RGB): RGB {
  const f = xyz.map((v, i) => {
    const t = v / WHITE[i];
    return t > 0.008856 ? Math.cbrt(t) : 7.787 * t + 16 / 116;
  });
  return [116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])];
}

function labToXyz(lab: RGB): RGB {
  const fy = (lab[0] + 16) / 116;
  const f = [lab[1] / 500 + fy, fy, fy - lab[2] / 200];
  return f.map((v, i) => (v ** 3 > 0.008856 ? v ** 3 : (v - 16 / 116) / 7.787) * WHITE[i]) as RGB;
}

function xyzToRgb(xyz: RGB): RGB {
  const [x, y, z] = xyz;
  let c = [
    x * 3.2406 + y * -1.5372 + z * -0.4986,
    x * -0.9689 + y * 1.8758 + z * 0.0415,
    x * 0.0557 + y * -0.204 + z * 1.057,
  ].map((v) => (v > 0.0031308 ? 1.055 * Math.pow(v, 1 / 2.4) - 0.055 : 12.92 * v));
  const top = Math.max(c[0], c[1], c[2]);
  if (top > 1) c = c.map((v) => v / top);
  return c.map((v) => Math.max(v, 0)) as RGB;
}

export const rgbToLab = (c: RGB): RGB => xyzToLab(rgbToXyz(c));
export const labToRgb = (c: RGB): RGB => xyzToRgb(labToXyz(c));

export function rgbToHsv(c: RGB): RGB {
  const [r, g, b] = c;
  const cmax = Math.max(r, g, b);
  const cmin = Math.min(r, g, b);
  const s = cmax > 0 ? (cmax - cmin) / cmax : 0;
  if (!(s > 0)) return [0, s, cmax];
  const d = cmax - cmin;
  let h = r === cmax ? (g - b) / d / 6 : g === cmax ? 1 / 3 + (b - r) / d / 6 : 2 / 3 + (r - g) / d / 6;
  if (h < 0) h += 1;
  return [h, s, cmax];
}

export function hsvToRgb(hsv: RGB): RGB {
  const [h, s, v] = hsv;
  const six = 1 / 6;
  let rgb: RGB;
  if (h > six && h <= 2 * six) rgb = [(2 * six - h) / six, 1, 0];
  else if (h > 2 * six && h <= 0.5) rgb = [0, 1, (h - 2 * six) / six];
  else if (h > 0.5 && h <= 4 * six) rgb = [0, (4 * six - h) / six, 1];
  else if (h > 4 * six && h <= 5 * six) rgb = [(h - 4 * six) / six, 0, 1];
  else if (h > 5 * six && h <= 1) rgb = [1, 0, (1 - h) / six];
  else rgb = [1, h / six, 0];
  return rgb.map((x) => (s * x + (1 - s)) * v) as RGB;
}

function labToMsh(lab: RGB): RGB {
  const [L, a, b] = lab;
  const M = Math.sqrt(L * L + a * a + b * b);
  const s = M > 0.001 ? Math.acos(Math.max(-1, Math.min(1, L / M))) : 0;
  const h = s > 0.001 ? Math.atan2(b, a) : 0;
  return [M, s, h];
}

function mshToLab(msh: RGB): RGB {
  const [M, s, h] = msh;
  return [M * Math.cos(s), M * Math.sin(s) * Math.cos(h), M * Math.sin(s) * Math.sin(h)];
}

function angleDiff(a1: number, a2: number): number {
  let d = Math.abs(a1 - a2) % (2 * Math.PI);
  if (d > Math.PI) d = 2 * Math.PI - d;
  return d;
}

function adjustHue(msh: RGB, unsatM: number): number {
  if (msh[0] >= unsatM - 0.1) return msh[2];
  const spin = (msh[1] * Math.sqrt(unsatM * unsatM - msh[0] * msh[0])) / (msh[0] * Math.sin(msh[1]));
  return msh[2] > -0.3 * Math.PI ? msh[2] + spin : msh[2] - spin;
}

function diverging(c1: RGB, c2: RGB, t: number): RGB {
  let m1 = labToMsh(rgbToLab(c1));
  let m2 = labToMsh(rgbToLab(c2));
  if (m1[1] > 0.05 && m2[1] > 0.05 && angleDiff(m1[2], m2[2]) > 0.33 * Math.PI) {
    const mid = Math.max(m1[0], m2[0], 88);
    if (t < 0.5) {
      m2 = [mid, 0, 0];
      t = 2 * t;
    } else {
      m1 = [mid, 0, 0];
      t = 2 * t - 1;
    }
  }
  if (m1[1] < 0.05 && m2[1] > 0.05) m1 = [m1[0], m1[1], adjustHue(m2, m1[0])];
  else if (m2[1] < 0.05 && m1[1] > 0.05) m2 = [m2[0], m2[1], adjustHue(m1, m2[0])];
  const m = m1.map((v, i) => (1 - t) * v + t * m2[i]) as RGB;
  return labToRgb(mshToLab(m));
}

/** Colour at fraction t in [0, 1] between c1 and c2, interpolated in `space`. */
export function interpolate(space: ColorSpace, c1: RGB, c2: RGB, t: number, hsvWrap = false): RGB {
  const lerp = (a: RGB, b: RGB): RGB => a.map((v, i) => (1 - t) * v + t * b[i]) as RGB;
  switch (space) {
    case "RGB":
      return lerp(c1, c2);
    case "HSV": {
      const h1 = rgbToHsv(c1);
      const h2 = rgbToHsv(c2);
      if (hsvWrap && Math.abs(h1[0] - h2[0]) > 0.5) {
        if (h1[0] > h2[0]) h1[0] -= 1;
        else h2[0] -= 1;
      }
      const h = lerp(h1, h2);
      if (h[0] < 0) h[0] += 1;
      return hsvToRgb(h);
    }
    case "Lab":
      return labToRgb(lerp(rgbToLab(c1), rgbToLab(c2)));
    default:
      return diverging(c1, c2, t);
  }
}

/** The colour of (x, r, g, b) points at v: constant beyond the ends, `space` in between. */
export function evaluate(points: [number, number, number, number][], v: number,
  space: ColorSpace = "RGB", hsvWrap = false): RGB {
  const n = points.length;
  if (!(v > points[0][0])) return [points[0][1], points[0][2], points[0][3]];
  if (v >= points[n - 1][0]) return [points[n - 1][1], points[n - 1][2], points[n - 1][3]];
  let i = 1;
  while (points[i][0] < v) i++;
  const a = points[i - 1];
  const b = points[i];
  return interpolate(space, [a[1], a[2], a[3]], [b[1], b[2], b[3]], (v - a[0]) / (b[0] - a[0]), hsvWrap);
}
