// Messages between the page and its decoding workers.

/** One array's planes: integer codes with value = offset + q * scale / qf, or float32 values. */
export interface Planes {
  kind: "u8" | "u16" | "f32";
  planes: (Uint8Array | Uint16Array | Float32Array)[];
  offset: number[];
  scale: number[];
  qf: number; // 2^bits - 1 (or - 2 with posinf); 1 for float32
  posinf: boolean;
  sums: number[]; // sum of the decoded finite values of each plane (for the histogram)
  /** the optical-depth moments stored in their form: the planes hold the mean (M1's) or the
   * standard deviation (M2's) of each bin's optical depth, not the moment (spread.ts) */
  form?: "mean" | "sd";
}

export type WorkerRequest =
  | { type: "png"; id: number; url: string; width: number; height: number; bits: number; posinf: boolean }
  | { type: "f32"; id: number; url: string; shape: number[]; allowPosinf: boolean }
  | { type: "order"; id: number; F: Planes; D: Planes; pixels: number }
  | ModelRequest
  | LayeredRequest;

/** One quantised PNG plane of a model or log record. */
export interface CodeFile { url: string; bits: number; offset: number; scale: number; posinf: boolean }

/** Planes that the worker decodes to float32 (``decoders.ts``): one png16-log plane, or all of
 * a gmm / gmm-fixed / kde record of F. */
export interface ModelRequest {
  type: "model";
  id: number;
  encoding: "png16-log" | "png-light" | "png-depth" | "gmm" | "gmm-fixed" | "kde";
  width: number;
  height: number;
  bins: number;
  files: CodeFile[]; // log: the plane; gmm: K weights, K means (, K sigmas); kde: M estimates
  count?: string; // gmm: the count image
  components?: number;
  sigma?: number; // gmm-fixed
  bandwidth?: number; // kde
  light?: { step: number; power: number; knee: number }; // png-light: files = [plane] or [F plane, T plane]
  depth?: { step: number; transmittance: boolean }; // png-depth: files = every bin's plane; F's planes or T
}

/** Method ``layered``: every depth layer modulated with ``inner``, the results composed
 * (M1, M2: the layer's optical-depth moments, which the spread model needs). */
export interface LayeredRequest {
  type: "layered";
  id: number;
  layers: { F: Planes; T: Planes; D: Planes | null; Tau: Planes | null; M1: Planes | null; M2: Planes | null }[];
  factors: number[];
  inner: "layers" | "depth" | "consistent" | "spread";
  pixels: number;
}

export type WorkerReply =
  | { type: "png"; id: number; ok: true; codes: Uint8Array | Uint16Array; sum: number; inf: number }
  | { type: "f32"; id: number; ok: true; planes: Float32Array[]; sums: number[] }
  | { type: "order"; id: number; ok: true; order: Uint8Array[]; F: Planes; D: Planes }
  | { type: "model"; id: number; ok: true; planes: Float32Array[]; sums: number[] }
  | { type: "layered"; id: number; ok: true; F: Float32Array[]; T: Float32Array }
  | { type: "progress"; id: number; done: number }
  | { type: string; id: number; ok: false; error: string };
