// Runs the viewer's method layered with the spread model (Web/src/modulate.ts, spread.ts) on the
// pixels of a JSON file and prints F' and T' as JSON (test_spread_port.py compares them with
// raf.spread). Non-finite numbers travel as the strings "inf" / "-inf".
import { readFileSync } from "fs";
import { modulateLayers, PixelLayer } from "../../Web/src/modulate";

type Num = number | string;
const num = (v: Num) => (v === "inf" ? Infinity : v === "-inf" ? -Infinity : (v as number));
const arr = (a: Num[]) => a.map(num);

const doc = JSON.parse(readFileSync(process.argv[2], "utf8")) as {
  s: number[];
  pixels: { F: Num[]; T: number; Tau: Num[]; M1: Num[]; M2: Num[] }[][]; // pixel -> layers
};
const F: number[][] = [];
const T: number[] = [];
for (const layers of doc.pixels) {
  const ls: PixelLayer[] = layers.map((l) => ({ F: arr(l.F), T: l.T, D: null, Tau: arr(l.Tau), M1: arr(l.M1), M2: arr(l.M2) }));
  const r = modulateLayers(ls, doc.s, "spread");
  F.push(r.F);
  T.push(r.T);
}
process.stdout.write(JSON.stringify({ F, T }));
