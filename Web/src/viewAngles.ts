// View angles of a multi-view store for the view list: phi (azimuth) and theta (elevation) in
// degrees, from the Cinema index's phi / theta columns when data.csv has them, else from the
// cameras in the entries' meta.json: phi is the angle of a view's direction (focal point to
// camera) about the first view's up axis, counted from the first view's direction (right-handed,
// as VTK's Azimuth turns the camera, so raf_generate.py --views N gives phi = 360 v / N), and
// theta its elevation above the plane perpendicular to that up axis.

import type { CsvRow, EntryMeta, IndexEntry } from "./store";

export interface Angles { phi: number; theta: number }

type V3 = [number, number, number];
const sub = (a: V3, b: V3): V3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: V3, b: V3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: V3, b: V3): V3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a: V3): V3 => {
  const l = Math.hypot(...a);
  return l > 0 ? [a[0] / l, a[1] / l, a[2] / l] : a;
};
const deg = (r: number) => (r * 180) / Math.PI;

function vec(v: unknown): V3 | null {
  return Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === "number" && Number.isFinite(x)) ? (v as V3) : null;
}

/** Angles of each camera (meta.json "camera") relative to the first; null where one is missing. */
export function anglesOfCameras(cams: unknown[]): (Angles | null)[] {
  const parse = (c: unknown) => {
    const o = (c || {}) as Record<string, unknown>;
    const p = vec(o.position);
    const f = vec(o.focal_point);
    const u = vec(o.view_up);
    return p && f && u && Math.hypot(...sub(p, f)) > 0 ? { d: norm(sub(p, f)), up: norm(u) } : null;
  };
  const all = cams.map(parse);
  const first = all[0];
  if (!first) return all.map(() => null);
  // the up axis, made perpendicular to the first direction
  const up = norm(sub(first.up, first.d.map((x) => x * dot(first.up, first.d)) as V3));
  const flat = (d: V3) => norm(sub(d, up.map((x) => x * dot(d, up)) as V3));
  const d0 = flat(first.d);
  return all.map((c) => {
    if (!c) return null;
    const theta = deg(Math.asin(Math.max(-1, Math.min(1, dot(c.d, up)))));
    const p = flat(c.d);
    let phi = deg(Math.atan2(dot(cross(d0, p), up), dot(d0, p)));
    if (phi < -1e-9) phi += 360;
    return { phi: Math.abs(phi) < 1e-9 ? 0 : phi, theta };
  });
}

/** phi / theta of the entries from data.csv (null when it has no such columns). */
export function anglesOfCsv(csv: CsvRow[] | null, list: IndexEntry[]): (Angles | null)[] | null {
  if (!csv || !csv.some((r) => r.phi !== undefined && r.theta !== undefined)) return null;
  return list.map((e) => {
    const r = csv.find((x) => x.time_step === e.time_step && x.view === e.view);
    return r && r.phi !== undefined && r.theta !== undefined && Number.isFinite(r.phi) && Number.isFinite(r.theta)
      ? { phi: r.phi, theta: r.theta } : null;
  });
}

const fmt = (v: number) => `${Number(v.toFixed(1))}°`;

export function viewLabel(e: IndexEntry, a: Angles | null): string {
  return a ? `view ${e.view} (φ ${fmt(a.phi)}, θ ${fmt(a.theta)})` : `view ${e.view}`;
}

/** The angles of ``list`` (the views of one time step): from data.csv, else from the metas. */
export async function viewAngles(csv: CsvRow[] | null, list: IndexEntry[],
  meta: (e: IndexEntry) => Promise<EntryMeta>): Promise<(Angles | null)[]> {
  const fromCsv = anglesOfCsv(csv, list);
  if (fromCsv) return fromCsv;
  const metas = await Promise.all(list.map((e) => meta(e).catch(() => null)));
  return anglesOfCameras(metas.map((m) => (m ? m.raw.camera : null)));
}
