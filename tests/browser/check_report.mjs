// Opens a snakec report.html from file:// in headless Chromium and checks that it works offline and shows the robot.
// Usage: node tests/browser/check_report.mjs REPORT_HTML SCREENSHOT_PNG
// Prints one JSON line ({"ok", "failures": [...], details per check}) and exits 1 if any check fails, 2 on bad usage.
// Checks: no console error and no page error; no request outside the report's folder (data:, blob: and
// file:// below that folder only); window.snakecViewer ready within 20 s with no error; the 3D canvas not
// blank; its pixels change while the animation plays (skipped when there are no clips); all sections present.
// It always writes a full-page screenshot (viewport 1280×900) to SCREENSHOT_PNG when the page opened.
// Chromium: SNAKEC_CHROMIUM overrides /usr/bin/chromium.
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

const SECTIONS = ['viewer', 'airpaths', 'waveforms', 'predictions', 'parts', 'firmware', 'limitations', 'manifest'];
const READY_TIMEOUT_MS = 20000;
const MIN_FOREGROUND_FRACTION = 0.01; // ≥ 1 % of canvas pixels must differ from the background (corner) colour
const MIN_CHANGED_FRACTION = 0.001; // ≥ 0.1 % of canvas pixels must change between two samples while playing
const SAMPLE_GAP_MS = 700;
const CHANNEL_TOLERANCE = 8; // a pixel "differs" when some RGB channel differs by more than this (0–255)
const VIEWPORT = { width: 1280, height: 900 };

// Chromium 156 (Debian 12) in a closed network: the background-networking flags stop it from dialling out
// (those connections are refused and logged). With --disable-gpu, WebGL2 still works through ANGLE on
// SwiftShader (CPU Vulkan); since Chromium 137 that software fallback needs --enable-unsafe-swiftshader,
// and --use-gl=angle --use-angle=swiftshader pick it explicitly (renderer string: "ANGLE (Google, Vulkan
// 1.3.0 (SwiftShader Device (Subzero)), SwiftShader driver)"). Playwright also passes some of these itself.
const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

const [reportArg, screenshotArg] = process.argv.slice(2);
if (!reportArg || !screenshotArg || process.argv.length > 4) {
  console.error('usage: node tests/browser/check_report.mjs REPORT_HTML SCREENSHOT_PNG');
  process.exit(2);
}
const reportPath = path.resolve(reportArg);
const screenshotPath = path.resolve(screenshotArg);
const reportDir = path.dirname(reportPath);
const reportUrl = pathToFileURL(reportPath).href;

const result = {
  report: reportPath,
  ok: false,
  failures: [],
  console_errors: [],
  page_errors: [],
  blocked_requests: [],
  requests: 0,
  viewer: null,
  canvas: null,
  animation: null,
  sections_missing: [],
  screenshot: null,
  seconds: 0,
  timings_s: {},
};
const fail = (message) => result.failures.push(message);
const t0 = Date.now();
const lap = (name) => { result.timings_s[name] = Math.round((Date.now() - t0) / 100) / 10; };

// Only inline data and files in the report's own folder (or below it) may be loaded.
function isLocal(url) {
  if (url.startsWith('data:') || url.startsWith('blob:')) return true;
  if (!url.startsWith('file:')) return false;
  try {
    const file = path.resolve(fileURLToPath(url));
    return file === reportPath || file.startsWith(reportDir + path.sep);
  } catch {
    return false;
  }
}

// Runs in the page: reads the WebGL canvas through a 2D canvas (preserveDrawingBuffer keeps its pixels).
function readCanvas() {
  const gl = document.querySelector('#viewer canvas');
  if (!gl || gl.width === 0 || gl.height === 0) return null;
  const c = document.createElement('canvas');
  c.width = gl.width;
  c.height = gl.height;
  const ctx = c.getContext('2d', { willReadFrequently: true });
  ctx.drawImage(gl, 0, 0);
  return { width: c.width, height: c.height, data: ctx.getImageData(0, 0, c.width, c.height).data };
}

// In the page: counts pixels that differ from the corner (background) colour.
const foregroundStats = ([tolerance, readCanvasSrc]) => {
  const read = new Function(`return (${readCanvasSrc})()`);
  const img = read();
  if (!img) return null;
  const d = img.data;
  const bg = [d[0], d[1], d[2], d[3]];
  let differ = 0;
  for (let i = 0; i < d.length; i += 4) {
    if (Math.abs(d[i] - bg[0]) > tolerance || Math.abs(d[i + 1] - bg[1]) > tolerance
        || Math.abs(d[i + 2] - bg[2]) > tolerance) differ++;
  }
  return { width: img.width, height: img.height, background: bg, differing: differ };
};

// In the page: samples the canvas twice, gapMs apart, and counts the pixels that changed.
const changeStats = async ([tolerance, gapMs, readCanvasSrc]) => {
  const read = new Function(`return (${readCanvasSrc})()`);
  const t0 = window.snakecViewer.time;
  const a = read();
  await new Promise((resolve) => setTimeout(resolve, gapMs));
  const b = read();
  const t1 = window.snakecViewer.time;
  if (!a || !b || a.data.length !== b.data.length) return null;
  let changed = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (Math.abs(a.data[i] - b.data[i]) > tolerance || Math.abs(a.data[i + 1] - b.data[i + 1]) > tolerance
        || Math.abs(a.data[i + 2] - b.data[i + 2]) > tolerance) changed++;
  }
  return { pixels: a.width * a.height, changed, time_before: t0, time_after: t1 };
};

async function check(page) {
  await page.goto(reportUrl, { waitUntil: 'load', timeout: READY_TIMEOUT_MS });
  lap('loaded');

  // The viewer sets ready (or error) once the glb is parsed and the first frame is drawn.
  try {
    await page.waitForFunction(
      () => window.snakecViewer && (window.snakecViewer.ready === true || window.snakecViewer.error),
      null, { timeout: READY_TIMEOUT_MS });
  } catch {
    // Reported below from the state as it is.
  }
  lap('ready');
  const viewer = await page.evaluate(() => (window.snakecViewer ? { ...window.snakecViewer } : null));
  result.viewer = viewer;
  if (!viewer) fail('window.snakecViewer is not set');
  else if (viewer.error !== null) fail(`viewer error: ${viewer.error}`);
  else if (viewer.ready !== true) fail(`viewer not ready within ${READY_TIMEOUT_MS / 1000} s`);

  const missing = await page.evaluate((ids) => ids.filter((id) => !document.getElementById(id)), SECTIONS);
  result.sections_missing = missing;
  if (missing.length) fail(`missing sections: ${missing.join(', ')}`);

  if (viewer && viewer.ready === true) {
    // Two frames, so that the canvas holds a finished render.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const fg = await page.evaluate(foregroundStats, [CHANNEL_TOLERANCE, readCanvas.toString()]);
    if (!fg) {
      fail('no #viewer canvas with a non-zero size');
    } else {
      const fraction = fg.differing / (fg.width * fg.height);
      result.canvas = { ...fg, fraction, threshold: MIN_FOREGROUND_FRACTION };
      if (fraction < MIN_FOREGROUND_FRACTION) {
        fail(`canvas looks blank: ${(fraction * 100).toFixed(3)} % of pixels differ from the background, need ≥ ${MIN_FOREGROUND_FRACTION * 100} %`);
      }
    }

    if (!viewer.clips || viewer.clips.length === 0) {
      result.animation = { checked: false, reason: 'the glb has no animation clips' };
    } else if (!viewer.playing) {
      result.animation = { checked: false, reason: 'not playing on load' };
      fail('the viewer has animation clips but is not playing on load');
    } else {
      const ch = await page.evaluate(changeStats, [CHANNEL_TOLERANCE, SAMPLE_GAP_MS, readCanvas.toString()]);
      if (!ch) {
        result.animation = { checked: false, reason: 'canvas could not be sampled' };
        fail('canvas could not be sampled for the animation check');
      } else {
        const fraction = ch.changed / ch.pixels;
        result.animation = { checked: true, ...ch, fraction, threshold: MIN_CHANGED_FRACTION, gap_ms: SAMPLE_GAP_MS };
        if (fraction < MIN_CHANGED_FRACTION) {
          fail(`animation does not move the picture: ${(fraction * 100).toFixed(3)} % of pixels changed in ${SAMPLE_GAP_MS} ms, need ≥ ${MIN_CHANGED_FRACTION * 100} %`);
        }
      }
    }
  }

  await page.screenshot({ path: screenshotPath, fullPage: true });
  result.screenshot = screenshotPath;
}

const profile = mkdtempSync(path.join(os.tmpdir(), 'snakec-chromium-')); // a fresh, empty profile each run
let context;
try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.SNAKEC_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_ARGS,
    viewport: VIEWPORT,
    timeout: 60000,
  });
  lap('launched');
  const page = context.pages()[0] ?? await context.newPage();
  page.on('console', (msg) => {
    if (msg.type() === 'error') result.console_errors.push(msg.text());
  });
  page.on('pageerror', (err) => result.page_errors.push(String(err && err.message ? err.message : err)));
  page.on('request', (req) => {
    result.requests++;
    if (!isLocal(req.url()) && !result.blocked_requests.includes(req.url())) result.blocked_requests.push(req.url());
  });
  page.on('websocket', (ws) => result.blocked_requests.push(ws.url()));
  // Aborts anything non-local before it leaves, so a bad page cannot reach the network (or hang on it).
  await context.route('**/*', (route) => {
    const url = route.request().url();
    if (isLocal(url)) return route.continue();
    if (!result.blocked_requests.includes(url)) result.blocked_requests.push(url);
    return route.abort('blockedbyclient');
  });
  await check(page);
} catch (e) {
  fail(`browser: ${e && e.message ? e.message.split('\n')[0] : e}`);
} finally {
  if (context) await context.close().catch(() => {});
  rmSync(profile, { recursive: true, force: true });
}

if (result.console_errors.length) fail(`${result.console_errors.length} console error(s)`);
if (result.page_errors.length) fail(`${result.page_errors.length} page error(s)`);
if (result.blocked_requests.length) fail(`${result.blocked_requests.length} request(s) outside the report's folder`);
result.ok = result.failures.length === 0;
result.seconds = Math.round((Date.now() - t0) / 100) / 10;
console.log(JSON.stringify(result));
process.exit(result.ok ? 0 : 1);
