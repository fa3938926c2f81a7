// The engine's thread: loads boldray.wasm (with pthreads where the page is cross-origin
// isolated, else the single-thread build), holds one study, and answers the page's messages:
//   {type: 'load', id, anat: {name, bytes}, func: {name, bytes} | null, words (load options),
//    picture: [...words] (the first frame's, for its default time point)}
//   {type: 'render', id, picture: [...words], backend: 'cpu' | 'webgl',
//    spare: an ArrayBuffer for the pixels, or null}
//   {type: 'follow', id, anat: {name, bytes}, events: {name, bytes}, words}: a live run, whose
//    volumes come as {type: 'volume', id, name, bytes} (answered {type: 'grew', ...})
// with {type: 'loaded' | 'frame' | 'error', id, ...}. A load that fails keeps the study shown.
'use strict';

let engine = null;  // the Emscripten module
let study = null;
let studyFolder = null;
let loads = 0;
let webgl = null;  // Emscripten's handle of the WebGL2 context the GPU backend draws in

// A WebGL2 context of the worker's own (an OffscreenCanvas), made current for the GPU backend.
// It renders into a float framebuffer (EXT_color_buffer_float) and reads the frame back.
function useWebGl() {
  if (webgl) return engine.GL.makeContextCurrent(webgl);
  const context = new OffscreenCanvas(1, 1).getContext('webgl2', {
    alpha: true, antialias: false, depth: false, stencil: false, premultipliedAlpha: false,
    preserveDrawingBuffer: false, powerPreference: 'high-performance'});
  if (!context) throw new Error('renderer=webgl: this browser gives no WebGL2 context (use renderer=cpu)');
  if (!context.getExtension('EXT_color_buffer_float'))
    throw new Error('renderer=webgl: WebGL2 here cannot render to float textures (EXT_color_buffer_float)');
  webgl = engine.GL.registerContext(context, {majorVersion: 2, minorVersion: 0, enableExtensionsByDefault: true});
  engine.GL.makeContextCurrent(webgl);
  const info = context.getExtension('WEBGL_debug_renderer_info');
  self.webglRenderer = info ? context.getParameter(info.UNMASKED_RENDERER_WEBGL) : context.getParameter(context.RENDERER);
}

function words(list) {
  const v = new engine.Words();
  for (const w of list) v.push_back(String(w));
  return v;
}

function withWords(lists, f) {
  const vs = lists.map(words);
  try {
    return f(...vs);
  } finally {
    for (const v of vs) v.delete();
  }
}

// `wasmBinary`: an exported page's engine, whose boldray.js came in this worker's own script.
async function start(threads, wasmBinary) {
  const output = {print: (text) => console.log(text), printErr: (text) => console.warn(text)};
  if (wasmBinary) {
    engine = await self.createBoldray({...output, wasmBinary});
  } else {
    const folder = threads ? 'wasm-mt/' : 'wasm-st/';
    const base = new URL('./' + folder, self.location.href).href;
    importScripts(base + 'boldray.js');
    engine = await self.createBoldray({
      ...output, locateFile: (path) => base + path, mainScriptUrlOrBlob: base + 'boldray.js'});
  }
  postMessage({type: 'ready', version: engine.version(), threads: engine.threads()});
}

function writeInput(folder, input) {
  // The file keeps its own name, so the engine's errors name what the user gave.
  const name = input.name.replace(/[\/\\]/g, '_') || 'input.nii';
  engine.FS.writeFile(folder + '/' + name, new Uint8Array(input.bytes));
  return folder + '/' + name;
}

function removeFolder(folder) {
  if (!folder) return;
  for (const entry of engine.FS.readdir(folder))
    if (entry !== '.' && entry !== '..') engine.FS.unlink(folder + '/' + entry);
  engine.FS.rmdir(folder);
}

function load(m) {
  const folder = '/input' + (++loads);
  engine.FS.mkdir(folder);
  let loaded;
  try {
    const anat = writeInput(folder, m.anat);
    const func = m.func ? writeInput(folder, m.func) : '';
    // Other files the words name (an exported page's events.tsv) sit beside them.
    const extras = new Map((m.extras || []).map((x) => [x.name, writeInput(folder, x)]));
    const words = (m.words || []).map((word) => extras.get(word) || word);
    loaded = withWords([words], (w) => new engine.Study(anat, func, w));
  } catch (e) {
    removeFolder(folder);
    // The user gave a file, not our folder: name the file alone.
    throw new Error(String(e && e.message ? e.message : e).split(folder + '/').join(''));
  }
  if (study) study.delete();
  removeFolder(studyFolder);
  study = loaded;
  studyFolder = folder;
  const defaultTime = withWords([m.picture || []], (p) => study.defaultTime(p));
  postMessage({
    type: 'loaded', id: m.id, timePoints: study.timePoints(), tr: study.repetitionTime(),
    hasFunctional: study.hasFunctional(), statisticalMap: study.statisticalMap(),
    warnings: study.warnings(), description: study.description(), defaultTime,
    model: study.modelSummary() || null,
  });
}

// A live run (docs/live.md): the anatomy and events in a folder of their own, the volumes in
// /live, each written under a temporary name and renamed, as a scanner's export writes them, then
// taken in by the engine (realigned, modelled).
function follow(m) {
  const folder = '/input' + (++loads);
  engine.FS.mkdir(folder);
  const anat = writeInput(folder, m.anat);
  const events = writeInput(folder, m.events);
  engine.FS.mkdir('/live');
  const words = [...(m.words || []), '--events', events];
  if (study) study.delete();
  study = withWords([words], (w) => new engine.Study(anat, '/live', w, true));
  studyFolder = null;
  postMessage({type: 'loaded', id: m.id, timePoints: 0, tr: 0, hasFunctional: false,
    statisticalMap: false, warnings: study.warnings(), description: study.description(),
    defaultTime: 0, model: null});
}

function volume(m) {
  const name = m.name.replace(/[\/\\]/g, '_');
  engine.FS.writeFile('/live/.' + name + '.part', new Uint8Array(m.bytes));
  engine.FS.rename('/live/.' + name + '.part', '/live/' + name);
  const taken = study.takeVolumes();
  const live = JSON.parse(study.liveInfo());
  postMessage({type: 'grew', id: m.id, taken, timePoints: study.timePoints(), tr: study.repetitionTime(),
    hasFunctional: study.hasFunctional(), model: study.modelSummary() || null, live});
}

// An overlay layer's files (its image, a label image's tables), each in a folder of its own
// that lives as long as the worker: the picture's --overlay names the image there.
let layers = 0;
function storeLayer(m) {
  const folder = '/layers/' + (++layers);
  if (layers === 1) engine.FS.mkdir('/layers');
  engine.FS.mkdir(folder);
  const paths = m.files.map((f) => writeInput(folder, f));
  postMessage({type: 'stored', id: m.id, path: paths[0]});
}

function render(m) {
  if (!study) throw new Error('no study is loaded');
  const started = performance.now();
  const backend = m.backend || 'cpu';
  if (backend === 'webgl') useWebGl();
  const view = withWords([m.picture], (p) => study.render(p, backend));
  // A copy, into the page's spare buffer where it fits: the view is reused by the next render.
  const pixels = m.spare && m.spare.byteLength === view.length ? m.spare : new ArrayBuffer(view.length);
  new Uint8Array(pixels).set(view);
  postMessage({
    type: 'frame', id: m.id, width: m.width, height: m.height, pixels,
    renderMs: study.renderMs(), totalMs: performance.now() - started, backend,
    gpu: backend === 'webgl' ? self.webglRenderer : '',
  }, [pixels]);
}

onmessage = async (event) => {
  const m = event.data;
  try {
    if (m.type === 'start') await start(m.threads, m.wasmBinary);
    else if (m.type === 'load') load(m);
    else if (m.type === 'render') render(m);
    else if (m.type === 'layer') storeLayer(m);
    else if (m.type === 'follow') follow(m);
    else if (m.type === 'volume') volume(m);
  } catch (e) {
    // A failed render gives back the buffer it was lent (unless it went out with a frame).
    const spare = m.type === 'render' && m.spare && m.spare.byteLength > 0 ? m.spare : null;
    postMessage({type: 'error', id: m.id, request: m.type, message: e && e.message ? e.message : String(e), spare},
      spare ? [spare] : []);
  }
};
