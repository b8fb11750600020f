// Reading a RAF store over HTTP (docs/format.md): raf.json, data.csv, each entry's meta.json,
// and the payloads (every encoding of docs/format.md, depth layers included), with the checks the format asks of a reader. Every
// error names the file and the entry, like the Python reader.

import { ENCODINGS, MAX_BINS, MIN_BINS } from "./options";
import { Cancelled, WorkerPool } from "./pool";
import type { ModelRequest, Planes, WorkerReply } from "./protocol";

export class StoreError extends Error {}

export interface IndexEntry {
  time_step: number;
  time: number;
  view: number;
  path: string;
}

export interface CsvRow {
  time: string;
  time_step: number;
  view: number;
  FILE: string;
  FILE_meta: string;
  phi?: number; // Cinema view angles, when data.csv has them
  theta?: number;
}

export interface StoreIndex {
  base: string; // absolute URL, ending with "/"
  entries: IndexEntry[];
  csv: CsvRow[] | null;
  notes: string[];
}

export interface ModelSet { bits: number; files: string[]; offset: number[]; scale: number[] }

export interface PlaneRecord {
  encoding: "float32" | "png16" | "png8" | "png16-log" | "png-light" | "png-depth" | "gmm" | "gmm-fixed" | "kde";
  shape: number[];
  /** gmm / gmm-fixed (weight, mean[, sigma] sets) and kde (the estimate set) */
  model?: { components?: number; count?: string; sets: ModelSet[]; sigma?: number; bandwidth?: number };
  file?: string;
  files?: string[];
  bits?: number;
  offset?: number[];
  scale?: number[];
  posinf?: boolean;
  /** png-light: the curve and step, and (for F) the transmittance plane its codes are relative to */
  light?: { step: number; power: number; knee: number; transmittance?: string };
  /** png-depth: the step (every bin's plane decoded together, into F or T) */
  depth?: { step: number };
  /** an optical-depth moment stored in its form (docs/format.md): "mean" for moment 1, "sd"
   * for moment 2, both multiplied back by the decoded optical depth */
  form?: "mean" | "sd";
}

export interface EntryMeta {
  entry: IndexEntry;
  where: string; // "PATH/meta.json (entry time step T, view V)"
  raw: Record<string, unknown>;
  width: number;
  height: number;
  bins: number;
  range: [number, number];
  channels: string[];
  encoding: string;
  arrays: Record<string, PlaneRecord>;
  opacity: [number, number][] | null;
  groundTruthPng: string | null;
  layers: DepthLayers | null;
  /** the entry (and each depth layer) carries optical_depth_moment1 and optical_depth_moment2 */
  moments: boolean;
}

/** The depth layers of an entry: L interval RAFs, front first, in the entry's encoding. */
export interface DepthLayers {
  count: number;
  boundaries: number[];
  arrays: Record<string, PlaneRecord>[];
}

export interface LoadedEntry {
  meta: EntryMeta;
  F: Planes;
  T: Planes;
  D: Planes | null;
  Tau: Planes | null;
  histogram: Float64Array; // mean F(k) over the image
  warnings: string[];
  bytes: number;
}

const FLOAT32_MAX = 3.4028235e38;
const KNOWN: readonly string[] = ENCODINGS; // the project's options table
const MODELS = ["gmm", "gmm-fixed", "kde"];
/** The optional channels that are arrays the methods read (docs/format.md, meta.json). */
export const DEPTH_CHANNELS = ["depth_moment", "optical_depth"];
/** The two arrays of the optical-depth moments channel, stored like depth_moment. */
export const MOMENT_ARRAYS = ["optical_depth_moment1", "optical_depth_moment2"];
/** Names that a meta.json ``channels`` list may give the moments channel by. */
const MOMENT_NAMES = ["optical_depth_moments", "moments", ...MOMENT_ARRAYS];
/** The form each moment is stored in by the quantising encodings (raf.encodings.MOMENT_FORMS). */
const MOMENT_FORMS: Record<string, "mean" | "sd"> = { optical_depth_moment1: "mean", optical_depth_moment2: "sd" };
/** Arrays that may hold +inf (an opaque sample): optical depth and its moments. */
const mayBeInfinite = (name: string) => name === "optical_depth" || MOMENT_ARRAYS.includes(name);

function isInt(v: unknown): v is number {
  return typeof v === "number" && Number.isInteger(v);
}

function isNum(v: unknown): v is number {
  return typeof v === "number" && Number.isFinite(v);
}

async function fetchText(url: string, name: string): Promise<string> {
  let res: Response;
  try {
    res = await fetch(url, { cache: "no-cache" });
  } catch (e) {
    throw new StoreError(`${name}: could not be fetched (${(e as Error).message})`);
  }
  if (res.status === 404) throw new StoreError(`${name}: missing file (HTTP 404)`);
  if (!res.ok) throw new StoreError(`${name}: could not be fetched (HTTP ${res.status})`);
  return res.text();
}

async function fetchJson(url: string, name: string): Promise<unknown> {
  const text = await fetchText(url, name);
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new StoreError(`${name}: not valid JSON (${(e as Error).message})`);
  }
}

export function storeBase(url: string): string {
  let u = new URL(url, location.href).href;
  u = u.replace(/[?#].*$/, "");
  if (u.endsWith("raf.json")) u = u.slice(0, -"raf.json".length);
  if (!u.endsWith("/")) u += "/";
  return u;
}

function safeRelative(name: unknown, where: string, what: string): string {
  if (typeof name !== "string" || !name) throw new StoreError(`${where}: ${what} must be a file name, got ${JSON.stringify(name)}`);
  if (name.startsWith("/") || /^[a-z]+:/i.test(name) || name.split("/").includes("..")) {
    throw new StoreError(`${where}: ${what} ${JSON.stringify(name)} is not a relative name inside the store`);
  }
  return name;
}

function parseCsv(text: string): CsvRow[] {
  const lines = text.split("\n").filter((l) => l.length);
  if (!lines.length) throw new Error("empty");
  const head = lines[0].split(",");
  const col = (n: string) => {
    const i = head.indexOf(n);
    if (i < 0) throw new Error(`no column ${n}`);
    return i;
  };
  const ci = { time: col("time"), ts: col("time_step"), view: col("view"), file: col("FILE"), meta: col("FILE_meta") };
  const phi = head.indexOf("phi");
  const theta = head.indexOf("theta");
  return lines.slice(1).map((l) => {
    const f = l.split(",");
    const row: CsvRow = { time: f[ci.time], time_step: Number(f[ci.ts]), view: Number(f[ci.view]), FILE: f[ci.file] || "", FILE_meta: f[ci.meta] || "" };
    if (phi >= 0 && theta >= 0 && f[phi] !== undefined && f[phi] !== "" && f[theta] !== "") {
      row.phi = Number(f[phi]);
      row.theta = Number(f[theta]);
    }
    return row;
  });
}

export async function openStore(url: string): Promise<StoreIndex> {
  const base = storeBase(url);
  const name = `${base}raf.json`;
  const doc = (await fetchJson(name, name)) as Record<string, unknown>;
  if (!doc || typeof doc !== "object" || doc.format !== "raf-store") {
    throw new StoreError(`${name}: not a RAF store index ("format" is not "raf-store")`);
  }
  if (doc.format_version !== 1) {
    throw new StoreError(`${name}: format_version ${JSON.stringify(doc.format_version)} is not one this viewer knows (1)`);
  }
  if (!Array.isArray(doc.entries)) throw new StoreError(`${name}: "entries" must be a list`);
  const entries: IndexEntry[] = doc.entries.map((e: Record<string, unknown>, i: number) => {
    if (!e || !isInt(e.time_step) || !isInt(e.view) || !isNum(e.time) || e.time_step < 0 || e.view < 0) {
      throw new StoreError(`${name}: entry ${i} needs integer time_step and view >= 0 and a number time`);
    }
    return { time_step: e.time_step, view: e.view, time: e.time, path: safeRelative(e.path, name, `entry ${i} path`) };
  });
  if (!entries.length) throw new StoreError(`${name}: the store has no entries yet`);
  const notes: string[] = [];
  let csv: CsvRow[] | null = null;
  try {
    csv = parseCsv(await fetchText(`${base}data.csv`, "data.csv"));
  } catch (e) {
    notes.push(`data.csv (the Cinema index) could not be read: ${(e as Error).message}; raf.json is used alone`);
  }
  return { base, entries, csv, notes };
}

function checkPlaneSet(r: Record<string, unknown>, n: number, bits: number, where: string, name: string, mayInf: boolean) {
  if (r.bits !== bits) throw new StoreError(`${where}: ${name}: "bits" must be ${bits}, got ${JSON.stringify(r.bits)}`);
  for (const key of ["files", "offset", "scale"]) {
    const v = r[key];
    if (!Array.isArray(v) || v.length !== n) throw new StoreError(`${where}: ${name}: "${key}" must be a list of ${n} (one per plane)`);
  }
  (r.files as unknown[]).forEach((f, i) => safeRelative(f, where, `${name} file ${i}`));
  (r.offset as unknown[]).forEach((o, i) => {
    const s = (r.scale as unknown[])[i];
    if (!isNum(o) || !isNum(s)) throw new StoreError(`${where}: ${name}: offset and scale must be finite numbers (plane ${i})`);
    if (s < 0) throw new StoreError(`${where}: ${name}: scale < 0 (plane ${i})`);
    if (Math.abs(o) > FLOAT32_MAX || Math.abs(o + s) > FLOAT32_MAX) throw new StoreError(`${where}: ${name}: offset/scale beyond float32 (plane ${i})`);
  });
  if (r.posinf !== undefined && typeof r.posinf !== "boolean") throw new StoreError(`${where}: ${name}: "posinf" must be true or false`);
  if (r.posinf && !mayInf) throw new StoreError(`${where}: ${name}: only optical_depth and its moments may be "posinf"`);
}

export async function fetchMeta(store: StoreIndex, entry: IndexEntry): Promise<EntryMeta> {
  const where = `${entry.path}/meta.json (entry time step ${entry.time_step}, view ${entry.view})`;
  const raw = (await fetchJson(`${store.base}${entry.path}/meta.json`, where)) as Record<string, unknown>;
  const bad = (msg: string) => new StoreError(`${where}: ${msg}`);
  if (!raw || typeof raw !== "object" || raw.format !== "raf-entry") throw bad('"format" is not "raf-entry"');
  if (raw.format_version !== 1 && raw.format_version !== 2) throw bad(`format_version ${JSON.stringify(raw.format_version)} is not one this viewer knows (1, 2)`);
  const encoding = (raw.encoding as string) || "float32";
  if (!KNOWN.includes(encoding)) throw bad(`unknown encoding ${JSON.stringify(encoding)}`);
  const size = raw.size as unknown[];
  if (!Array.isArray(size) || size.length !== 2 || !isInt(size[0]) || !isInt(size[1]) || size[0] < 1 || size[1] < 1) throw bad('"size" must be [W, H]');
  const [width, height] = size as number[];
  const bins = raw.bins;
  if (!isInt(bins) || bins < MIN_BINS || bins > MAX_BINS) throw bad(`"bins" must be an integer in ${MIN_BINS}..${MAX_BINS}`);
  const range = raw.range as number[];
  if (!Array.isArray(range) || range.length !== 2 || !isNum(range[0]) || !isNum(range[1]) || !(range[0] < range[1])) throw bad('"range" must be [s0, s1] with s0 < s1');
  const listed = Array.isArray(raw.channels) ? (raw.channels as string[]) : [];
  const arraysRaw = raw.arrays as Record<string, Record<string, unknown>>;
  if (!arraysRaw || typeof arraysRaw !== "object") throw bad('"arrays" is missing');
  // channels this viewer does not know are left alone, as unknown keys are
  const channels = DEPTH_CHANNELS.filter((c) => listed.includes(c));
  const moments = listed.some((c) => MOMENT_NAMES.includes(c)) || MOMENT_ARRAYS.some((n) => n in arraysRaw);
  const names = ["attenuation", "transmittance", ...channels, ...(moments ? MOMENT_ARRAYS : [])];
  const version = raw.format_version as number;
  const arrays = parseRecords(arraysRaw, names, "", width, height, bins, version, where);
  const layers = parseLayers(raw.depth_layers, names, width, height, bins, version, where);
  const opacity = Array.isArray(raw.opacity) ? (raw.opacity as [number, number][]) : null;
  const gt = raw.ground_truth as Record<string, unknown> | undefined;
  const groundTruthPng = gt && typeof gt.png === "string" ? safeRelative(gt.png, where, "ground_truth png") : null;
  return {
    entry, where, raw, width, height, bins, range: [range[0], range[1]], channels,
    encoding, arrays, opacity, groundTruthPng, layers, moments,
  };
}

function checkLogRecord(r: Record<string, unknown>, n: number, where: string, name: string, mayInf: boolean) {
  if (r.transform !== "log") throw new StoreError(`${where}: ${name}: encoding png16-log needs "transform": "log"`);
  if (r.bits !== 16) throw new StoreError(`${where}: ${name}: "bits" must be 16, got ${JSON.stringify(r.bits)}`);
  for (const key of ["files", "offset", "scale"]) {
    const v = r[key];
    if (!Array.isArray(v) || v.length !== n) throw new StoreError(`${where}: ${name}: "${key}" must be a list of ${n} (one per plane)`);
  }
  (r.files as unknown[]).forEach((f, i) => safeRelative(f, where, `${name} file ${i}`));
  (r.offset as unknown[]).forEach((o, i) => {
    const s = (r.scale as unknown[])[i];
    if (!isNum(o) || !isNum(s)) throw new StoreError(`${where}: ${name}: offset and scale must be finite numbers (plane ${i})`);
    if (s < 0 || o > Math.log(FLOAT32_MAX)) throw new StoreError(`${where}: ${name}: plane ${i}: scale must be >= 0 and offset at most ln(float32 max)`);
  });
  if (r.posinf !== undefined && typeof r.posinf !== "boolean") throw new StoreError(`${where}: ${name}: "posinf" must be true or false`);
  if (r.posinf && !mayInf) throw new StoreError(`${where}: ${name}: only optical_depth and its moments may be "posinf"`);
}

/** A linear plane set inside a model record (gmm weight / mean / sigma, kde estimates). */
function modelSet(r: unknown, n: number | null, where: string, name: string): ModelSet {
  if (!r || typeof r !== "object") throw new StoreError(`${where}: ${name} must be an object with bits, files, offset and scale`);
  const o = r as Record<string, unknown>;
  if (n === null) {
    if (!Array.isArray(o.files) || !o.files.length) throw new StoreError(`${where}: ${name}: "files" must be a non-empty list`);
    n = o.files.length;
  }
  const bits = o.bits === 8 ? 8 : 16;
  checkPlaneSet(o, n, bits, where, name, false);
  return { bits, files: o.files as string[], offset: o.offset as number[], scale: o.scale as number[] };
}

/** The validated records of arrays ``names`` (files relative to the entry, under ``dir``). */
function parseRecords(arraysRaw: Record<string, Record<string, unknown>>, names: string[], dir: string,
  width: number, height: number, bins: number, version: number, where: string): Record<string, PlaneRecord> {
  const bad = (msg: string) => new StoreError(`${where}: ${msg}`);
  const arrays: Record<string, PlaneRecord> = {};
  for (const name of names) {
    const label = dir ? `${dir}${name}` : name;
    const r = arraysRaw[name];
    if (!r || typeof r !== "object") throw bad(`"arrays" has no record for ${label}`);
    const enc = (r.encoding as string) || (version === 1 ? "float32" : "");
    if (!KNOWN.includes(enc)) throw bad(`${label}: unknown encoding ${JSON.stringify(r.encoding)}`);
    const planar = name !== "transmittance";
    const want = planar ? [height, width, bins] : [height, width];
    const shape = r.shape as number[];
    if (!Array.isArray(shape) || shape.length !== want.length || shape.some((v, i) => v !== want[i])) {
      throw bad(`${label}: shape ${JSON.stringify(shape)}, expected [${want.join(", ")}]`);
    }
    if (MODELS.includes(enc) && name !== "attenuation") throw bad(`${label}: encoding ${enc} is for the attenuation only`);
    if (enc === "float32") {
      if (r.dtype !== undefined && r.dtype !== "<f4") throw bad(`${label}: dtype ${JSON.stringify(r.dtype)} is not "<f4"`);
      arrays[name] = { encoding: "float32", shape, file: safeRelative(r.file, where, `${label} file`) };
    } else if (enc === "png16-log") {
      checkLogRecord(r, planar ? bins : 1, where, label, mayBeInfinite(name));
      arrays[name] = {
        encoding: "png16-log", shape, bits: 16, files: r.files as string[],
        offset: r.offset as number[], scale: r.scale as number[], posinf: !!r.posinf,
      };
    } else if (enc === "png-light") {
      if (name !== "attenuation" && name !== "transmittance") throw bad(`${label}: encoding png-light is for the attenuation and the transmittance only`);
      const n = planar ? bins : 1;
      if (!Array.isArray(r.files) || r.files.length !== n) throw bad(`${label}: "files" must be a list of ${n} (one per plane)`);
      (r.files as unknown[]).forEach((f, i) => safeRelative(f, where, `${label} file ${i}`));
      const num = (key: string, lo: number, hi: number) => {
        const v = r[key];
        if (!isNum(v) || !(v >= lo && v <= hi)) throw bad(`${label}: "${key}" must be a number in [${lo}, ${hi}]`);
        return v;
      };
      const light = { step: num("step", 5e-5, 1), power: num("power", 0.01, 1), knee: num("knee", 1e-9, 1),
        transmittance: planar ? safeRelative(r.transmittance, where, `${label} transmittance`) : undefined };
      arrays[name] = { encoding: "png-light", shape, files: r.files as string[], light };
    } else if (enc === "png-depth") {
      if (name !== "attenuation" && name !== "transmittance") throw bad(`${label}: encoding png-depth is for the attenuation and the transmittance only`);
      if (!Array.isArray(r.files) || r.files.length !== bins) throw bad(`${label}: "files" must be a list of ${bins} (one per bin)`);
      (r.files as unknown[]).forEach((f, i) => safeRelative(f, where, `${label} file ${i}`));
      const st = r.step;
      if (!isNum(st) || !(st >= 1e-4 && st <= 0.1)) throw bad(`${label}: "step" must be a number in [0.0001, 0.1]`);
      arrays[name] = { encoding: "png-depth", shape, files: r.files as string[], depth: { step: st } };
    } else if (enc === "kde") {
      const h = r.bandwidth;
      if (!isNum(h) || !(h > 0)) throw bad(`${label}: "bandwidth" must be a number > 0`);
      const est = modelSet(r.estimates, null, where, `${label}.estimates`);
      if (est.files.length > bins) throw bad(`${label}.estimates: ${est.files.length} estimates for ${bins} bins; at most one per bin`);
      arrays[name] = { encoding: "kde", shape, model: { bandwidth: h, sets: [est] } };
    } else if (enc === "gmm" || enc === "gmm-fixed") {
      const k = r.components;
      if (!isInt(k) || k < 1 || k > 32) throw bad(`${label}: "components" must be an integer in 1..32`);
      const count = safeRelative(r.count, where, `${label} count`);
      const sets = [modelSet(r.weight, k, where, `${label}.weight`), modelSet(r.mean, k, where, `${label}.mean`)];
      if (Math.min(...sets[0].offset) < 0) throw bad(`${label}.weight: offsets must be >= 0 (weights are light)`);
      let sigma: number | undefined;
      if (enc === "gmm") {
        sets.push(modelSet(r.sigma, k, where, `${label}.sigma`));
        if (Math.min(...sets[2].offset) <= 0) throw bad(`${label}.sigma: offsets must be > 0`);
      } else {
        if (!isNum(r.sigma) || !(r.sigma > 0)) throw bad(`${label}.sigma must be a number > 0 in gmm-fixed`);
        sigma = r.sigma;
      }
      arrays[name] = { encoding: enc, shape, model: { components: k, count, sets, sigma } };
    } else {
      const bits = enc === "png16" ? 16 : 8;
      checkPlaneSet(r, planar ? bins : 1, bits, where, label, mayBeInfinite(name));
      arrays[name] = {
        encoding: enc as "png16" | "png8", shape, bits, files: r.files as string[],
        offset: r.offset as number[], scale: r.scale as number[], posinf: !!r.posinf,
      };
    }
    if (r.form !== undefined) {
      if (!(name in MOMENT_FORMS)) throw bad(`${label}: only the optical-depth moments have a "form"`);
      if (enc === "float32") throw bad(`${label}: "form": float32 stores the moments themselves, not a form`);
      arrays[name].form = r.form as "mean" | "sd";
    }
  }
  // the moments come in their forms together or not at all, and the forms need Tau
  const forms = MOMENT_ARRAYS.filter((n) => n in arrays).map((n) => arrays[n].form);
  if (forms.some((f) => f !== undefined)) {
    MOMENT_ARRAYS.forEach((n, i) => {
      if (forms[i] !== MOMENT_FORMS[n]) throw bad(`${dir}${n}: "form" must be ${JSON.stringify(MOMENT_FORMS[n])} (with the other moment in its form), got ${JSON.stringify(forms[i])}`);
    });
    if (!arrays.optical_depth) throw bad(`${dir}the moments' forms need the optical_depth array`);
  }
  return arrays;
}

/** The depth layers of an entry (docs/format.md, "Depth layers"); null without them. */
function parseLayers(raw: unknown, names: string[], width: number, height: number, bins: number,
  version: number, where: string): DepthLayers | null {
  if (raw === undefined || raw === null) return null;
  const bad = (msg: string) => new StoreError(`${where}: depth_layers: ${msg}`);
  if (typeof raw !== "object") throw bad("must be an object");
  const d = raw as Record<string, unknown>;
  const count = d.count;
  if (!isInt(count) || count < 1 || count > 64) throw bad('"count" must be an integer in 1..64');
  const b = d.boundaries;
  if (!Array.isArray(b) || b.length !== count + 1 || !b.every(isNum)) throw bad(`"boundaries" must be ${count + 1} finite numbers`);
  if (b.some((v, i) => i > 0 && v < b[i - 1])) throw bad('"boundaries" must not decrease');
  if (!Array.isArray(d.arrays) || d.arrays.length !== count) throw bad(`"arrays" must be a list of ${count} objects (one per layer)`);
  const arrays = (d.arrays as unknown[]).map((a, l) => {
    if (!a || typeof a !== "object") throw bad(`layer ${l} must be an object of array records`);
    return parseRecords(a as Record<string, Record<string, unknown>>, names, `layer ${l} `, width, height, bins, version, where);
  });
  return { count, boundaries: b as number[], arrays };
}

/** Bytes per value in memory: the shader decodes png16 / png8 codes itself, the worker decodes
 * the other encodings to float32. */
function sampleBytes(r: PlaneRecord): number {
  return r.encoding === "png16" ? 2 : r.encoding === "png8" ? 1 : 4;
}

/** Memory the viewer needs for an entry (a CPU copy and a GPU copy of every plane, the depth
 * order planes), with or without the optional channels. */
export function estimateBytes(m: EntryMeta, channels: boolean): number {
  const px = m.width * m.height;
  let b = 2 * px * (m.bins * sampleBytes(m.arrays.attenuation) + sampleBytes(m.arrays.transmittance));
  if (channels) {
    for (const c of m.channels) b += 2 * px * m.bins * sampleBytes(m.arrays[c]);
    if (m.channels.includes("depth_moment")) b += 2 * px * m.bins;
    // the depth layers: a CPU copy each (the method layered runs on the CPU), and F', T'
    if (m.layers && m.layers.count > 1) {
      for (const rec of m.layers.arrays) {
        for (const [name, r] of Object.entries(rec)) b += px * (name === "transmittance" ? 1 : m.bins) * sampleBytes(r);
      }
      b += 2 * 4 * px * (m.bins + 1);
    }
  }
  return b;
}

export function describeBytes(b: number): string {
  if (b >= 1 << 30) return `${(b / (1 << 30)).toFixed(1)} GB`;
  return `${Math.max(1, Math.round(b / (1 << 20)))} MB`;
}

async function loadArray(pool: WorkerPool, gen: number, store: StoreIndex, m: EntryMeta, name: string,
  tick: () => void, records: Record<string, PlaneRecord> = m.arrays): Promise<Planes> {
  const p = await loadPlanes(pool, gen, store, m, name, tick, records);
  if (records[name].form) p.form = records[name].form; // a moment's form, decoded with Tau
  return p;
}

async function loadPlanes(pool: WorkerPool, gen: number, store: StoreIndex, m: EntryMeta, name: string,
  tick: () => void, records: Record<string, PlaneRecord>): Promise<Planes> {
  const r = records[name];
  const dir = `${store.base}${m.entry.path}/`;
  const fail = (file: string, e: unknown): never => {
    if (e instanceof Cancelled) throw e;
    throw new StoreError(`${m.entry.path}/${file} (entry time step ${m.entry.time_step}, view ${m.entry.view}): ${(e as Error).message}`);
  };
  if (r.encoding === "float32") {
    let reply: WorkerReply;
    try {
      reply = await pool.run({ type: "f32", url: dir + r.file, shape: r.shape, allowPosinf: mayBeInfinite(name) }, gen);
    } catch (e) {
      return fail(r.file!, e);
    }
    tick();
    const f = reply as Extract<WorkerReply, { type: "f32"; ok: true }>;
    return { kind: "f32", planes: f.planes, offset: f.planes.map(() => 0), scale: f.planes.map(() => 1), qf: 1, posinf: false, sums: f.sums };
  }
  if (r.encoding !== "png16" && r.encoding !== "png8") {
    // decoded to float32 in a worker: png16-log one job per plane, a model record in one job
    const base = { type: "model" as const, encoding: r.encoding, width: m.width, height: m.height, bins: m.bins };
    const jobs: { req: Omit<ModelRequest, "id">; file: string }[] = [];
    if (r.encoding === "png16-log") {
      r.files!.forEach((file, k) => jobs.push({
        file, req: { ...base, files: [{ url: dir + file, bits: 16, offset: r.offset![k], scale: r.scale![k], posinf: !!r.posinf }] },
      }));
    } else if (r.encoding === "png-light") {
      // one job per plane; an F plane's codes are relative to T's, which the job decodes too
      const l = r.light!;
      const code = (f: string) => ({ url: dir + f, bits: 8, offset: 0, scale: 1, posinf: false });
      r.files!.forEach((file) => jobs.push({
        file, req: { ...base, files: l.transmittance ? [code(file), code(l.transmittance)] : [code(file)], light: l },
      }));
    } else if (r.encoding === "png-depth") {
      // one job: every bin's plane, decoded front to back into F's planes or T
      const code = (f: string) => ({ url: dir + f, bits: 8, offset: 0, scale: 1, posinf: false });
      jobs.push({
        file: r.files![0].replace(/[^/]*$/, ""), // the worker's message names the plane
        req: { ...base, files: r.files!.map(code), depth: { step: r.depth!.step, transmittance: name === "transmittance" } },
      });
    } else {
      const md = r.model!;
      const files = md.sets.flatMap((s) => s.files.map((f, j) => ({ url: dir + f, bits: s.bits, offset: s.offset[j], scale: s.scale[j], posinf: false })));
      jobs.push({
        file: md.count || md.sets[0].files[0],
        req: { ...base, files, count: md.count ? dir + md.count : undefined, components: md.components, sigma: md.sigma, bandwidth: md.bandwidth },
      });
    }
    const parts = await Promise.all(jobs.map(async (j) => {
      try {
        const rep = (await pool.run(j.req, gen)) as Extract<WorkerReply, { type: "model"; ok: true }>;
        tick();
        return rep;
      } catch (e) {
        return fail(j.file, e);
      }
    }));
    const planes = parts.flatMap((p) => p.planes);
    return {
      kind: "f32", planes, offset: planes.map(() => 0), scale: planes.map(() => 1), qf: 1, posinf: false,
      sums: parts.flatMap((p) => p.sums),
    };
  }
  const bits = r.bits!;
  const qf = (1 << bits) - (r.posinf ? 2 : 1);
  const px = m.width * m.height;
  const results = await Promise.all(r.files!.map(async (file, k) => {
    try {
      const rep = (await pool.run({ type: "png", url: dir + file, width: m.width, height: m.height, bits, posinf: !!r.posinf }, gen)) as
        Extract<WorkerReply, { type: "png"; ok: true }>;
      tick();
      return { codes: rep.codes, sum: (px - rep.inf) * r.offset![k] + (rep.sum * r.scale![k]) / qf };
    } catch (e) {
      return fail(file, e);
    }
  }));
  return {
    kind: bits === 16 ? "u16" : "u8", planes: results.map((x) => x.codes), offset: r.offset!, scale: r.scale!,
    qf, posinf: !!r.posinf, sums: results.map((x) => x.sum),
  };
}

/** Jobs (and progress ticks) of an array's loading. */
function fileCount(r: PlaneRecord): number {
  if (r.encoding === "float32" || r.model || r.encoding === "png-depth") return 1;
  return r.files!.length;
}

/** One depth layer's arrays (an interval RAF; M1, M2 its optical-depth moments). */
export interface LayerPlanes { F: Planes; T: Planes; D: Planes | null; Tau: Planes | null; M1: Planes | null; M2: Planes | null }

export interface Channels {
  D: Planes | null;
  Tau: Planes | null;
  layers: LayerPlanes[] | null; // with more than one depth layer

  warnings: string[];
  bytes: number;
}

export interface EntryLoad {
  /** F and T: enough for the first image; rejects if either fails. */
  base: Promise<LoadedEntry>;
  /** the optional channels; one that fails is left out with a warning. */
  channels: Promise<Channels>;
}

const planeBytes = (p: Planes | null) => (p ? p.planes.reduce((b, q) => b + q.byteLength, 0) : 0);

/** Start loading an entry's payloads: F and T first, then the channels (all queued at once, in
 * that order, on the worker pool). */
export function loadEntry(pool: WorkerPool, gen: number, store: StoreIndex, m: EntryMeta,
  opts: { channels: boolean; onProgress?: (done: number, total: number) => void }): EntryLoad {
  const chNames = opts.channels ? m.channels : [];
  const names = ["attenuation", "transmittance", ...chNames];
  const layerRecords = opts.channels && m.layers && m.layers.count > 1 ? m.layers.arrays : [];
  // the layers' moments are what method layered needs; the entry's own are not read
  const layerNames = ["attenuation", "transmittance", ...m.channels, ...(m.moments ? MOMENT_ARRAYS : [])];
  const total = names.reduce((a, n) => a + fileCount(m.arrays[n]), 0) +
    layerRecords.reduce((a, rec) => a + layerNames.reduce((b, n) => b + fileCount(rec[n]), 0), 0);
  let done = 0;
  const tick = () => opts.onProgress?.(++done, total);
  const jobs = names.map((n) => loadArray(pool, gen, store, m, n, tick));
  const layerJobs = layerRecords.map((rec) => layerNames.map((n) => loadArray(pool, gen, store, m, n, tick, rec)));
  [...jobs, ...layerJobs.flat()].forEach((j) => j.catch(() => undefined)); // every rejection is handled below
  const base = (async () => {
    const [F, T] = await Promise.all([jobs[0], jobs[1]]);
    const px = m.width * m.height;
    const histogram = new Float64Array(m.bins);
    F.sums.forEach((v, k) => (histogram[k] = v / px));
    return { meta: m, F, T, D: null, Tau: null, histogram, warnings: [], bytes: planeBytes(F) + planeBytes(T) };
  })();
  const channels = (async () => {
    const settled = await Promise.allSettled(jobs.slice(2));
    const warnings: string[] = [];
    const out: Record<string, Planes | null> = {};
    chNames.forEach((n, i) => {
      const r = settled[i];
      if (r.status === "fulfilled") {
        out[n] = r.value;
        return;
      }
      if (r.reason instanceof Cancelled) throw r.reason;
      warnings.push(`${(r.reason as Error).message} — the ${n} channel is left out`);
      out[n] = null;
    });
    const D = out.depth_moment || null;
    const Tau = out.optical_depth || null;
    let layers: LayerPlanes[] | null = null;
    let bytes = planeBytes(D) + planeBytes(Tau);
    if (layerJobs.length) {
      try {
        layers = [];
        for (const lj of layerJobs) {
          const got = await Promise.all(lj);
          const l: Record<string, Planes> = {};
          layerNames.forEach((n, i) => (l[n] = got[i]));
          layers.push({
            F: l.attenuation, T: l.transmittance, D: l.depth_moment || null, Tau: l.optical_depth || null,
            M1: l.optical_depth_moment1 || null, M2: l.optical_depth_moment2 || null,
          });
          bytes += got.reduce((a, p) => a + planeBytes(p), 0);
        }
      } catch (e) {
        if (e instanceof Cancelled) throw e;
        warnings.push(`${(e as Error).message} — the depth layers are left out (method layered is off)`);
        layers = null;
      }
    }
    return { D, Tau, layers, warnings, bytes };
  })();
  return { base, channels };
}
