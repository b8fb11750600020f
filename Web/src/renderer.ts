// WebGL2 reconstruction: I = sum_k C(k) F'(k) + T' B in a fragment shader, one fragment per
// stored pixel, with the opacity modulation methods of the Python package (raf.layers,
// raf.consistent) ported to float32. The planes are integer textures holding the PNG codes
// (value = offset + q * scale / Qf, decoded in the shader) or float32 textures.

import type { Planes } from "./protocol";

export const METHOD_IDS: Record<string, number> = { plain: 0, layers: 1, depth: 2, consistent: 3 };

export interface GpuEntry {
  width: number;
  height: number;
  bins: number;
  F: Planes;
  T: Planes;
  Tau?: Planes | null;
}

const BIG = "1e30";

function kindDefs(name: string, kind: string): string {
  return kind === "f32" ? `#define ${name}_FLOAT 1\n` : "";
}

function fragmentSource(n: number, fKind: string, tKind: string, tauKind: string | null, order: boolean, method: number): string {
  const groups = Math.ceil(n / 4);
  return `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp sampler2DArray;
precision highp usampler2D;
precision highp usampler2DArray;
#define NB ${n}
#define NG ${groups}
#define BIG ${BIG}
#define METHOD ${method}
${kindDefs("F", fKind)}${kindDefs("T", tKind)}${tauKind ? "#define HAS_TAU 1\n" + kindDefs("TAU", tauKind) : ""}${order ? "#define HAS_ORDER 1\n" : ""}
// Bins are packed four to a texel (layer g holds bins 4g .. 4g + 3 in r, g, b, a), and so are
// their colours, factors and decoding constants in the uniform block.
layout(std140) uniform Bins {
  vec4 uR[NG];       // colour of the bins, red
  vec4 uG[NG];
  vec4 uB[NG];
  vec4 uS[NG];       // opacity factors
  vec4 uFOff[NG];    // F = offset + q * step
  vec4 uFStep[NG];
  vec4 uTauOff[NG];
  vec4 uTauStep[NG];
};
uniform int uHeight;
uniform vec3 uBackground;
uniform vec2 uT;               // T offset, T step
uniform float uTauInf;         // the +inf code of Tau, or -1
#ifdef F_FLOAT
uniform sampler2DArray uF;
#else
uniform usampler2DArray uF;
#endif
#ifdef T_FLOAT
uniform sampler2D uTT;
#else
uniform usampler2D uTT;
#endif
#ifdef HAS_TAU
#ifdef TAU_FLOAT
uniform sampler2DArray uTau;
#else
uniform usampler2DArray uTau;
#endif
#endif
#ifdef HAS_ORDER
uniform usampler2DArray uOrder;
#endif
out vec4 outColor;

vec4 F4(ivec2 p, int g) {
#ifdef F_FLOAT
  return texelFetch(uF, ivec3(p, g), 0);
#else
  return uFOff[g] + vec4(texelFetch(uF, ivec3(p, g), 0)) * uFStep[g];
#endif
}

float Tv(ivec2 p) {
#ifdef T_FLOAT
  return texelFetch(uTT, p, 0).r;
#else
  return uT.x + float(texelFetch(uTT, p, 0).r) * uT.y;
#endif
}

#ifdef HAS_TAU
vec4 Tau4(ivec2 p, int g) {
#ifdef TAU_FLOAT
  return min(texelFetch(uTau, ivec3(p, g), 0), vec4(BIG));
#else
  vec4 q = vec4(texelFetch(uTau, ivec3(p, g), 0));
  vec4 v = uTauOff[g] + q * uTauStep[g];
  return mix(v, vec4(BIG), equal(q, vec4(uTauInf)));
#endif
}
#endif

// one bin of a packed texture (the depth-aware methods visit the bins out of order)
#ifdef HAS_TAU
float Tauk(ivec2 p, int k) {
#ifdef TAU_FLOAT
  return min(texelFetch(uTau, ivec3(p, k >> 2), 0)[k & 3], BIG);
#else
  int g = k >> 2, j = k & 3;
  float q = float(texelFetch(uTau, ivec3(p, g), 0)[j]);
  return q == uTauInf ? BIG : uTauOff[g][j] + q * uTauStep[g][j];
#endif
}
#endif

#ifdef HAS_ORDER
int bin_at(ivec2 p, int r) { return int(texelFetch(uOrder, ivec3(p, r >> 2), 0)[r & 3]); }
#endif

vec3 color(int k) { int g = k >> 2, j = k & 3; return vec3(uR[g][j], uG[g][j], uB[g][j]); }
float factor(int k) { return uS[k >> 2][k & 3]; }

// s * tau with 0 * inf = 0 (raf.layers.scaled)
float scaled(float tau, float s) { return s == 0.0 ? 0.0 : min(s * tau, BIG); }
vec4 scaled4(vec4 tau, vec4 s) { return mix(min(s * tau, vec4(BIG)), vec4(0.0), equal(s, vec4(0.0))); }

// optical depth -ln(1 - a) of a layer of opacity a in [0, 1]
float depthOf(float a) { return a >= 1.0 ? BIG : -log(1.0 - a); }

// 1 - exp(-s tau) for the layer of opacity a
float scaledAlpha(float a, float s) {
  if (s == 0.0 || a <= 0.0) return 0.0;
  if (a >= 1.0) return 1.0;
  return 1.0 - exp(s * log(1.0 - a));
}

float expm1_(float x) {
  if (abs(x) < 1e-3) return x * (1.0 + x * (0.5 + x / 6.0));
  return exp(x) - 1.0;
}

// one layer of the back-to-front "over": light reaching it, its opacity, scaled
#define LAYER(FK, S, C) { float fk_ = FK; if (fk_ > 0.0) { reach += fk_; \
  float ap_ = scaledAlpha(clamp(fk_ / reach, 0.0, 1.0), S); col = (C) * ap_ + (1.0 - ap_) * col; } }

#ifdef HAS_TAU
float exactTransmittance(ivec2 p) {
  float st = 0.0;
  for (int g = 0; g < NG; g++) {
    vec4 t = scaled4(Tau4(p, g), uS[g]);
    st += t.x + t.y + t.z + t.w;
  }
  return exp(-st);
}
#endif


void main() {
  ivec2 p = ivec2(int(gl_FragCoord.x), uHeight - 1 - int(gl_FragCoord.y));
  float T = Tv(p);
  vec3 col = vec3(0.0);
#if METHOD == 0
  {
    for (int g = 0; g < NG; g++) {
      vec4 f = F4(p, g);
      col += vec3(dot(uR[g], f), dot(uG[g], f), dot(uB[g], f));
    }
    col += T * uBackground;
  }
#elif METHOD == 1
  {
    // raf.layers, scalar order: back-to-front "over" of the bins as layers
    col = uBackground;
    float reach = T;
    for (int g = NG - 1; g >= 0; g--) {
      vec4 f = F4(p, g);
      vec4 s = uS[g];
      LAYER(f.w, s.w, vec3(uR[g].w, uG[g].w, uB[g].w))
      LAYER(f.z, s.z, vec3(uR[g].z, uG[g].z, uB[g].z))
      LAYER(f.y, s.y, vec3(uR[g].y, uG[g].y, uB[g].y))
      LAYER(f.x, s.x, vec3(uR[g].x, uG[g].x, uB[g].x))
    }
  }
#elif defined(HAS_ORDER)
  {
    // F of every bin in a local array (measured faster on SwiftShader than a fetch per bin)
    float Fl[NG * 4];
    for (int g = 0; g < NG; g++) {
      vec4 f = F4(p, g);
      Fl[4 * g] = f.x; Fl[4 * g + 1] = f.y; Fl[4 * g + 2] = f.z; Fl[4 * g + 3] = f.w;
    }
#if METHOD == 2
    {
      // raf.layers, depth order (exact T' with Tau)
#ifdef HAS_TAU
      col = vec3(0.0);
#else
      col = uBackground;
#endif
      float reach = T;
      for (int r = NB - 1; r >= 0; r--) {
        int k = bin_at(p, r);
        float fk = Fl[k];
        if (fk <= 0.0) continue;
        reach += fk;
        float a = clamp(fk / reach, 0.0, 1.0);
        float ap = scaledAlpha(a, factor(k));
        col = color(k) * ap + (1.0 - ap) * col;
      }
#ifdef HAS_TAU
      col += exactTransmittance(p) * uBackground;
#endif
    }
#elif METHOD == 3 && defined(HAS_TAU)
    {
      // raf.consistent: visible layers v = min(tau, Tau) in depth order, then the hidden
      // remainders h = Tau - v behind them; model residual F - M(1) carried over.
      float v[NB];
      float h[NB];
      float reach = T;
      float Vs = 0.0;
      float V1 = 0.0;
      for (int r = NB - 1; r >= 0; r--) {
        int k = bin_at(p, r);
        float f = Fl[k];
        reach += f;
        float a = reach > 0.0 ? clamp(f / reach, 0.0, 1.0) : 0.0;
        float tau = depthOf(a);
        float total = Tauk(p, k);
        float vv = min(tau, total);
        v[r] = vv;
        h[r] = vv == total ? 0.0 : total - vv;
        Vs = min(Vs + scaled(vv, factor(k)), BIG);
        V1 = min(V1 + vv, BIG);
      }
      float fs = 0.0, f1 = 0.0, hs = Vs, h1 = V1, st = 0.0;
      for (int r = 0; r < NB; r++) {
        int k = bin_at(p, r);
        float s = factor(k);
        float sv = scaled(v[r], s);
        float sh = scaled(h[r], s);
        float Ms = exp(-fs) * (1.0 - exp(-sv)) + exp(-hs) * (1.0 - exp(-sh));
        float M1 = exp(-f1) * (1.0 - exp(-v[r])) + exp(-h1) * (1.0 - exp(-h[r]));
        fs = min(fs + sv, BIG); f1 = min(f1 + v[r], BIG);
        hs = min(hs + sh, BIG); h1 = min(h1 + h[r], BIG);
        float Tk = Tauk(p, k);
        float w = Tk > 0.0 ? min(1.0, expm1_(-scaled(Tk, s)) / expm1_(-Tk)) : min(1.0, s);
        float Fp = max(0.0, Ms + w * (Fl[k] - M1));
        col += color(k) * Fp;
        st += scaled(Tk, s);
      }
      col += exp(-st) * uBackground;
    }
#endif
  }
#endif
  outColor = vec4(clamp(col, 0.0, 1.0), 1.0);
}
`;
}

const VERTEX = `#version 300 es
void main() {
  vec2 v = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(v * 2.0 - 1.0, 0.0, 1.0);
}
`;

/** Internal format, format and type of a texture of four channels (packed bins) or one. */
function formatOf(gl: WebGL2RenderingContext, kind: string, four: boolean): [number, number, number] {
  if (kind === "u16") return [four ? gl.RGBA16UI : gl.R16UI, four ? gl.RGBA_INTEGER : gl.RED_INTEGER, gl.UNSIGNED_SHORT];
  if (kind === "u8") return [four ? gl.RGBA8UI : gl.R8UI, four ? gl.RGBA_INTEGER : gl.RED_INTEGER, gl.UNSIGNED_BYTE];
  return [four ? gl.RGBA32F : gl.R32F, four ? gl.RGBA : gl.RED, gl.FLOAT];
}

type Typed = Uint8Array | Uint16Array | Float32Array;

function newLike(a: Typed, n: number): Typed {
  if (a instanceof Uint8Array) return new Uint8Array(n);
  if (a instanceof Uint16Array) return new Uint16Array(n);
  return new Float32Array(n);
}

/** Number of vec4 arrays in the uniform block (see fragmentSource). */
const BLOCK_ROWS = 8;

export class Renderer {
  readonly gl: WebGL2RenderingContext;
  readonly canvas: HTMLCanvasElement;
  private programs = new Map<string, WebGLProgram>();
  private program: WebGLProgram | null = null;
  private textures: WebGLTexture[] = [];
  private orderTex: WebGLTexture | null = null;
  private ubo: WebGLBuffer;
  private block = new Float32Array(0);
  private entry: GpuEntry | null = null;
  /** F' and T' computed elsewhere (method layered), drawn instead of the entry while set. */
  private modulated: { source: object; F: WebGLTexture; T: WebGLTexture } | null = null;
  private vao: WebGLVertexArrayObject;
  method = 0;
  background: [number, number, number] = [0, 0, 0];
  hasOrder = false;
  lost = false;

  constructor(canvas: HTMLCanvasElement) {
    this.canvas = canvas;
    const gl = canvas.getContext("webgl2", {
      alpha: false, antialias: false, depth: false, stencil: false,
      premultipliedAlpha: false, preserveDrawingBuffer: true, powerPreference: "high-performance",
    });
    if (!gl) throw new Error("this browser has no WebGL2, which the viewer needs");
    this.gl = gl;
    this.vao = gl.createVertexArray()!;
    this.ubo = gl.createBuffer()!;
    canvas.addEventListener("webglcontextlost", (e) => {
      e.preventDefault();
      this.lost = true;
    });
  }

  limits() {
    const gl = this.gl;
    const blockBytes = gl.getParameter(gl.MAX_UNIFORM_BLOCK_SIZE) as number;
    return {
      maxTexture: gl.getParameter(gl.MAX_TEXTURE_SIZE) as number,
      maxLayers: gl.getParameter(gl.MAX_ARRAY_TEXTURE_LAYERS) as number,
      // bins whose uniform block fits (BLOCK_ROWS vec4 arrays of N/4 entries)
      maxBins: Math.floor(blockBytes / (BLOCK_ROWS * 16)) * 4,
    };
  }

  private compile(key: string, fsrc: string): WebGLProgram {
    const cached = this.programs.get(key);
    if (cached) return cached;
    const gl = this.gl;
    const sh = (type: number, src: string) => {
      const s = gl.createShader(type)!;
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) {
        throw new Error("shader did not compile: " + gl.getShaderInfoLog(s));
      }
      return s;
    };
    const p = gl.createProgram()!;
    gl.attachShader(p, sh(gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(p, sh(gl.FRAGMENT_SHADER, fsrc));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) {
      throw new Error("shader did not link: " + gl.getProgramInfoLog(p));
    }
    gl.uniformBlockBinding(p, gl.getUniformBlockIndex(p, "Bins"), 0);
    this.programs.set(key, p);
    return p;
  }

  /** A texture array of ceil(C/4) layers, planes 4g .. 4g+3 in the channels of layer g
   * (missing planes of the last layer are zeros). */
  private packedTexture(planes: Typed[], kind: string, width: number, height: number): WebGLTexture {
    const gl = this.gl;
    const [internal, format, type] = formatOf(gl, kind, true);
    const groups = Math.ceil(planes.length / 4);
    const tex = gl.createTexture()!;
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, tex);
    gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, internal, width, height, groups);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    const px = width * height;
    const layer = newLike(planes[0], 4 * px);
    for (let g = 0; g < groups; g++) {
      for (let j = 0; j < 4; j++) {
        const src = planes[4 * g + j];
        if (!src) {
          for (let i = 0; i < px; i++) layer[4 * i + j] = 0;
          continue;
        }
        for (let i = 0; i < px; i++) layer[4 * i + j] = src[i];
      }
      gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, 0, 0, 0, g, width, height, 1, format, type, layer);
    }
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    return tex;
  }

  private texture2D(data: ArrayBufferView, kind: string, width: number, height: number): WebGLTexture {
    const gl = this.gl;
    const [internal, format, type] = formatOf(gl, kind, false);
    const tex = gl.createTexture()!;
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texStorage2D(gl.TEXTURE_2D, 1, internal, width, height);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, width, height, format, type, data);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    return tex;
  }

  /** Replace the displayed entry by ``e`` (uploads its planes; frees the previous ones). */
  setEntry(e: GpuEntry): void {
    this.release();
    this.entry = { ...e };
    this.textures = [
      this.packedTexture(e.F.planes, e.F.kind, e.width, e.height),
      this.texture2D(e.T.planes[0], e.T.kind, e.width, e.height),
    ];
    if (e.Tau) this.textures.push(this.packedTexture(e.Tau.planes, e.Tau.kind, e.width, e.height));
    const groups = Math.ceil(e.bins / 4);
    this.block = new Float32Array(BLOCK_ROWS * groups * 4);
    const row = (r: number, k: number) => r * groups * 4 + k; // vec4 array r, bin k
    for (let k = 0; k < e.bins; k++) {
      if (e.F.kind !== "f32") {
        this.block[row(4, k)] = e.F.offset[k];
        this.block[row(5, k)] = e.F.scale[k] / e.F.qf;
      }
      if (e.Tau && e.Tau.kind !== "f32") {
        this.block[row(6, k)] = e.Tau.offset[k];
        this.block[row(7, k)] = e.Tau.scale[k] / e.Tau.qf;
      }
    }
    this.canvas.width = e.width;
    this.canvas.height = e.height;
    this.hasOrder = false;
    this.selectProgram();
  }

  /** Add the optical depth of the displayed entry (it arrived after its first image). */
  setTau(tau: Planes): void {
    const e = this.entry;
    if (!e || e.Tau) return;
    e.Tau = tau;
    this.textures[2] = this.packedTexture(tau.planes, tau.kind, e.width, e.height);
    const groups = Math.ceil(e.bins / 4);
    if (tau.kind !== "f32") {
      for (let k = 0; k < e.bins; k++) {
        this.block[6 * groups * 4 + k] = tau.offset[k];
        this.block[7 * groups * 4 + k] = tau.scale[k] / tau.qf;
      }
    }
    this.selectProgram();
  }

  setOrder(order: Uint8Array[]): void {
    if (!this.entry) return;
    const e = this.entry;
    if (this.orderTex) this.gl.deleteTexture(this.orderTex);
    this.orderTex = this.packedTexture(order, "u8", e.width, e.height);
    this.hasOrder = true;
    this.selectProgram();
  }

  /** Draw the given F' (N float32 planes) and T' instead of modulating the entry in the shader
   * (null: back to the entry). ``source`` identifies the result, so it is uploaded once. */
  setModulated(source: object | null, F?: Float32Array[], T?: Float32Array): void {
    const e = this.entry;
    if (this.modulated && this.modulated.source === source) return;
    this.dropModulated();
    if (!source || !e || !F || !T) return;
    this.modulated = {
      source, F: this.packedTexture(F, "f32", e.width, e.height), T: this.texture2D(T, "f32", e.width, e.height),
    };
  }

  private dropModulated(): void {
    if (!this.modulated) return;
    this.gl.deleteTexture(this.modulated.F);
    this.gl.deleteTexture(this.modulated.T);
    this.modulated = null;
  }

  private selectProgram(): void {
    const e = this.entry!;
    if (this.modulated) {
      this.program = this.compile([e.bins, "f32", "f32", null, false, 0].join(":"), fragmentSource(e.bins, "f32", "f32", null, false, 0));
      return;
    }
    const tau = e.Tau ? e.Tau.kind : null;
    const m = this.method;
    const key = [e.bins, e.F.kind, e.T.kind, tau, this.hasOrder, m].join(":");
    this.program = this.compile(key, fragmentSource(e.bins, e.F.kind, e.T.kind, tau, this.hasOrder, m));
  }

  /** Colours (N x 3, 0..1) and opacity factors (N) of the bins. */
  setBins(colors: Float64Array, factors: Float64Array): void {
    const n = this.entry ? this.entry.bins : 0;
    const g4 = Math.ceil(n / 4) * 4;
    for (let k = 0; k < n; k++) {
      this.block[k] = colors[3 * k];
      this.block[g4 + k] = colors[3 * k + 1];
      this.block[2 * g4 + k] = colors[3 * k + 2];
      this.block[3 * g4 + k] = factors[k];
    }
  }

  release(): void {
    const gl = this.gl;
    this.dropModulated();
    for (const t of this.textures) gl.deleteTexture(t);
    if (this.orderTex) gl.deleteTexture(this.orderTex);
    this.textures = [];
    this.orderTex = null;
    this.entry = null;
  }

  get ready(): boolean {
    return !!this.entry && !this.lost;
  }

  render(): void {
    const e = this.entry;
    if (!e || this.lost) return;
    this.selectProgram(); // one program per method (compiled once, then cached)
    const gl = this.gl;
    gl.bindBuffer(gl.UNIFORM_BUFFER, this.ubo);
    gl.bufferData(gl.UNIFORM_BUFFER, this.block, gl.DYNAMIC_DRAW);
    gl.bindBufferBase(gl.UNIFORM_BUFFER, 0, this.ubo);
    gl.useProgram(this.program);
    const p = this.program!;
    const unit = (name: string, i: number, target: number, tex: WebGLTexture | null) => {
      gl.activeTexture(gl.TEXTURE0 + i);
      gl.bindTexture(target, tex);
      gl.uniform1i(gl.getUniformLocation(p, name), i);
    };
    const mod = this.modulated;
    unit("uF", 1, gl.TEXTURE_2D_ARRAY, mod ? mod.F : this.textures[0]);
    unit("uTT", 2, gl.TEXTURE_2D, mod ? mod.T : this.textures[1]);
    if (e.Tau && !mod) unit("uTau", 3, gl.TEXTURE_2D_ARRAY, this.textures[2]);
    if (this.hasOrder && !mod) unit("uOrder", 4, gl.TEXTURE_2D_ARRAY, this.orderTex);
    gl.uniform1i(gl.getUniformLocation(p, "uHeight"), e.height);
    gl.uniform3f(gl.getUniformLocation(p, "uBackground"), ...this.background);
    const tFloat = mod || e.T.kind === "f32";
    const tStep = tFloat ? 1 : e.T.scale[0] / e.T.qf;
    gl.uniform2f(gl.getUniformLocation(p, "uT"), tFloat ? 0 : e.T.offset[0], tStep);
    gl.uniform1f(gl.getUniformLocation(p, "uTauInf"), e.Tau && e.Tau.posinf ? e.Tau.qf + 1 : -1);
    gl.viewport(0, 0, e.width, e.height);
    gl.bindVertexArray(this.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
  }

  /** Wait until the GPU has finished (reads one pixel back). */
  finish(): void {
    const px = new Uint8Array(4);
    this.gl.readPixels(0, 0, 1, 1, this.gl.RGBA, this.gl.UNSIGNED_BYTE, px);
  }

  /** The image as RGBA bytes, row 0 at the top. */
  readPixels(): Uint8Array {
    const gl = this.gl;
    const w = this.canvas.width;
    const h = this.canvas.height;
    const buf = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, buf);
    const out = new Uint8Array(buf.length);
    for (let y = 0; y < h; y++) out.set(buf.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
    return out;
  }
}
