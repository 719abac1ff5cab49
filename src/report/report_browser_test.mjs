// report.html in a real browser (Debian's chromium, headless, driven by playwright-core): the page
// loads from disk with no console error and no request off the machine, the 3D view draws the
// textured, animated body (a share of non-background pixels in a screenshot of its canvas, at the
// first and the last frame), and the page's numbers are result.json's (and gt.json's truth).
//   node report_browser_test.mjs RESULT_DIR [SEQ_DIR] [--screenshots DIR] [--expect-na]
// --expect-na: the result must have a measurement that is n/a (null), shown with its reason.
// Exit 0 when every check passes, 1 when one fails, 77 (CTest's skip) when chromium is missing.
import {existsSync, mkdirSync, readFileSync, readdirSync, statSync, writeFileSync} from 'node:fs';
import {join, resolve} from 'node:path';
import {pathToFileURL} from 'node:url';

// Share of the canvas that must differ from the background: a standing person framed to 1/1.15 of
// the view's height (viewer.js) covers about 10 % of a wide view; 5 % is far above what a blank or
// background-only canvas gives, and below a body seen from its side.
const kMinBodyShare = 0.05;
// A pixel differs from the background when a channel differs by more than this (antialiasing and
// SwiftShader's dithering stay below it).
const kBackgroundTolerance = 12;
// Share of the view that must change between the first frame and the middle one: half a turn
// shows the other side of the body, and even a person standing still shifts a few pixels; a frozen
// animation changes nothing.
const kMinMovedShare = 0.005;
const kBackground = [0xee, 0xf0, 0xf3];  // viewer.js: the #viewer background
const kLoadTimeoutMs = 120000;

const args = process.argv.slice(2);
const flag = (name) => {
  const i = args.indexOf(name);
  if (i < 0) return null;
  const value = args[i + 1];
  args.splice(i, 2);
  return value;
};
const screenshots = flag('--screenshots');
const expectNa = args.includes('--expect-na');
if (expectNa) args.splice(args.indexOf('--expect-na'), 1);
const [resultDir, sequenceDir] = args;
if (!resultDir) {
  console.error('usage: node report_browser_test.mjs RESULT_DIR [SEQ_DIR] [--screenshots DIR]');
  process.exit(2);
}

const candidates = [process.env.BODIES_CHROMIUM, '/usr/bin/chromium', '/usr/bin/chromium-browser']
                       .filter(Boolean);
const chromiumPath = candidates.find((p) => existsSync(p));
if (!chromiumPath) {
  console.log('SKIP: no chromium (looked for ' + candidates.join(', ') +
              '); scripts/setup.sh installs Debian\'s chromium');
  process.exit(77);
}
const {chromium} = await import('playwright-core');

let passed = 0;
let failed = 0;
function check(ok, what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    console.log('FAIL: ' + what);
  }
}

const page_path = resolve(resultDir, 'report.html');
const result = JSON.parse(readFileSync(join(resultDir, 'result.json'), 'utf8'));
const gtFile = sequenceDir ? join(sequenceDir, 'gt', 'gt.json') : null;
const gt = gtFile && existsSync(gtFile) ? JSON.parse(readFileSync(gtFile, 'utf8')) : null;

const browser = await chromium.launch({
  executablePath: chromiumPath,
  headless: true,
  // As root chromium refuses its sandbox; with no GPU, WebGL runs on SwiftShader (ANGLE).
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--ignore-gpu-blocklist'],
});
try {
  const context = await browser.newContext({viewport: {width: 1200, height: 900}});
  const page = await context.newPage();
  const errors = [];
  const external = [];
  page.on('console', (message) => {
    if (message.type() === 'error') errors.push(message.text());
  });
  page.on('pageerror', (error) => errors.push(String(error)));
  page.on('request', (request) => {
    const url = request.url();
    if (!/^(file|data|blob|about):/.test(url)) external.push(url);
  });

  // Screenshots are decoded by the browser itself: RGBA bytes of a PNG given as base64.
  await page.addInitScript(() => {
    window.decodePng = async (b64) => {
      const image = new Image();
      image.src = 'data:image/png;base64,' + b64;
      await image.decode();
      const c = document.createElement('canvas');
      c.width = image.width;
      c.height = image.height;
      const g = c.getContext('2d');
      g.drawImage(image, 0, 0);
      return g.getImageData(0, 0, c.width, c.height).data;
    };
  });
  const start = Date.now();
  await page.goto(pathToFileURL(page_path).href, {waitUntil: 'load'});
  await page.waitForFunction(() => window.bodiesViewer && window.bodiesViewer.state !== 'loading',
                             null, {timeout: kLoadTimeoutMs});
  const wallMs = Date.now() - start;
  const viewer = await page.evaluate(() => {
    const v = window.bodiesViewer;
    return {state: v.state, error: v.error, frames: v.frames, readyMs: v.readyMs,
            textured: v.textured, morphTargets: v.morphTargets};
  });
  check(viewer.state === 'ready', 'the viewer is ready (state ' + viewer.state + ': ' +
                                      viewer.error + ')');
  check(viewer.frames === result.frames.length,
        'the slider has the ' + result.frames.length + ' frames (has ' + viewer.frames + ')');
  const textured = existsSync(join(resultDir, 'texture.png'));
  check(viewer.textured === textured, 'the body is ' + (textured ? '' : 'not ') + 'textured');
  check(viewer.morphTargets === Object.keys(result.shape).length,
        'one morph target per blendshape (' + viewer.morphTargets + ')');

  // The body in view, at the first frame and half way (a turn's other side); the slider must
  // move it: the two views differ.
  const canvas = page.locator('#viewer canvas');
  const shares = [];
  const shots = [];
  for (const frame of [0, Math.floor(viewer.frames / 2)]) {
    await page.evaluate((k) => window.bodiesViewer.setFrame(k), frame);
    await page.evaluate(() => new Promise((done) => requestAnimationFrame(() =>
                                              requestAnimationFrame(done))));
    const png = await canvas.screenshot();
    if (screenshots) {
      mkdirSync(screenshots, {recursive: true});
      writeFileSync(join(screenshots, 'viewer_frame_' + frame + '.png'), png);
    }
    shots.push(png.toString('base64'));
    const share = await page.evaluate(
        async ({b64, background, tolerance}) => {
          const pixels = await window.decodePng(b64);
          let body = 0;
          for (let i = 0; i < pixels.length; i += 4) {
            if (Math.abs(pixels[i] - background[0]) > tolerance ||
                Math.abs(pixels[i + 1] - background[1]) > tolerance ||
                Math.abs(pixels[i + 2] - background[2]) > tolerance)
              ++body;
          }
          return body / (pixels.length / 4);
        },
        {b64: shots[shots.length - 1], background: kBackground, tolerance: kBackgroundTolerance});
    shares.push(share);
    check(share >= kMinBodyShare, 'frame ' + frame + ': the body covers ' +
                                      (100 * share).toFixed(1) + ' % of the view (at least ' +
                                      100 * kMinBodyShare + ' %)');
  }
  const moved = await page.evaluate(async ([a, b, tolerance]) => {
    const [pa, pb] = [await window.decodePng(a), await window.decodePng(b)];
    let differ = 0;
    for (let i = 0; i < pa.length; i += 4) {
      if (Math.abs(pa[i] - pb[i]) + Math.abs(pa[i + 1] - pb[i + 1]) +
              Math.abs(pa[i + 2] - pb[i + 2]) > 3 * tolerance)
        ++differ;
    }
    return differ / (pa.length / 4);
  }, [shots[0], shots[1], kBackgroundTolerance]);
  check(moved >= kMinMovedShare, 'the slider moves the body: ' + (100 * moved).toFixed(1) +
                                     ' % of the view changed (at least ' + 100 * kMinMovedShare +
                                     ' %)');
  if (screenshots) {
    await page.screenshot({path: join(screenshots, 'report_page.png'), fullPage: true});
  }

  // The measurement table: result.json's values, exactly, and rounded in the text.
  const cells = await page.evaluate(() => Array.from(
      document.querySelectorAll('#measurements td[data-column]'),
      (td) => ({column: td.dataset.column, key: td.dataset.key, value: td.dataset.value,
                text: td.textContent, note: td.closest('tr').querySelector('td.note').textContent})));
  const cell = (column, key) => cells.find((c) => c.column === column && c.key === key);
  const unavailable = result.measurements_unavailable || {};
  for (const [key, value] of Object.entries(result.measurements_cm)) {
    const c = cell('fitted', key);
    if (!c) {
      check(false, 'the table has a row for ' + key);
      continue;
    }
    if (value === null) {
      check(c.text === 'n/a' && c.value === 'null', key + ' shows n/a');
      check(!unavailable[key] || c.note.includes(unavailable[key]), key + ' shows its reason');
    } else {
      check(Number(c.value) === value, key + ': data-value ' + c.value + ' is ' + value);
      check(Math.abs(Number(c.text) - value) <= 0.05 + 1e-9,
            key + ': the text ' + c.text + ' is ' + value + ' to 0.1 cm');
    }
    if (gt && gt.measurements_cm && key in gt.measurements_cm) {
      const t = cell('truth', key);
      check(t && Number(t.value) === gt.measurements_cm[key], key + ': truth is gt.json\'s');
      const e = cell('error', key);
      if (value !== null) {
        check(e && Math.abs(Number(e.value) - (value - gt.measurements_cm[key])) < 1e-9,
              key + ': error is fitted - truth');
      }
    }
  }
  if (expectNa) {
    const na = Object.entries(result.measurements_cm).filter(([, v]) => v === null);
    check(na.length > 0 && na.every(([key]) => unavailable[key]),
          'some measurement is n/a, each with its reason (' + na.map(([k]) => k).join(', ') + ')');
  }
  const verdict = await page.textContent('#verdict');
  check(verdict === result.quality.verdict, 'the verdict is result.json\'s (' + verdict + ')');
  const warnings = await page.locator('ul#warnings li').count();
  check(warnings === (result.warnings || []).length, 'every warning is listed');
  const plots = await page.evaluate(() => Array.from(document.querySelectorAll('svg.plot'),
                                                     (svg) => svg.dataset.series));
  for (const series of ['plot-overlap', 'plot-discrepancy', 'plot-energy']) {
    check(plots.includes(series), 'the page plots ' + series);
  }
  if (gt) check(plots.includes('plot-joint-error'), 'the page plots the joint error');
  if (result.frames.some((f) => typeof f.ms === 'number'))
    check(plots.includes('plot-ms'), 'the page plots ms per frame');
  const overlays = await page.locator('#overlays img').count();
  const overlayDir = join(resultDir, 'overlays');
  const overlayFiles =
      existsSync(overlayDir) ? readdirSync(overlayDir).filter((f) => f.endsWith('.png')).length : 0;
  check(overlays === overlayFiles, 'every overlay is shown (' + overlays + ')');
  check(await page.locator('#tags svg').count() === 1, 'the tag cloud is inline');

  check(errors.length === 0, 'no console error: ' + errors.join(' | '));
  check(external.length === 0, 'no request off the machine: ' + external.join(' '));
  const navigation = await page.evaluate(() => {
    const n = performance.getEntriesByType('navigation')[0];
    return {parsed: n.domContentLoadedEventEnd, loaded: n.loadEventEnd};
  });
  const size = statSync(page_path).size;
  console.log(`report.html: ${(size / 1e6).toFixed(2)} MB; DOMContentLoaded ${
      navigation.parsed.toFixed(0)} ms, load ${navigation.loaded.toFixed(0)} ms, ready (body drawn) ${
      Number(viewer.readyMs).toFixed(0)} ms after navigation start, ${wallMs} ms wall; body share ${
      shares.map((s) => (100 * s).toFixed(1) + ' %').join(', ')}, ${(100 * moved).toFixed(1)} % moved; chromium ${browser.version()}`);
} finally {
  await browser.close();
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
