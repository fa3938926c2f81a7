// The page in Debian's headless Chromium (playwright-core), against the native CLI:
//   node web/tests/browser.mjs CASE --site build-web/site --boldray build/bin/boldray
// CASE: parity (threads), parity-single-thread (a page that is not cross-origin isolated),
// webgl-parity (the GPU backend on WebGL2: SwiftShader, a CPU rasterizer, in headless Chromium),
// bad-file, model (a run's events: its GLM fitted in WebAssembly), live (serve --follow: a live
// run taken in as its volumes appear), touch, export (`boldray export`'s file from disk, offline), export-firefox (the same
// in Firefox ESR), notebook (Python's show_interactive through nbconvert), or bench (not a test:
// the page's ?bench=1 figures beside the native bench's, as JSON; --rounds N, default 3). Each test exits 0 when it passes and 1 with the reason when it does not.
import {execFileSync, spawn, spawnSync} from 'node:child_process';
import {copyFileSync, existsSync, mkdtempSync, readFileSync, rmSync, statSync, symlinkSync, writeFileSync} from 'node:fs';
import {tmpdir} from 'node:os';
import {dirname, join, resolve} from 'node:path';
import {fileURLToPath} from 'node:url';
import {gunzipSync, gzipSync} from 'node:zlib';

import {chromium} from 'playwright-core';
import puppeteer from 'puppeteer-core';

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
// A map layer's file (the anatomy, thresholded), which the page reads under data/ and the native
// renderer from `scratch`.
if (existsSync(anat)) copyFileSync(anat, join(scratch, 'map.nii.gz'));
const nativePath = (key, value) => (key === 'overlay' ? value.replace(/^data\//, scratch + '/') : value);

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

async function browser({webgl = false} = {}) {
  // As the machine's notes say: no sandbox as root, no background networking on a closed network.
  // WebGL2 comes from SwiftShader, Chromium's CPU rasterizer; without it, no GPU at all.
  const graphics = webgl ? ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'] : ['--disable-gpu'];
  return chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', ...graphics, '--disable-quic', '--no-first-run',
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

// The canvas's RGBA bytes. They cross as one base64 string: as an array of numbers, JSON took ~5 s
// per picture here.
const canvasPixels = async (page) => Buffer.from(await page.evaluate(() => {
  const c = document.getElementById('view');
  const bytes = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let text = '';
  for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(text);
}), 'base64');

// Largest channel difference between the canvas and a PNG in `scratch`, decoded by the browser
// (handed over as bytes: a page opened from a file may not read another file's pixels).
const differenceFromPng = (page, name) => page.evaluate(async (png) => {
  const img = await createImageBitmap(new Blob([Uint8Array.from(atob(png), (c) => c.charCodeAt(0))]));
  const c = document.getElementById('view');
  if (img.width !== c.width || img.height !== c.height) return {size: `${img.width}x${img.height} vs ${c.width}x${c.height}`};
  const ref = new OffscreenCanvas(img.width, img.height).getContext('2d');
  ref.drawImage(img, 0, 0);
  const a = ref.getImageData(0, 0, img.width, img.height).data;
  const b = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let max = 0, over = 0, lit = 0, warm = 0, sum = 0;
  const histogram = new Array(256).fill(0);  // of |difference| per colour channel
  for (let i = 0; i < a.length; i += 4) {
    let d = 0;
    for (let k = 0; k < 3; ++k) {
      const dk = Math.abs(a[i + k] - b[i + k]);
      d = Math.max(d, dk);
      sum += dk;
      ++histogram[dk];
    }
    max = Math.max(max, d);
    if (d > 2) ++over;
    if (a[i] + a[i + 1] + a[i + 2] > 30) ++lit;
    if (a[i] > a[i + 1] + 40 && a[i] > a[i + 2] + 40) ++warm;  // activation's colours
  }
  const channels = (a.length / 4) * 3;
  let p999 = 0;
  for (let seen = 0; p999 < 255 && (seen += histogram[p999]) < 0.999 * channels;) ++p999;
  return {max, over, lit, warm, mean: sum / channels, p999};
}, readFileSync(join(scratch, name)).toString('base64'));

function nativeRender(name, words, renderer = 'fast') {
  execFileSync(boldray, ['render', '--anat', anat, '--func', func, '--renderer', renderer,
    '--size', '512x512', ...words, '-o', join(scratch, name)], {stdio: 'inherit'});
}

// Each with the lit pixels its native picture has at least (so that a blank page cannot pass).
const views = [
  {view: {mode: 'combined', time: 60, azimuth: 135, elevation: 25}, lit: 50000},
  {view: {mode: 'structural', time: 60, azimuth: -60, elevation: 10, zoom: 1.4}, lit: 100000},
  {view: {mode: 'functional', time: 61, azimuth: 30, elevation: -20}, lit: 1000},
  // Any picture option is a URL key of its own name, given to the engine as the CLI's word.
  // With a map layer over both (WebAssembly and WebGL2 against the native renderers).
  {view: {mode: 'combined', time: 61, azimuth: 200, elevation: 35, threshold: 3, sign: 'positive',
    'func-cmap': 'red', opacity: 0.05, clip: '1,0,0,10',
    overlay: 'data/map.nii.gz:cmap=viridis,threshold=150,opacity=0.3'}, lit: 60000},
];

// Opens each of `views` (with `extra` URL keys), draws it natively with `renderer`, and hands
// the page and their difference to `check` after the checks every comparison shares.
async function compareViews(b, server, extra, renderer, check) {
  for (const [i, {view: v, lit}] of views.entries()) {
    const query = new URLSearchParams([...Object.entries(v).map(([k, x]) => [k, String(x)]), ...extra]);
    const page = await openPage(b, server.url + '?' + query);
    nativeRender(`${renderer}${i}.png`, Object.entries(v).flatMap(([k, x]) => [`--${k}`, nativePath(k, String(x))]), renderer);
    const d = await differenceFromPng(page, `${renderer}${i}.png`);
    if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
    if (d.lit < lit) fail(`the native picture shows too little (${d.lit} lit pixels, expected ${lit}+): a test that cannot fail`);
    await check(page, v, d, i);
    await page.context().close();
  }
}

async function parity(isolated) {
  const server = await serve({isolated});
  const b = await browser();
  try {
    await compareViews(b, server, [], 'fast', async (page, v, d, i) => {
      const threads = await page.evaluate(() => document.getElementById('version').textContent);
      const coi = await page.evaluate(() => self.crossOriginIsolated);
      const stages = await page.evaluate(() => window.boldray.progressStages);
      if (!stages.some((t) => t.startsWith('Downloading')) || !stages.some((t) => t.startsWith('Preparing: ')))
        fail(`the progress bar did not show the download and the engine's stages: ${JSON.stringify(stages)}`);
      if (i === 0) console.log('progress:', stages.join(' | '));
      if (coi !== isolated) fail(`crossOriginIsolated is ${coi}, expected ${isolated}`);
      if (isolated === /· 1 thread$/.test(threads)) fail(`the page runs ${threads} (isolated: ${isolated})`);
      console.log(`${v.mode} az ${v.azimuth}: ${threads}; max difference ${d.max}/255, ${d.over} pixels over 2, ${d.lit} lit`);
      if (d.max > 2) fail(`${v.mode}: the WASM picture differs from the native fast renderer by ${d.max}/255 (bound 2)`);
    });
  } finally {
    await b.close();
    server.stop();
  }
}

// The GPU backend's parity bounds (tests/render/gpu_vs_reference_test.cpp) against the native
// reference renderer: mean |difference| at most 0.25/255 and 99.9 % of the channels within 2/255.
async function webglParity() {
  const server = await serve();
  const b = await browser({webgl: true});
  try {
    await compareViews(b, server, [['renderer', 'webgl']], 'reference', async (page, v, d) => {
      const backend = await page.evaluate(() => window.boldray.backend);
      if (backend !== 'webgl') fail(`the page drew with ${backend}: ${await page.evaluate(() => window.boldray.error)}`);
      const gpu = await page.textContent('#fps');
      console.log(`${v.mode} az ${v.azimuth}: ${gpu}; mean ${d.mean.toFixed(3)}/255, 99.9% ${d.p999}/255, max ${d.max}/255, ${d.lit} lit`);
      if (d.mean > 0.25 || d.p999 > 2) fail(`${v.mode}: WebGL2 against the reference: mean ${d.mean}/255, 99.9% ${d.p999}/255 (bounds 0.25, 2)`);
    });
  } finally {
    await b.close();
    server.stop();
  }
}

// A run of real SNR with its events.tsv in the URL (events=): the page fits the model in
// WebAssembly and shows its map, as `boldray render --glm` draws it; playing shows time points.
async function modelFit() {
  const run = join(scratch, 'realistic');
  execFileSync(boldray, ['synth', '--realistic', '--out', run], {stdio: 'inherit'});
  const view = {azimuth: 250, elevation: 30};
  execFileSync(boldray, ['render', '--anat', join(run, 'anat.nii.gz'), '--func', join(run, 'func.nii.gz'),
    '--events', join(run, 'events.tsv'), '--glm', '--renderer', 'fast', '--size', '512x512',
    ...Object.entries(view).flatMap(([k, x]) => [`--${k}`, String(x)]), '-o', join(scratch, 'model.png')],
  {stdio: 'inherit'});
  const server = await serve();
  const b = await browser();
  try {
    const query = new URLSearchParams({anat: 'data/realistic/anat.nii.gz', func: 'data/realistic/func.nii.gz',
      events: 'data/realistic/events.tsv', ...Object.fromEntries(Object.entries(view).map(([k, x]) => [k, String(x)]))});
    const page = await openPage(b, server.url + '?' + query);
    const time = await page.evaluate(() => window.boldray.state.time);
    const shown = await page.textContent('#time-out');
    console.log(`time ${time}: ${shown}`);
    if (time !== -1 || !/model's map \(model: contrast motor/.test(shown)) fail('the page does not show the model\'s map');
    const d = await differenceFromPng(page, 'model.png');
    console.log(`the model's map: max difference ${d.max}/255, ${d.over} pixels over 2, ${d.warm} warm pixels`);
    if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
    if (d.warm < 20) fail(`the native picture shows too little of the map (${d.warm} warm pixels): a test that cannot fail`);
    if (d.max > 2) fail(`the page's model differs from render --glm's by ${d.max}/255 (bound 2)`);
    const frames = await page.evaluate(() => window.boldray.frames);
    await page.click('#play');
    await page.waitForFunction((n) => window.boldray.frames > n && window.boldray.state.time >= 0, frames,
      {timeout: 60000});
    await page.click('#play');
    console.log(`playing: ${await page.textContent('#time-out')}`);
    // `boldray export --glm`: the file carries the events and fits the model when opened.
    const html = join(scratch, 'model.html');
    execFileSync(boldray, ['export', '--anat', join(run, 'anat.nii.gz'), '--func', join(run, 'func.nii.gz'),
      '--events', join(run, 'events.tsv'), '--glm', '--size', '512x512',
      ...Object.entries(view).flatMap(([k, x]) => [`--${k}`, String(x)]), '-o', html],
    {stdio: 'inherit', env: {...process.env, BOLDRAY_WEB_SITE: site}});
    const file = await (await b.newContext({viewport: {width: 1000, height: 700}})).newPage();
    await file.goto('file://' + html);
    await waitIdle(file, 0);
    const e = await differenceFromPng(file, 'model.png');
    console.log(`export --glm: max difference ${e.max}/255, ${e.warm} warm pixels`);
    if (e.size || e.max > 2) fail(`the exported model differs from render --glm's (${e.size || e.max + '/255'})`);
  } finally {
    await b.close();
    server.stop();
  }
}

// A live run (`serve --follow DIR`): volumes renamed into the folder one at a time while the
// page follows; it takes each in (realigned, the model updated, in WebAssembly) and ends with the
// picture `render --follow` draws of the same volumes.
async function live() {
  const made = join(scratch, 'made'), followed = join(scratch, 'followed');
  const volumes = 45;
  execFileSync(boldray, ['synth', '--live', made, '--volumes', String(volumes), '--pace', '0', '--bold', '3',
    '--motion', '0.5', '--seed', '4'], {stdio: 'inherit'});
  const view = {azimuth: 250, elevation: 30};
  const viewWords = Object.entries(view).flatMap(([k, x]) => [`--${k}`, String(x)]);
  execFileSync(boldray, ['render', '--follow', made, '--events', join(made, 'events.tsv'), '--follow-timeout', '0.5',
    '--renderer', 'fast', '--size', '512x512', ...viewWords, '-o', join(scratch, 'live.png')], {stdio: 'inherit'});
  execFileSync('mkdir', ['-p', followed]);
  for (const name of ['anat.nii.gz', 'events.tsv']) copyFileSync(join(made, name), join(followed, name));
  const child = spawn(process.execPath, [join(here, '..', 'serve.mjs'), '--root', site, '--port', '0',
    '--follow', followed], {stdio: ['ignore', 'pipe', 'inherit']});
  const url = await new Promise((resolveUrl, reject) => {
    child.stdout.on('data', (chunk) => {
      const m = /on (http:\/\/[^/]+\/)/.exec(String(chunk));
      if (m) resolveUrl(m[1]);
    });
    child.on('exit', (code) => reject(new Error(`serve.mjs exited with ${code}`)));
  });
  const b = await browser();
  try {
    const context = await b.newContext({viewport: {width: 1000, height: 700}});
    const page = await context.newPage();
    page.on('pageerror', (e) => console.log('page error:', e.message));
    await page.goto(url + '?' + new URLSearchParams(Object.fromEntries(Object.entries(view).map(([k, x]) => [k, String(x)]))));
    await page.waitForFunction(() => window.boldray.loaded || window.boldray.error, null, {timeout: 120000});
    const error = await page.evaluate(() => window.boldray.error);
    if (error) fail(`the live page did not start: ${error}`);
    // The scanner: each volume written under a hidden name and renamed, 50 ms apart.
    for (let t = 0; t < volumes; ++t) {
      const name = `vol-${String(t).padStart(5, '0')}.nii`;
      copyFileSync(join(made, name), join(followed, '.' + name + '.part'));
      execFileSync('mv', [join(followed, '.' + name + '.part'), join(followed, name)]);
      await new Promise((r) => setTimeout(r, 50));
    }
    await page.waitForFunction((n) => window.boldray.live && window.boldray.live.volumes === n && window.boldray.idle,
      volumes, {timeout: 120000});
    const state = await page.evaluate(() => ({live: window.boldray.live, badge: document.getElementById('live').textContent}));
    console.log(`the page: ${state.badge}; ${state.live.model}`);
    if (!/^LIVE · 45 volumes/.test(state.badge)) fail(`the live badge says '${state.badge}'`);
    if (!/contrast motor/.test(state.live.model)) fail(`the page shows no model: '${state.live.model}'`);
    const d = await differenceFromPng(page, 'live.png');
    console.log(`against render --follow: max difference ${d.max}/255, ${d.over} pixels over 2, ${d.warm} warm pixels`);
    if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
    if (d.warm < 20) fail(`the native picture shows too little of the map (${d.warm} warm pixels): a test that cannot fail`);
    if (d.max > 2) fail(`the page's live picture differs from render --follow's by ${d.max}/255 (bound 2)`);
  } finally {
    await b.close();
    child.kill();
  }
}

// Overlay layers in the URL (overlay=): a map and mricron's AAL outline (its .lut fetched beside
// it), drawn in WebAssembly as `boldray render --overlay` draws them natively; the layer list
// shows them and removes one.
async function layers() {
  const aal = '/usr/share/mricron/templates/aal.nii';
  if (!existsSync(aal + '.gz')) fail('mricron-data is not installed (install-deps.sh --test installs it)');
  for (const ext of ['.gz', '.lut', '.txt']) copyFileSync(aal + ext, join(scratch, 'aal.nii' + ext));
  const mapKeys = 'cmap=viridis,threshold=150,opacity=0.3';
  const labelKeys = 'labels=Precentral_L,Precentral_R,outline,opacity=0.5';
  const view = {mode: 'combined', time: 60, azimuth: 250, elevation: 30};
  const words = Object.entries(view).flatMap(([k, x]) => [`--${k}`, String(x)]);
  nativeRender('layers.png', [...words, '--overlay', join(scratch, 'map.nii.gz') + ':' + mapKeys,
    '--overlay', join(scratch, 'aal.nii.gz') + ':' + labelKeys]);
  nativeRender('no-layers.png', words);
  const server = await serve();
  const b = await browser();
  try {
    const query = new URLSearchParams([...Object.entries(view).map(([k, x]) => [k, String(x)]),
      ['overlay', 'data/map.nii.gz:' + mapKeys], ['overlay', 'data/aal.nii.gz:' + labelKeys]]);
    const page = await openPage(b, server.url + '?' + query);
    const d = await differenceFromPng(page, 'layers.png');
    const bare = await differenceFromPng(page, 'no-layers.png');
    console.log(`layers: max difference ${d.max}/255 (${d.over} pixels over 2); from the picture without them ${bare.max}/255 (${bare.over} pixels)`);
    if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
    if (bare.over < 2000) fail(`the layers change only ${bare.over} pixels: a test that cannot fail`);
    if (d.max > 2) fail(`the page's layers differ from render --overlay's by ${d.max}/255 (bound 2)`);
    const rows = await page.$$eval('#layer-list .layer', (r) => r.map((x) => x.textContent));
    if (rows.length !== 2) fail(`the layer list shows ${rows.length} layers: ${rows}`);
    // Hidden, a layer keeps its place and keys and is not drawn (the URL says which: hide=).
    const toggleBoth = async () => {
      const before = await page.evaluate(() => window.boldray.frames);
      for (const n of [1, 2]) await page.click(`#layer-list .layer:nth-child(${n}) input[type=checkbox]`);
      await waitIdle(page, before);
    };
    await toggleBoth();
    const hidden = await differenceFromPng(page, 'no-layers.png');
    console.log(`both layers hidden: max difference from the picture without them ${hidden.max}/255`);
    if (hidden.max > 2) fail(`with both layers hidden the page differs from the picture without them by ${hidden.max}/255`);
    await page.waitForFunction(() => new URLSearchParams(location.search).get('hide') === '1,2');
    if ((await page.evaluate(() => window.boldray.state.overlay)).length !== 2) fail('hiding the layers removed them');
    await toggleBoth();
    const shownAgain = await differenceFromPng(page, 'layers.png');
    if (shownAgain.max > 2) fail(`shown again, the layers differ from render --overlay's by ${shownAgain.max}/255`);
    await page.waitForFunction(() => !new URLSearchParams(location.search).has('hide'));
    const frames = await page.evaluate(() => window.boldray.frames);
    await page.click('#layer-list .layer:nth-child(2) button[title="Remove the layer"]');
    await waitIdle(page, frames);
    const left = await page.evaluate(() => window.boldray.state.overlay);
    if (left.length !== 1 || !left[0].startsWith('data/map.nii.gz')) fail(`after removing the outline: ${left}`);
    await page.waitForFunction(() => new URLSearchParams(location.search).getAll('overlay').length === 1);
    // Scene files: the page's ?scene= draws what `render --scene` draws, and the page's Save scene
    // is a scene `render --scene` draws the page's picture from.
    const sceneOptions = {...Object.fromEntries(Object.entries(view).map(([k, x]) => [k, String(x)])),
      overlay: ['data/map.nii.gz:' + mapKeys]};
    const writeScene = (name, options) => writeFileSync(join(scratch, name), JSON.stringify({boldray: 'scene', version: 1,
      options: {...options, overlay: options.overlay.map((o) => nativePath('overlay', o))}}));
    writeFileSync(join(scratch, 'scene.json'), JSON.stringify({boldray: 'scene', version: 1, options: sceneOptions}));
    writeScene('scene-native.json', sceneOptions);
    nativeRender('scene.png', ['--scene', join(scratch, 'scene-native.json')]);
    const fromScene = await openPage(b, server.url + '?scene=data/scene.json');
    const s = await differenceFromPng(fromScene, 'scene.png');
    const sceneBare = await differenceFromPng(fromScene, 'no-layers.png');
    console.log(`?scene=: max difference from render --scene ${s.max}/255`);
    if (s.size || s.max > 2) fail(`the page's ?scene= differs from render --scene's (${s.size || s.max + '/255'})`);
    if (sceneBare.over < 2000) fail(`?scene= drew no layer (${sceneBare.over} pixels from the bare picture)`);
    const [download] = await Promise.all([fromScene.waitForEvent('download'), fromScene.click('#save-scene')]);
    const saved = JSON.parse(readFileSync(await download.path(), 'utf8'));
    if (saved.boldray !== 'scene' || saved.options.azimuth !== '250' || saved.options.overlay.length !== 1)
      fail(`the page's saved scene: ${JSON.stringify(saved)}`);
    writeScene('saved-native.json', saved.options);
    nativeRender('saved.png', ['--scene', join(scratch, 'saved-native.json')]);
    const fromSaved = await differenceFromPng(fromScene, 'saved.png');
    console.log(`Save scene: render --scene of it differs by ${fromSaved.max}/255`);
    if (fromSaved.size || fromSaved.max > 2) fail(`render --scene of the page's saved scene differs (${fromSaved.size || fromSaved.max + '/255'})`);
    await fromScene.context().close();
    // `boldray export --overlay`: the file carries the layers' files (and the atlas's tables).
    const html = join(scratch, 'layers.html');
    execFileSync(boldray, ['export', '--anat', anat, '--func', func, '--size', '512x512', ...words,
      '--overlay', join(scratch, 'map.nii.gz') + ':' + mapKeys, '--overlay', join(scratch, 'aal.nii.gz') + ':' + labelKeys,
      '-o', html], {stdio: 'inherit', env: {...process.env, BOLDRAY_WEB_SITE: site}});
    const file = await (await b.newContext({viewport: {width: 1000, height: 700}})).newPage();
    await file.goto('file://' + html);
    await waitIdle(file, 0);
    const e = await differenceFromPng(file, 'layers.png');
    console.log(`export --overlay: max difference ${e.max}/255`);
    if (e.size || e.max > 2) fail(`the exported layers differ from render --overlay's (${e.size || e.max + '/255'})`);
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

// Not a test: the page's ?bench=1 with the CPU (and WebGL2 on SwiftShader, fewer frames: a CPU
// rasterizer), beside the native bench of the same data at its best SIMD target and at SSE4 (the
// same 128-bit width as WASM SIMD128), all measured in this run.
async function bench() {
  const server = await serve();
  symlinkSync(join(site, 'data/default'), join(scratch, 'dataset1'));
  const pageBench = async (renderer, runs) => {
    const b = await browser({webgl: renderer === 'webgl'});
    try {
      const page = await b.newPage();
      // The native bench's view: the default framing from 20° up, at the most active time point.
      await page.goto(server.url + `?bench=1&elevation=20&size=512&renderer=${renderer}&runs=${runs}`);
      await page.waitForFunction(() => window.boldray.bench || window.boldray.error, null, {timeout: 900000});
      return await page.evaluate(() => window.boldray.bench || {error: window.boldray.error});
    } finally {
      await b.close();
    }
  };
  const nativeBench = (simd) => {
    const env = {...process.env};
    if (simd) env.BOLDRAY_SIMD = simd;
    const n = JSON.parse(execFileSync(boldray, ['bench', '--frames-only', '--dataset', '1', '--runs', '1',
      '--frames', '20', '--json', '--data', scratch], {encoding: 'utf8', env}));
    const fps = {};
    // The page's own configuration: time points preloaded (no difference volumes), activity
    // from the time point's activity volume, step 1, a still camera, and playback that re-casts
    // only the tiles activity reaches (the page's fast renderer does, as native's by default).
    for (const c of n.dataset1.conditions)
      if (c.step === 1 && c.storage === 'preload' && !c.rotating && !c.difference_volumes &&
          !c.activity_per_sample && c.incremental === c.column.endsWith(' all')) fps[c.column] = c.fps;
    return {simd: n.simd_target, threads: n.threads, fps};
  };
  // Page and native in turn, round after round, each ratio from one round: a shared machine's
  // slow minutes then fall on both sides of a ratio, and the median of the rounds is reported.
  const rounds = Math.max(1, Number(option('--rounds', '3')));
  const median = (xs) => [...xs].sort((x, y) => x - y)[Math.floor(xs.length / 2)];
  try {
    const webgl = await pageBench('webgl', 3);
    const measured = [];
    for (let r = 0; r < rounds; ++r)
      measured.push({cpu: await pageBench('cpu', 15), native: {best: nativeBench(''), sse4: nativeBench('sse4')}});
    const pairs = [['structural', 'singleTimePoint', 'structural'], ['functional', 'singleTimePoint', 'functional single'],
      ['functional', 'playback', 'functional all'], ['combined', 'singleTimePoint', 'combined single'],
      ['combined', 'playback', 'combined all']];
    const table = pairs.map(([mode, kind, column]) => {
      const wasm = measured.map((m) => m.cpu.modes[mode][kind].fps);
      const best = measured.map((m) => m.native.best.fps[column]);
      const sse4 = measured.map((m) => m.native.sse4.fps[column]);
      const ratios = wasm.map((w, i) => w / best[i]), ratiosSse4 = wasm.map((w, i) => w / sse4[i]);
      return {mode, kind, wasmFps: median(wasm), nativeFps: median(best), nativeSse4Fps: median(sse4),
        ratio: median(ratios), ratioSse4: median(ratiosSse4), ratios, ratiosSse4,
        webglFps: webgl.modes ? webgl.modes[mode][kind].fps : null};
    });
    console.log(JSON.stringify({table, rounds: measured, webgl}, null, 1));
  } finally {
    server.stop();
  }
}

// `boldray export`'s one file, opened from disk with the network off: the same picture as the
// native renderer, the viewer working (playback), its size within the data and the engine (the
// single-thread wasm and js it embeds) + 1 MB (the page's scripts and the bytes the page must
// escape), and text
// from the files (a header's description, a file's name) shown as text.
async function exported() {
  const view = {mode: 'combined', time: 60, azimuth: 135, elevation: 25};
  // The baseline from an events file, which goes into the page beside the two images.
  const events = join(scratch, 'task_events.tsv');
  writeFileSync(events, 'onset\tduration\ttrial_type\n30\t30\tleft\n90\t30\tright\n150\t30\tleft\n');
  const words = [...Object.entries(view).flatMap(([k, x]) => [`--${k}`, String(x)]), '--events', events];
  const html = join(scratch, 'view.html');
  execFileSync(boldray, ['export', '--anat', anat, '--func', func, ...words, '--size', '512x512', '-o', html],
    {stdio: 'inherit', env: {...process.env, BOLDRAY_WEB_SITE: site}});
  // (A fixed 3 MB over the data until the engine's live runs took it 50 kB past.)
  const engineBytes = statSync(join(site, 'wasm-st/boldray.wasm')).size + statSync(join(site, 'wasm-st/boldray.js')).size;
  const bound = statSync(anat).size + statSync(func).size + engineBytes + 1e6;
  console.log(`view.html: ${(statSync(html).size / 1e6).toFixed(2)} MB (bound ${(bound / 1e6).toFixed(2)} MB: ` +
    `data, engine ${(engineBytes / 1e6).toFixed(2)} MB, + 1 MB)`);
  if (statSync(html).size > bound) fail('the exported file is larger than its data and engine + 1 MB');
  const big = join(scratch, 'big.html');
  const refused = spawnSync(boldray, ['export', '--anat', anat, '--func', func, '--max-size', '5', '-o', big],
    {encoding: 'utf8', env: {...process.env, BOLDRAY_WEB_SITE: site}});
  console.log('--max-size 5:', refused.stderr.trim());
  // The size it names is the page's: view.html's, less the events file and the view's words.
  const named = /would be (\d+\.\d) MB, more than --max-size 5\.0 MB/.exec(refused.stderr);
  if (refused.status === 0 || existsSync(big) || !named || Math.abs(+named[1] - statSync(html).size / 1e6) > 0.1)
    fail('--max-size did not refuse a larger page, saying its size');
  nativeRender('export.png', words);
  const b = await browser();
  const requests = [];
  // The file in a browser without a network: any request but for the file itself is refused.
  const openFile = async (path) => {
    const context = await b.newContext({viewport: {width: 1000, height: 700}, offline: true});
    await context.route('**/*', (route) => {
      if (route.request().url().startsWith('file:')) return route.continue();
      requests.push(route.request().url());
      return route.abort();
    });
    const page = await context.newPage();
    page.on('pageerror', (e) => console.log('page error:', e.message));
    await page.goto('file://' + path);
    await waitIdle(page, 0);
    return page;
  };
  try {
    const page = await openFile(html);
    const first = await page.evaluate(() => window.boldray.firstFrameMs);
    console.log(`first picture ${first.toFixed(0)} ms after the file was opened`);
    const d = await differenceFromPng(page, 'export.png');
    if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
    if (d.lit < 50000) fail(`the native picture shows too little (${d.lit} lit pixels)`);
    console.log(`max difference ${d.max}/255, ${d.over} pixels over 2, ${d.lit} lit`);
    if (d.max > 2) fail(`the exported page's picture differs from the native renderer by ${d.max}/255 (bound 2)`);
    const frames = await page.evaluate(() => window.boldray.frames);
    await page.click('#play');
    await page.waitForFunction((n) => window.boldray.frames > n + 2 && window.boldray.state.time !== 60, frames,
      {timeout: 60000});
    const time = await page.evaluate(() => window.boldray.state.time);
    console.log(`playing: time point ${time}`);
    await page.click('#play');  // pause
    // The controls work in the file as on the site: a drag rotates, the mode and threshold redraw.
    const changes = [];
    for (const act of [
      async () => { await page.mouse.move(300, 300); await page.mouse.down(); await page.mouse.move(380, 300, {steps: 4}); await page.mouse.up(); },
      () => page.selectOption('#mode', 'functional'),
      async () => { await page.fill('#threshold', '4'); await page.press('#threshold', 'Enter'); },
      // A control made from the option table ("More options"), not written into the page.
      async () => { await page.click('#more-options summary'); await page.selectOption('#sign', 'negative'); },
    ]) {
      await waitIdle(page, 0);
      const before = await canvasPixels(page);
      const frames = await page.evaluate(() => window.boldray.frames);
      await act();
      await waitIdle(page, frames);
      const after = await canvasPixels(page);
      changes.push(after.filter((x, i) => x !== before[i]).length);
    }
    const state = await page.evaluate(() => window.boldray.state);
    console.log(`drag, mode, threshold, sign: ${changes.join(', ')} channel values changed; azimuth ${state.azimuth.toFixed(1)}`);
    if (changes.some((n) => n < 1000) || Math.abs(state.azimuth - 135) < 10 || state.threshold !== 4 ||
        state.sign !== 'negative')
      fail(`a control did not work in the exported page: ${changes}, ${JSON.stringify(state)}`);

    // Markup in a file's name and in its header's description stays text.
    const header = gunzipSync(readFileSync(anat));
    header.fill(0, 148, 228);  // descrip: 80 bytes at 148
    header.write('<script>window.pwned = 2</script>', 148, 'latin1');
    const hostile = join(scratch, 'T1w <img src=x onerror="window.pwned = 1">.nii.gz');
    writeFileSync(hostile, gzipSync(header));
    const hostileHtml = join(scratch, 'hostile.html');
    execFileSync(boldray, ['export', '--anat', hostile, '--func', func, '--size', '128x128', '-o', hostileHtml],
      {stdio: 'inherit', env: {...process.env, BOLDRAY_WEB_SITE: site}});
    const shown = await (await openFile(hostileHtml)).evaluate(() => ({
      pwned: window.pwned, title: document.title, files: document.getElementById('files').textContent,
      images: document.querySelectorAll('img').length, scripts: document.scripts.length}));
    console.log('hostile names:', JSON.stringify(shown));
    if (shown.pwned !== undefined) fail('markup from a file ran in the page');
    if (!shown.title.includes('<img src=x onerror="window.pwned = 1">') ||
        !shown.files.includes('<img src=x') || !shown.files.includes('<script>window.pwned = 2</script>'))
      fail(`the file's name and description are not shown as text: ${JSON.stringify(shown)}`);
    if (shown.images !== 0 || shown.scripts !== 6) fail(`elements were made from a file's text: ${JSON.stringify(shown)}`);

    // A long run cut down: time points 20..79, every second one; --time follows.
    const shortHtml = join(scratch, 'short.html');
    execFileSync(boldray, ['export', '--anat', anat, '--func', func, '--time', '60', '--time-window', '20:79',
      '--every', '2', '--size', '128x128', '-o', shortHtml], {stdio: 'inherit', env: {...process.env, BOLDRAY_WEB_SITE: site}});
    const short = await (await openFile(shortHtml)).evaluate(() => ({
      timePoints: window.boldray.timePoints, time: window.boldray.state.time, tr: window.boldray.tr}));
    console.log(`--time-window 20:79 --every 2: ${(statSync(shortHtml).size / 1e6).toFixed(2)} MB, ${JSON.stringify(short)}`);
    if (short.timePoints !== 30 || short.time !== 20 || short.tr !== 6)
      fail(`the cut run is not time points 20, 22, .. 78 at TR 6 s shown at 20: ${JSON.stringify(short)}`);
    if (!(statSync(shortHtml).size < statSync(html).size - 3e6)) fail('the cut run did not make a smaller file');
    if (requests.length) fail(`the page asked the network for ${requests.join(', ')}`);
  } finally {
    await b.close();
  }
}

// The same exported file in Debian's Firefox ESR (puppeteer over WebDriver BiDi; Playwright
// drives only its own Firefox build), with every proxy pointing nowhere: the native picture,
// and playback.
async function exportedFirefox() {
  const view = {mode: 'functional', time: 61, azimuth: 30, elevation: -20};
  const words = Object.entries(view).flatMap(([k, x]) => [`--${k}`, String(x)]);
  const html = join(scratch, 'firefox.html');
  execFileSync(boldray, ['export', '--anat', anat, '--func', func, ...words, '--size', '512x512', '-o', html],
    {stdio: 'inherit', env: {...process.env, BOLDRAY_WEB_SITE: site}});
  nativeRender('firefox.png', words);
  const nowhere = {'network.proxy.type': 1, 'network.proxy.no_proxies_on': ''};
  for (const scheme of ['http', 'ssl']) Object.assign(nowhere, {[`network.proxy.${scheme}`]: '127.0.0.1', [`network.proxy.${scheme}_port`]: 9});
  const b = await puppeteer.launch({browser: 'firefox', executablePath: '/usr/bin/firefox-esr', headless: true,
    extraPrefsFirefox: nowhere});
  try {
    const page = await b.newPage();
    page.on('pageerror', (e) => console.log('page error:', e.message));
    await page.goto('file://' + html);
    await page.waitForFunction(() => window.boldray && ((window.boldray.frames > 0 && window.boldray.idle) ||
      window.boldray.error), {timeout: 120000});
    const status = await page.evaluate(() => ({first: window.boldray.firstFrameMs, error: window.boldray.error,
      agent: navigator.userAgent}));
    if (status.error) fail(`Firefox: ${status.error}`);
    console.log(`${status.agent}: first picture ${status.first.toFixed(0)} ms after the file was opened`);
    const d = await differenceFromPng(page, 'firefox.png');
    if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
    if (d.lit < 1000) fail(`the native picture shows too little (${d.lit} lit pixels)`);
    console.log(`Firefox: max difference ${d.max}/255, ${d.lit} lit`);
    if (d.max > 2) fail(`Firefox's picture differs from the native renderer by ${d.max}/255 (bound 2)`);
    await page.click('#play');
    await page.waitForFunction(() => window.boldray.state.time !== 61, {timeout: 60000});
    console.log(`Firefox playing: time point ${await page.evaluate(() => window.boldray.state.time)}`);
  } finally {
    await b.close();
  }
}

// Python's show_interactive in a notebook (nbformat), exported with Debian's nbconvert: the
// notebook's HTML, opened from disk offline, draws the native renderer's picture in its output.
async function notebook() {
  const view = {mode: 'combined', time: 60, azimuth: 135, elevation: 25};
  const words = Object.entries(view).flatMap(([k, x]) => [`--${k}`, String(x)]);
  const ipynb = join(scratch, 'notebook.ipynb');
  const script = `
import sys, boldray, nbformat
study = boldray.Study(sys.argv[1], sys.argv[2])
shown = study.show_interactive(mode="combined", time=60, azimuth=135, elevation=25)
cell = nbformat.v4.new_code_cell('study.show_interactive(mode="combined", time=60, azimuth=135, elevation=25)')
cell.outputs = [nbformat.v4.new_output("display_data", data={"text/html": shown._repr_html_()})]
notebook = nbformat.v4.new_notebook()
notebook.cells = [cell]
nbformat.write(notebook, sys.argv[3])
`;
  const env = {...process.env, BOLDRAY_WEB_SITE: site, PYTHONPATH: resolve(dirname(boldray), '..', 'python')};
  execFileSync('/usr/bin/python3', ['-c', script, anat, func, ipynb], {stdio: 'inherit', env});
  execFileSync('/usr/bin/python3', ['-m', 'nbconvert', '--to', 'html', ipynb], {stdio: 'inherit', env});
  const html = join(scratch, 'notebook.html');
  console.log(`notebook.html: ${(statSync(html).size / 1e6).toFixed(2)} MB`);
  nativeRender('notebook.png', words);
  const b = await browser();
  try {
    const context = await b.newContext({viewport: {width: 1200, height: 900}, offline: true});
    const page = await context.newPage();
    page.on('pageerror', (e) => console.log('page error:', e.message));
    await page.goto('file://' + html);
    await page.waitForFunction(() => document.querySelector('iframe'), null, {timeout: 60000});
    const frame = await (await page.$('iframe')).contentFrame();
    await frame.waitForFunction(() => window.boldray, null, {timeout: 60000});
    await waitIdle(frame, 0);
    const d = await differenceFromPng(frame, 'notebook.png');
    if (d.size) fail(`canvas and native picture differ in size: ${d.size}`);
    if (d.lit < 50000) fail(`the native picture shows too little (${d.lit} lit pixels)`);
    console.log(`the notebook's viewer: max difference ${d.max}/255, ${d.lit} lit`);
    if (d.max > 2) fail(`the notebook's picture differs from the native renderer by ${d.max}/255 (bound 2)`);
  } finally {
    await b.close();
  }
}

const cases = {
  parity: () => parity(true), 'parity-single-thread': () => parity(false), 'webgl-parity': webglParity,
  'bad-file': badFile, model: modelFit, live, layers, touch, bench, export: exported, 'export-firefox': exportedFirefox, notebook,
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
