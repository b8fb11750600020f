// Drives the web viewer in headless Chromium (Debian's, through playwright-core) along a
// scenario, for the tests (test_viewer.py) and the benchmark (Benchmarks/web/).
//
//   node run_viewer.mjs SCENARIO.json     prints a JSON report on stdout
//
// A scenario is {"url", "viewport": [w, h], "output": DIR, "steps": [...]}; each step is an
// object with "do" and its arguments:
//   wait                      until the page is idle (nothing loading) and has drawn an image
//   select  sel value         choose an option of a <select>
//   fill    sel value         type into a text field and press Enter
//   color   sel value         set an <input type=color> (#rrggbb)
//   range   sel value         set a range input and send the input event
//   key     sel key [times]   focus sel and press key
//   click   sel [x y]         click (at x, y inside the element)
//   pixels  name              the canvas read back (RGBA, row 0 at the top) into DIR/name.rgba
//   download name             press "Download PNG" and save the file as DIR/name
//   screenshot name           a screenshot of the whole page into DIR/name
//   waitfor text [timeout]    until the messages or the status contain text
//   state                     record status, messages, method note, probe text
//   probe   x y               move the probe to pixel (x, y) with the mouse
//   drag    sel from to       press the mouse at from = [fx, fy] (fractions of the element's
//                             box), move to to = [fx, fy] in a few steps, release
//   viewer  [waitViews]       (after the view list shows angles, with waitViews) record page values: the editor's opacity points and factors,
//                             the legend's text and bar colours, the view list's labels
//   fps     sel from to frames   move a range slider through frames values, timing each redraw
// The report holds one entry per step that returns something, plus console errors.
import { createRequire } from "node:module";
import { readFileSync, writeFileSync, mkdirSync } from "node:fs";
import { join, dirname, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(resolve(here, "../../Web/package.json"));
const { chromium } = require("playwright-core");

if (process.argv.length < 3 || process.argv[2] === "--help") {
  console.log("usage: node run_viewer.mjs SCENARIO.json");
  process.exit(process.argv[2] === "--help" ? 0 : 2);
}
const sc = JSON.parse(readFileSync(process.argv[2], "utf8"));
const out = sc.output || ".";
mkdirSync(out, { recursive: true });
const report = { steps: [], console: [], pageErrors: [] };
const browser = await chromium.launch({
  executablePath: process.env.RAF_CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
});
try {
  const [vw, vh] = sc.viewport || [1280, 900];
  const context = await browser.newContext({ viewport: { width: vw, height: vh }, acceptDownloads: true,
    deviceScaleFactor: sc.deviceScaleFactor || 1, isMobile: !!sc.isMobile, hasTouch: !!sc.isMobile });
  const page = await context.newPage();
  page.on("console", (m) => { if (m.type() === "error") report.console.push(m.text()); });
  page.on("pageerror", (e) => report.pageErrors.push(e.message));
  const t0 = Date.now();
  await page.goto(sc.url);
  const idle = async (timeout = 60000) => {
    await page.waitForFunction(() => window.rafViewer && window.rafViewer.idle() && window.rafViewer.state.frames > 0,
      null, { timeout, polling: 50 });
  };
  for (const st of sc.steps) {
    const r = { do: st.do };
    switch (st.do) {
      case "wait":
        await idle(st.timeout);
        r.ms = Date.now() - t0;
        r.firstImage = await page.evaluate(() => {
          const m = performance.getEntriesByName("raf-first-image")[0];
          return m ? m.startTime : null;
        });
        break;
      case "select":
        await page.selectOption(st.sel, st.value);
        break;
      case "fill":
        await page.fill(st.sel, String(st.value));
        await page.press(st.sel, "Enter");
        break;
      case "color":
      case "range":
        await page.$eval(st.sel, (e, v) => {
          e.value = v;
          e.dispatchEvent(new Event("input", { bubbles: true }));
          e.dispatchEvent(new Event("change", { bubbles: true }));
        }, String(st.value));
        break;
      case "key":
        await page.focus(st.sel);
        for (let i = 0; i < (st.times || 1); i++) await page.keyboard.press(st.key);
        break;
      case "click":
        await page.click(st.sel, st.x !== undefined ? { position: { x: st.x, y: st.y } } : {});
        break;
      case "probe": {
        const box = await page.$eval("#image", (c) => {
          const b = c.getBoundingClientRect();
          return { x: b.left, y: b.top, w: b.width, h: b.height, cw: c.width, ch: c.height };
        });
        await page.mouse.click(box.x + ((st.x + 0.5) / box.cw) * box.w, box.y + ((st.y + 0.5) / box.ch) * box.h);
        r.text = await page.textContent("#probe-info");
        break;
      }
      case "drag": {
        const b = await page.$eval(st.sel, (c) => {
          const r = c.getBoundingClientRect();
          return { x: r.left, y: r.top, w: r.width, h: r.height };
        });
        const at = (f) => [b.x + f[0] * b.w, b.y + f[1] * b.h];
        await page.mouse.move(...at(st.from));
        await page.mouse.down();
        for (let i = 1; i <= 5; i++) {
          const f = [st.from[0] + ((st.to[0] - st.from[0]) * i) / 5, st.from[1] + ((st.to[1] - st.from[1]) * i) / 5];
          await page.mouse.move(...at(f));
        }
        await page.mouse.up();
        break;
      }
      case "viewer":
        if (st.waitViews) {
          await page.waitForFunction(() => document.getElementById("view").textContent.includes("φ"), null, { timeout: 30000, polling: 50 });
        }
        r.viewer = await page.evaluate(() => {
          const s = window.rafViewer.state;
          const bar = document.getElementById("legend-bar");
          const g = bar.getContext("2d");
          const px = (x) => Array.from(g.getImageData(x, bar.height >> 1, 1, 1).data.slice(0, 3));
          return {
            opacityPoints: s.opacityPoints, factors: Array.from(s.factors), tfMode: s.tfMode,
            legend: document.getElementById("legend-text").textContent,
            legendHidden: document.getElementById("legend").hidden,
            legendFirst: px(0), legendLast: px(bar.width - 1),
            views: Array.from(document.querySelectorAll("#view option")).map((o) => o.textContent),
            opacityText: document.getElementById("opacity-points").value,
            tfInfo: document.getElementById("tf-info").textContent,
          };
        });
        break;
      case "pixels": {
        await idle();
        const px = await page.evaluate(() => {
          const v = window.rafViewer;
          v.renderNow();
          const a = v.readPixels();
          let s = "";
          for (let i = 0; i < a.length; i += 0x8000) s += String.fromCharCode.apply(null, a.subarray(i, i + 0x8000));
          return { w: v.renderer.canvas.width, h: v.renderer.canvas.height, data: btoa(s) };
        });
        writeFileSync(join(out, `${st.name}.rgba`), Buffer.from(px.data, "base64"));
        r.name = st.name;
        r.width = px.w;
        r.height = px.h;
        break;
      }
      case "download": {
        await idle();
        const [dl] = await Promise.all([page.waitForEvent("download"), page.click("#download")]);
        await dl.saveAs(join(out, st.name));
        r.name = st.name;
        r.suggested = dl.suggestedFilename();
        break;
      }
      case "screenshot":
        await page.screenshot({ path: join(out, st.name), fullPage: !!st.full });
        r.name = st.name;
        break;
      case "waitfor":
        await page.waitForFunction((t) => (document.getElementById("messages").textContent +
          document.getElementById("status").textContent).includes(t), st.text, { timeout: st.timeout || 30000, polling: 50 });
        r.text = st.text;
        break;
      case "state":
        r.state = await page.evaluate(() => ({
          status: document.getElementById("status").textContent,
          messages: Array.from(document.querySelectorAll("#messages li")).map((l) => ({ kind: l.className, text: l.textContent.replace(/^×/, "") })),
          method: document.getElementById("method-info").textContent,
          probe: document.getElementById("probe-info").textContent,
          methods: Array.from(document.querySelectorAll("#method option")).map((o) => ({ value: o.value, disabled: o.disabled })),
          frames: window.rafViewer.state.frames,
          shown: window.rafViewer.state.shown ? window.rafViewer.state.shown.meta.entry : null,
          respondsMs: 0,
        }));
        break;
      case "fps": {
        await idle();
        r.result = await page.evaluate(async ({ sel, from, to, frames }) => {
          const v = window.rafViewer;
          const input = document.querySelector(sel);
          const times = [];
          v.renderNow();
          v.finish();
          const start = performance.now();
          for (let i = 0; i < frames; i++) {
            const t = performance.now();
            input.value = String(from + ((to - from) * (i % 2 === 0 ? i : frames - i)) / frames);
            input.dispatchEvent(new Event("input", { bubbles: true }));
            v.renderNow(); // what the next animation frame would draw
            v.finish();    // until the GPU has finished it
            times.push(performance.now() - t);
          }
          const total = performance.now() - start;
          // and as the page runs it: redraws per animation frame while the slider moves
          let drawn = 0;
          const f0 = v.state.frames;
          const raf0 = performance.now();
          await new Promise((done) => {
            let i = 0;
            const step = () => {
              input.value = String(from + ((to - from) * (i % frames)) / frames);
              input.dispatchEvent(new Event("input", { bubbles: true }));
              if (++i < frames) requestAnimationFrame(step);
              else requestAnimationFrame(() => { v.finish(); done(); });
            };
            requestAnimationFrame(step);
          });
          drawn = v.state.frames - f0;
          const rafMs = performance.now() - raf0;
          times.sort((a, b) => a - b);
          return { frames, fps: (frames * 1000) / total, medianMs: times[frames >> 1], p90Ms: times[Math.floor(frames * 0.9)],
            rafFps: (drawn * 1000) / rafMs, method: document.getElementById("method-info").textContent };
        }, st);
        break;
      }
      default:
        throw new Error(`unknown step ${st.do}`);
    }
    report.steps.push(r);
  }
} catch (e) {
  report.error = String(e && e.stack || e);
} finally {
  await browser.close();
}
console.log(JSON.stringify(report, null, 1));
process.exit(report.error ? 1 : 0);
