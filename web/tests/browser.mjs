// The page in Debian's headless Chromium (playwright-core), against the native CLI:
//   node web/tests/browser.mjs CASE --site build-web/site --boldray build/bin/boldray
// CASE: parity (threads), parity-single-thread (a page that is not cross-origin isolated),
// bad-file, touch, or bench (not a test: the page's ?bench=1 figures beside the native bench's,
// as JSON). Each test exits 0 when it passes and 1 with the reason when it does not.
import {execFileSync, spawn} from 'node:child_process';
import {mkdtempSync, rmSync, symlinkSync} from 'node:fs';
import {tmpdir} from 'node:os';
import {dirname, join, resolve} from 'node:path';
import {fileURLToPath} from 'node:url';

import {chromium} from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const which = args[0];
const option = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : fallback;
};
const site = resolve(option('--site', 'build-web/site'));
const boldray = resolve(option('--boldray', 'build/bin/boldray'));
const anat = join(site, 'data/default/anat.nii.gz');
const func = join(site, 'data/default/func.nii.gz');
const scratch = mkdtempSync(join(tmpdir(), 'boldray-web-'));

function fail(message) {
  throw new Error(message);
}

// The site on a free port, `scratch` under /data/; resolves to its base URL.
function serve({isolated = true} = {}) {
  const child = spawn(process.execPath, [join(here, '..', 'serve.mjs'), '--root', site, '--port', '0',
    '--data', scratch, ...(isolated ? [] : ['--no-isolation'])], {stdio: ['ignore', 'pipe', 'inherit']});
  return new Promise((resolveUrl, reject) => {
    child.stdout.on('data', (chunk) => {
      const m = /on (http:\/\/[^/]+\/)/.exec(String(chunk));
      if (m) resolveUrl({url: m[1], stop: () => child.kill()});
    });
    child.on('exit', (code) => reject(new Error(`serve.mjs exited with ${code}`)));
  });
}

async function browser() {
  // As the machine's notes say: no sandbox as root, no background networking on a closed network.
  return chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
}

async function openPage(b, url, contextOptions = {}) {
  const context = await b.newContext({viewport: {width: 1000, height: 700}, ...contextOptions});
  const page = await context.newPage();
  page.on('pageerror', (e) => console.log('page error:', e.message));
  page.on('console', (m) => {
    if ((m.type() === 'error' || m.type() === 'warning') && !/willReadFrequently/.test(m.text())) console.log('page:', m.text());
  });
  await page.goto(url);
  await waitIdle(page, 0);
  return page;
}

// Waits until the page has drawn more than `frames` frames and has nothing left to draw.
async function waitIdle(page, frames) {
  await page.waitForFunction((n) => !window.boldray.loading && ((window.boldray.frames > n &&
    window.boldray.idle) || (window.boldray.error && !window.boldray.loaded)), frames, {timeout: 120000});
  const error = await page.evaluate(() => (!window.boldray.loaded ? window.boldray.error : ''));
  if (error) fail(`the page did not load: ${error}`);
}

const canvasPixels = (page) => page.evaluate(() => {
  const c = document.getElementById('view');
  return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data);
});

// Largest channel difference between the canvas and a PNG under /data/, decoded by the browser.
const differenceFromPng = (page, name) => page.evaluate(async (pngName) => {
  const img = new Image();
  img.src = '/data/' + pngName;
  await img.decode();
  const c = document.getElementById('view');
  if (img.width !== c.width || img.height !== c.height) return {size: `${img.width}x${img.height} vs ${c.width}x${c.height}`};
  const ref = new OffscreenCanvas(img.width, img.height).getContext('2d');
  ref.drawImage(img, 0, 0);
  const a = ref.getImageData(0, 0, img.width, img.height).data;
  const b = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let max = 0, over = 0, lit = 0;
  for (let i = 0; i < a.length; i += 4) {
    let d = 0;
    for (let k = 0; k < 3; ++k) d = Math.max(d, Math.abs(a[i + k] - b[i + k]));
    max = Math.max(max, d);
    if (d > 2) ++over;
    if (a[i] + a[i + 1] + a[i + 2] > 30) ++lit;
  }
  return {max, over, lit};
}, name);

function nativeRender(name, words) {
  execFileSync(boldray, ['render', '--anat', anat, '--func', func, '--renderer', 'fast',
    '--size', '512x512', ...words, '-o', join(scratch, name)], {stdio: 'inherit'});
}

// Each with the lit pixels its native picture has at least (so that a blank page cannot pass).
const views = [
  {view: {mode: 'combined', time: 60, azimuth: 135, elevation: 25}, lit: 50000},
  {view: {mode: 'structural', time: 60, azimuth: -60, elevation: 10, zoom: 1.4}, lit: 100000},
  {view: {mode: 'functional', time: 61, azimuth: 30, elevation: -20}, lit: 1000},
];

async function parity(isolated) {
  const server = await serve({isolated});
  const b = await browser();
  try {
    for (const [i, {view: v, lit}] of views.entries()) {
      const query = new URLSearchParams(Object.entries(v).map(([k, x]) => [k, String(x)]));
      const page = await openPage(b, server.url + '?' + query);
      const threads = await page.evaluate(() => document.getElementById('version').textContent);
      const coi = await page.evaluate(() => self.crossOriginIsolated);
      if (coi !== isolated) fail(`crossOriginIsolated is ${coi}, expected ${isolated}`);
      if (isolated === /· 1 thread$/.test(threads)) fail(`the page runs ${threads} (isolated: ${isolated})`);
      nativeRender(`native${i}.png`, Object.entries(v).flatMap(([k, x]) => [`--${k}`, String(x)]));
      const d = await differenceFromPng(page, `native${i}.png`);
      console.log(`${v.mode} az ${v.azimuth}: ${threads}; max difference ${d.max}/255, ${d.over} pixels over 2, ${d.lit} lit`);
      if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
      if (d.lit < lit) fail(`the native picture shows too little (${d.lit} lit pixels, expected ${lit}+): a test that cannot fail`);
      if (d.max > 2) fail(`${v.mode}: the WASM picture differs from the native fast renderer by ${d.max}/255 (bound 2)`);
      await page.context().close();
    }
  } finally {
    await b.close();
    server.stop();
  }
}

async function badFile() {
  const server = await serve();
  const b = await browser();
  try {
    const page = await openPage(b, server.url + '?azimuth=40');
    const before = await canvasPixels(page);
    // A gzip stream cut short: a real file's first bytes.
    const {readFileSync} = await import('node:fs');
    const truncated = readFileSync(anat).subarray(0, 5000);
    const frames = await page.evaluate(() => window.boldray.frames);
    await page.setInputFiles('#anat-file', {name: 'broken_T1w.nii.gz', mimeType: 'application/gzip', buffer: truncated});
    await page.waitForFunction(() => !document.getElementById('banner').hidden &&
      !document.getElementById('banner').classList.contains('warning'), null, {timeout: 60000});
    const banner = await page.textContent('#banner-text');
    console.log('banner:', banner);
    if (!banner.includes('broken_T1w.nii.gz')) fail(`the error does not name the file: "${banner}"`);
    // The previous study is still shown and still responds.
    const same = await canvasPixels(page);
    if (same.some((x, i) => x !== before[i])) fail('the picture changed after a failed load');
    await page.mouse.move(300, 300);
    await page.mouse.down();
    await page.mouse.move(360, 300, {steps: 3});
    await page.mouse.up();
    await waitIdle(page, frames);
    const after = await canvasPixels(page);
    const changed = after.filter((x, i) => x !== before[i]).length;
    console.log(`after a drag: ${changed} channel values changed`);
    if (changed < 1000) fail('the page no longer renders after a bad file');
  } finally {
    await b.close();
    server.stop();
  }
}

async function touch() {
  const server = await serve();
  const b = await browser();
  try {
    const page = await openPage(b, server.url, {hasTouch: true, isMobile: true});
    const box = await page.locator('#view').boundingBox();
    const cdp = await page.context().newCDPSession(page);
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
    const send = (type, points) => cdp.send('Input.dispatchTouchEvent', {type,
      touchPoints: points.map(([x, y], id) => ({x, y, id}))});
    const state = () => page.evaluate(() => ({...window.boldray.state}));
    const before = await canvasPixels(page);
    let frames = await page.evaluate(() => window.boldray.frames);
    // One finger, right by a third of the view: the azimuth turns.
    await send('touchStart', [[cx, cy]]);
    for (let i = 1; i <= 5; ++i) await send('touchMove', [[cx + (i * box.width) / 15, cy]]);
    await send('touchEnd', []);
    await waitIdle(page, frames);
    const turned = await state();
    console.log(`one finger: azimuth ${turned.azimuth.toFixed(1)}, elevation ${turned.elevation.toFixed(1)}`);
    if (!(Math.abs(turned.azimuth) > 20)) fail(`a one-finger drag did not rotate (azimuth ${turned.azimuth})`);
    const rotated = await canvasPixels(page);
    if (rotated.filter((x, i) => x !== before[i]).length < 1000) fail('the picture did not change after rotating');
    // Two fingers spreading apart: zoom in.
    frames = await page.evaluate(() => window.boldray.frames);
    await send('touchStart', [[cx - 40, cy], [cx + 40, cy]]);
    for (let i = 1; i <= 5; ++i) await send('touchMove', [[cx - 40 - 16 * i, cy], [cx + 40 + 16 * i, cy]]);
    await send('touchEnd', []);
    await waitIdle(page, frames);
    const zoomed = await state();
    console.log(`pinch: zoom ${zoomed.zoom.toFixed(2)}, pan ${zoomed.pan.map((p) => p.toFixed(1))}`);
    if (!(zoomed.zoom > 1.5)) fail(`a pinch apart did not zoom in (zoom ${zoomed.zoom})`);
    if (Math.abs(zoomed.azimuth - turned.azimuth) > 1e-9) fail('a pinch rotated the view');
    const after = await canvasPixels(page);
    const lit = (p) => p.filter((x, i) => i % 4 === 0 && x > 10).length;
    if (!(lit(after) > 1.5 * lit(rotated))) fail(`zooming in did not enlarge the brain (${lit(rotated)} -> ${lit(after)} lit pixels)`);
    // Two fingers moving together: pan.
    frames = await page.evaluate(() => window.boldray.frames);
    await send('touchStart', [[cx - 40, cy], [cx + 40, cy]]);
    for (let i = 1; i <= 4; ++i) await send('touchMove', [[cx - 40 + 15 * i, cy], [cx + 40 + 15 * i, cy]]);
    await send('touchEnd', []);
    await waitIdle(page, frames);
    const panned = await state();
    console.log(`two-finger move: pan ${panned.pan.map((p) => p.toFixed(1))}`);
    if (!(panned.pan[0] < zoomed.pan[0] - 5)) fail('moving two fingers right did not pan the view');
    if (!new URL(page.url()).searchParams.has('zoom')) fail('the URL does not keep the view');
  } finally {
    await b.close();
    server.stop();
  }
}

async function bench() {
  const server = await serve();
  const b = await browser();
  try {
    const page = await b.newPage();
    // The native bench's view: the default framing from 20° up, at the most active time point.
    await page.goto(server.url + '?bench=1&elevation=20&size=512');
    await page.waitForFunction(() => window.boldray.bench || window.boldray.error, null, {timeout: 600000});
    const web = await page.evaluate(() => window.boldray.bench);
    symlinkSync(join(site, 'data/default'), join(scratch, 'dataset1'));
    const native = JSON.parse(execFileSync(boldray, ['bench', '--frames-only', '--dataset', '1',
      '--runs', '3', '--frames', '20', '--json', '--data', scratch], {encoding: 'utf8'}));
    console.log(JSON.stringify({web, native}, null, 1));
  } finally {
    await b.close();
    server.stop();
  }
}

const cases = {
  parity: () => parity(true), 'parity-single-thread': () => parity(false),
  'bad-file': badFile, touch, bench,
};
try {
  if (!cases[which]) fail(`unknown case '${which}' (${Object.keys(cases).join(', ')})`);
  await cases[which]();
  console.log(`${which}: passed`);
} catch (e) {
  console.log(`${which}: FAILED: ${e.message}`);
  process.exitCode = 1;
} finally {
  rmSync(scratch, {recursive: true, force: true});
}
