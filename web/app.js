// The page: its state (mirrored in the URL, so a view can be shared), the controls, mouse and
// touch, and the engine's worker (engine_worker.js), which draws each frame with the same words
// as `boldray render`. One render is in flight at a time; the newest state is drawn next.
'use strict';

const $ = (id) => document.getElementById(id);
const canvas = $('view');
const context2d = canvas.getContext('2d');

const DEFAULT_DATA = {anat: 'data/default/anat.nii.gz', func: 'data/default/func.nii.gz'};
// An exported page (`boldray export`, frontend/web_export.cpp): its engine, files and first view
// are in the page itself, which opens from disk.
const embedded = window.BOLDRAY_EMBEDDED || null;

// The engine's option table (`boldray options --json`, frontend/command_line.h), which
// scripts/web.sh puts before this file as BOLDRAY_OPTIONS. The page keeps the engine's picture
// options by their command-line names: they are its state, its URL keys (?threshold=3&func-cmap=red)
// and the words each frame is drawn with (`boldray render --threshold 3 --func-cmap red` draws
// the same picture). A control whose id is an option's name is that option's; every other option
// gets a control under "More options", made from its row. The backend is the page's own choice.
const OPTION = new Map(BOLDRAY_OPTIONS.map((o) => [o.name, o]));
const PAGE_CHOOSES = new Set(['renderer', 'gpu-memory']);
const PICTURE = BOLDRAY_OPTIONS.filter((o) => o.group === 'picture' && !PAGE_CHOOSES.has(o.name));

// An option's value from its text (a URL's, a word's, a control's): a number, a pair of numbers,
// a flag as true/false, else the text; null when it says nothing or cannot be one.
function parseOption(o, text) {
  if (text === null || text === undefined) return null;
  text = String(text).trim();
  if (o.type === 'flag') return text !== '0' && text !== 'false';
  if (text === '') return null;
  if (o.type === 'number' || o.type === 'integer') return Number.isFinite(+text) ? +text : null;
  if (o.type === 'pair') {
    const v = text.split(',').map(Number);
    return v.length === 2 && v.every(Number.isFinite) ? v : null;
  }
  if (o.type === 'size') return /^\d+$/.test(text) ? `${text}x${text}` : text;
  if (o.type === 'choice') return o.choices.includes(text) ? text : null;
  return text;
}
// The text of a value, as the engine's words and the URL write it.
const formatOption = (v) => (Array.isArray(v) ? v.join(',') : String(v));
const optionDefault = (name) => OPTION.get(name).default;
const defaultValue = (name) => parseOption(OPTION.get(name), optionDefault(name));
const isDefault = (o, v) => v === null || v === false || (o.default !== null && formatOption(v) === o.default);

// What the URL can say; every key is optional. The picture options start at the engine's
// defaults (null where it has none: it decides, e.g. the threshold from the data); mode and time
// null until a study says what it has.
const state = {
  anat: DEFAULT_DATA.anat, func: DEFAULT_DATA.func,
  events: '',  // a run's BIDS events.tsv (a URL): the page fits its model (--glm)
  renderer: 'cpu', speed: 1, loop: true, bench: false,
  hidden: [],  // per overlay layer: true while it is hidden (kept, not drawn); the URL's hide=1,3
};
for (const o of PICTURE) state[o.name] = o.repeated ? [] : defaultValue(o.name);
const squareSize = () => +String(state.size).split('x')[0];

const page = {
  worker: null, ready: false, study: null, loading: false,
  inFlight: false, dirty: false, frames: 0, lastFrameMs: 0, frameTimes: [],
  playing: false, playStartWall: 0, playStartTime: 0, nextId: 1, pending: new Map(),
  spare: null,  // the pixels of the frame last drawn, lent to the worker for the next
  layers: new Map(),  // an overlay layer's source (URL or picked file's name) -> its path in the worker
  loadWords: [],  // an exported page's load options
  extras: [],  // and the files its load words name: {name, bytes}
};
// For tests and the bench: what the page has drawn.
window.boldray = {frames: 0, loaded: false, loading: false, error: '', idle: false, state, bench: null,
  progressStages: []};

// ---- state <-> URL ------------------------------------------------------------------------

// ---- an exported page -----------------------------------------------------------------------

// The bytes of an element web_export.cpp wrote: the page is windows-1252, one character a byte,
// with NUL, CR, '<' and ESC written as ESC and a letter.
function embeddedBytes(id) {
  const text = document.getElementById(id).textContent;
  const byteOf = new Uint8Array(65536);
  const decoder = new TextDecoder('windows-1252');
  for (let b = 0; b < 256; ++b) byteOf[decoder.decode(Uint8Array.of(b)).charCodeAt(0)] = b;
  const escaped = {'0': 0x00, 'r': 0x0d, 'l': 0x3c, 'e': 0x1b};
  const out = new Uint8Array(text.length);
  let n = 0;
  for (let i = 0; i < text.length; ++i) {
    const b = byteOf[text.charCodeAt(i)];
    out[n++] = b === 0x1b ? escaped[text[++i]] : b;
  }
  return out.slice(0, n).buffer;
}

// The words of `boldray render` the page was exported with: its picture options become the
// state; the others (its --renderer) are the page's to choose.
function applyPictureWords(words) {
  for (let i = 0; i < words.length;) {
    const option = OPTION.get(words[i++].slice(2));
    const text = option && option.type === 'flag' ? '1' : words[i++];  // one value, or none
    if (!option || PAGE_CHOOSES.has(option.name) || option.group !== 'picture') continue;
    const v = parseOption(option, text);
    if (option.repeated) state[option.name].push(formatOption(v));
    else state[option.name] = v;
  }
}

// ---- scene files (`boldray render --save-scene`, frontend/command_line.h's sceneJson) -------

// A scene's picture options as the engine's words (its load options and a figure's are not the
// page's to take). Throws, naming the field, for a file that is not a scene.
function sceneWords(scene) {
  if (!scene || scene.boldray !== 'scene') throw new Error('not a boldray scene ("boldray": "scene" missing)');
  if (scene.version !== 1) throw new Error('version: this page reads scenes of version 1');
  if (!scene.options || typeof scene.options !== 'object' || Array.isArray(scene.options))
    throw new Error('options: missing or not an object of option names and values');
  const words = [];
  for (const [name, value] of Object.entries(scene.options)) {
    const o = OPTION.get(name);
    if (!o || !PICTURE.includes(o)) continue;  // a load option, a figure's, the page's own
    if (o.type === 'flag') {
      if (value === true) words.push('--' + name);
      continue;
    }
    const values = o.repeated && Array.isArray(value) ? value : [value];
    for (const v of values) words.push('--' + name, Array.isArray(v) ? v.join(' ') : String(v));
  }
  return words;
}

// The state's picture options as a scene, as `--save-scene` writes one.
function sceneOfState() {
  const options = {};
  for (const o of PICTURE) {
    const v = state[o.name];
    if (o.repeated) {
      if (v.length) options[o.name] = [...v];
    } else if (!isDefault(o, v)) {
      options[o.name] = o.type === 'flag' ? true : formatOption(v);
    }
  }
  return {boldray: 'scene', version: 1, options};
}

// A scene's picture options replace the state's (the others back at their defaults).
function applyScene(scene) {
  const words = sceneWords(scene);
  for (const o of PICTURE) state[o.name] = o.repeated ? [] : defaultValue(o.name);
  state.hidden = [];
  applyPictureWords(words);
}

function saveScene() {
  const blob = new Blob([JSON.stringify(sceneOfState(), null, 1) + '\n'], {type: 'application/json'});
  const link = document.createElement('a');
  link.href = URL.createObjectURL(blob);
  link.download = 'boldray_scene.json';
  link.click();
  setTimeout(() => URL.revokeObjectURL(link.href), 1000);
}

async function openScene(file) {
  try {
    applyScene(JSON.parse(await file.text()));
  } catch (e) {
    showBanner(`${file.name}: ${e.message}`);
    return;
  }
  syncControls();
  syncLayers();
  await storeLayers();
  requestRender();
}

// Keys of links made before the URL used the options' names.
const OLD_KEYS = {negThreshold: 'neg-threshold', funcCmap: 'func-cmap', negCmap: 'neg-cmap'};

function readUrl() {
  if (embedded) return applyPictureWords(embedded.pictureWords || []);
  const q = new URLSearchParams(location.search);
  if (q.has('anat')) state.anat = q.get('anat');
  if (q.has('func')) state.func = q.get('func');
  if (q.has('events')) state.events = q.get('events');
  if (q.has('renderer')) state.renderer = q.get('renderer');
  if (q.has('speed') && +q.get('speed') > 0) state.speed = +q.get('speed');
  for (const n of (q.get('hide') || '').split(',')) if (+n >= 1) state.hidden[+n - 1] = true;
  for (const k of ['loop', 'bench']) if (q.has(k)) state[k] = q.get(k) !== '0' && q.get(k) !== 'false';
  const repeatedSeen = new Set();  // the URL's own list replaces a scene's
  for (const [key, text] of q) {
    const o = OPTION.get(OLD_KEYS[key] || key);
    if (!o || !PICTURE.includes(o)) continue;
    const v = parseOption(o, text);
    if (o.repeated) {
      if (!repeatedSeen.has(o.name)) state[o.name] = [], repeatedSeen.add(o.name);
      if (v !== null) state[o.name].push(formatOption(v));
    } else if (v !== null || o.default === null) {
      state[o.name] = v;
    }
  }
  if (q.get('mip') === '1') state['func-render'] = 'mip';
  if (q.has('clipAt'))  // an old link: the plane's normal in clip=, its offset apart
    state.clip = state.clip.map((c) => (c.split(',').length === 3 ? `${c},${+q.get('clipAt') || 0}` : c));
}

let urlTimer = 0;
function writeUrl() {
  if (embedded) return;  // a file: nothing to share by its URL
  clearTimeout(urlTimer);
  urlTimer = setTimeout(() => {
    const q = new URLSearchParams();
    q.set('anat', state.anat);
    q.set('func', state.func || '');
    if (state.events) q.set('events', state.events);
    if (state.renderer !== 'cpu') q.set('renderer', state.renderer);
    for (const o of PICTURE) {
      const v = state[o.name];
      if (o.repeated) for (const one of v) q.append(o.name, one);
      else if (!isDefault(o, v)) q.set(o.name, o.type === 'flag' ? '1' : formatOption(rounded(o.name, v)));
    }
    const hidden = state.overlay.map((_, i) => i + 1).filter((n) => state.hidden[n - 1]);
    if (hidden.length) q.set('hide', hidden.join(','));
    if (!state.loop) q.set('loop', '0');
    if (state.speed !== 1) q.set('speed', state.speed);
    history.replaceState(null, '', '?' + q.toString());
  }, 200);
}

// The camera as the mouse moves it has more digits than a link needs.
function rounded(name, v) {
  const digits = {time: 2, azimuth: 1, elevation: 1, zoom: 3, pan: 1}[name];
  if (digits === undefined) return v;
  const round = (x) => +x.toFixed(digits);
  return Array.isArray(v) ? v.map(round) : round(v);
}

// ---- the words the engine takes (frontend/command_line.h) -----------------------------------

// Options by their command-line names as the engine's words, in the table's order: a value
// that is null or '' (or a flag that is false) says nothing, a repeated option is given once per
// value, a list as A,B,C. A name the table lacks is a mistake here, not a word to send.
function optionWords(values) {
  const words = [];
  for (const name of Object.keys(values))
    if (!OPTION.has(name)) throw new Error(`optionWords: --${name} is not an option of the engine`);
  for (const o of BOLDRAY_OPTIONS) {
    const v = values[o.name];
    if (v === undefined || v === null || v === '' || v === false) continue;
    if (o.type === 'flag') {
      words.push('--' + o.name);
      continue;
    }
    for (const one of o.repeated ? v : [v]) words.push('--' + o.name, formatOption(one));
  }
  return words;
}

const MODEL_MAP = -1;  // the engine's kModelMapTime: a model's map, not a time point

// The picture's words: every picture option of the state, the mode and time the study allows,
// and the CPU backend (the worker draws with WebGL2 when the page asks).
function pictureWords() {
  const run = page.study && page.study.hasFunctional;
  const values = {};
  for (const o of PICTURE) values[o.name] = state[o.name];
  values.mode = run ? state.mode || 'combined' : 'structural';
  // A model's map (time -1, kModelMapTime) is the engine's default time: no --time for it.
  values.time = run && state.time !== MODEL_MAP ? state.time ?? 0 : null;
  values.renderer = 'fast';
  // Each shown layer by its file's path in the worker, with its keys; one not yet there waits.
  values.overlay = state.overlay.filter((_, i) => !state.hidden[i]).map(splitOverlay)
    .filter((l) => page.layers.has(l.source))
    .map((l) => page.layers.get(l.source) + (l.keys ? ':' + l.keys : ''));
  return optionWords(values);
}

// ---- overlay layers (--overlay FILE[:key=value,...]) ---------------------------------------

// A layer's text split as the engine splits it (engine/overlays.cpp): the keys follow the last
// ':' whose first item holds '=' or is a bare key, so a URL's own ':' stays in its source.
function splitOverlay(text) {
  for (let at = text.lastIndexOf(':'); at > 0; at = text.lastIndexOf(':', at - 1)) {
    const first = text.slice(at + 1).split(',')[0];
    if (first.includes('=') || first === 'labels' || first === 'outline')
      return {source: text.slice(0, at), keys: text.slice(at + 1)};
  }
  return {source: text, keys: ''};
}
const isLabels = (keys) => keys.split(',').some((k) => k === 'labels' || k.startsWith('labels='));

// The tables a label image's colours and names come from, beside it (a mricron .lut and .txt,
// a BIDS dseg.tsv), as the engine looks for them.
function tablesBeside(url) {
  const bare = url.replace(/\.gz$/i, '').replace(/\.nii$/i, '');
  return [bare + '.nii.lut', bare + '.lut', bare + '.nii.txt', bare + '.txt', bare + '.tsv'];
}

// Puts the files of every layer the state names into the worker (once each): a URL is
// downloaded (with, for a label image, the tables beside it that exist), a picked file given.
async function storeLayers(picked = []) {
  for (const {source, keys} of state.overlay.map(splitOverlay)) {
    if (page.layers.has(source)) continue;
    const files = picked.filter((f) => f.name === source || !/\.(nii|gz|hdr|img)$/i.test(f.name));
    let inputs;
    if (files.length) {
      inputs = await Promise.all(files.map(async (f) => ({name: f.name, bytes: await f.arrayBuffer()})));
    } else {
      inputs = [{name: baseName(source), bytes: await download(source, () => {})}];
      if (isLabels(keys))
        for (const table of tablesBeside(source)) {
          const response = await fetch(table).catch(() => null);
          if (response && response.ok) inputs.push({name: baseName(table), bytes: await response.arrayBuffer()});
        }
    }
    const stored = await request({type: 'layer', files: inputs}, inputs.map((i) => i.bytes));
    page.layers.set(source, stored.path);
  }
}

// The layer list: each layer's shown box, its file, its keys (editable), up, down and remove.
function syncLayers() {
  const list = $('layer-list');
  list.replaceChildren();
  state.hidden.length = state.overlay.length;
  state.overlay.forEach((text, i) => {
    const {source, keys} = splitOverlay(text);
    const row = document.createElement('div');
    row.className = 'layer';
    const shown = document.createElement('input');
    shown.type = 'checkbox';
    shown.checked = !state.hidden[i];
    shown.title = 'Show the layer (hidden, it keeps its place and keys)';
    shown.addEventListener('change', () => {
      state.hidden[i] = !shown.checked;
      requestRender();
    });
    const name = document.createElement('span');
    name.textContent = `${i + 1}. ${baseName(source)}`;  // a file's name: text, never markup
    const edit = document.createElement('input');
    edit.type = 'text';
    edit.value = keys;
    edit.placeholder = 'cmap=viridis,threshold=3.1 or labels,outline';
    edit.title = OPTION.get('overlay').help;
    edit.addEventListener('change', () => {
      state.overlay[i] = source + (edit.value ? ':' + edit.value : '');
      requestRender();
    });
    const button = (label, title, f) => {
      const b = document.createElement('button');
      b.textContent = label;
      b.title = title;
      b.addEventListener('click', () => { f(); syncLayers(); requestRender(); });
      return b;
    };
    const swap = (j) => {
      [state.overlay[i], state.overlay[j]] = [state.overlay[j], state.overlay[i]];
      [state.hidden[i], state.hidden[j]] = [state.hidden[j], state.hidden[i]];
    };
    row.append(shown, name, edit,
      button('↑', 'Draw it below the layer before', () => i > 0 && swap(i - 1)),
      button('↓', 'Draw it over the layer after', () => i + 1 < state.overlay.length && swap(i + 1)),
      button('×', 'Remove the layer', () => { state.overlay.splice(i, 1); state.hidden.splice(i, 1); }));
    list.append(row);
  });
}

// Layers from the file picker: a 3D map or a label image (with the tables picked beside it).
async function addLayers(files) {
  const images = files.filter((f) => /\.(nii|gz|hdr|img)$/i.test(f.name));
  for (const image of images) {
    const labels = files.some((f) => /\.(lut|txt|tsv)$/i.test(f.name));
    state.overlay.push(image.name + (labels ? ':labels' : ''));
  }
  try {
    await storeLayers(files);
  } catch (e) {
    showBanner(e.message);
  }
  syncLayers();
  requestRender();
}

// ---- the worker ---------------------------------------------------------------------------

function request(message, transfer) {
  const id = page.nextId++;
  return new Promise((resolve, reject) => {
    page.pending.set(id, {resolve, reject});
    page.worker.postMessage({...message, id}, transfer || []);
  });
}

// A render request lends the worker the pixels of the frame last drawn, to copy the next one
// into: a fresh 1 MB buffer each frame costs more than the copy itself (0.7 ms against 0.06 ms
// at 512², in Chromium's worker).
function requestFrame() {
  const spare = page.spare;
  page.spare = null;
  return request({type: 'render', picture: pictureWords(), width: squareSize(), height: squareSize(),
    backend: state.renderer, spare}, spare ? [spare] : []);
}

function startWorker() {
  return new Promise((resolve, reject) => {
    page.worker = new Worker(embedded ? URL.createObjectURL(new Blob(
      [document.getElementById('boldray-engine').textContent], {type: 'text/javascript'})) : 'engine_worker.js');
    page.worker.onmessage = (event) => {
      const m = event.data;
      if (m.type === 'ready') {
        $('version').textContent = `${m.version} · ${m.threads} thread${m.threads > 1 ? 's' : ''}`;
        page.threads = m.threads;
        resolve();
        return;
      }
      if (m.type === 'progress') {  // the engine's load stages, while it prepares the study
        showProgress(m.fraction, `Preparing: ${m.stage}`);
        return;
      }
      if (m.type === 'error' && m.spare) page.spare = m.spare;  // a failed render's lent pixels
      const waiting = page.pending.get(m.id);
      if (m.type === 'error' && !waiting) reject(new Error(m.message));
      if (!waiting) return;
      page.pending.delete(m.id);
      if (m.type === 'error') waiting.reject(new Error(m.message));
      else waiting.resolve(m);
    };
    page.worker.onerror = (e) => reject(new Error(e.message || 'the engine could not start'));
    // Threads need SharedArrayBuffer, which needs a cross-origin isolated page.
    if (embedded) {  // a file is never cross-origin isolated: the single-thread engine
      const wasmBinary = embeddedBytes('boldray-wasm');
      page.worker.postMessage({type: 'start', threads: false, wasmBinary}, [wasmBinary]);
    } else {
      page.worker.postMessage({type: 'start', threads: self.crossOriginIsolated === true});
    }
  });
}

// ---- loading -----------------------------------------------------------------------------

function showProgress(fraction, text) {
  $('progress').hidden = fraction === null;
  if (fraction === null) return;
  const stages = window.boldray.progressStages;
  if (stages[stages.length - 1] !== text.replace(/[\d.]+ MB/, 'N MB')) stages.push(text.replace(/[\d.]+ MB/, 'N MB'));
  $('progress-bar').style.width = `${Math.round(100 * Math.max(0, Math.min(1, fraction)))}%`;
  $('progress-text').textContent = text;
}

async function download(url, onBytes) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: ${response.status} ${response.statusText || 'cannot be read'}`);
  const total = +response.headers.get('Content-Length') || 0;
  const reader = response.body.getReader();
  const chunks = [];
  let got = 0;
  for (;;) {
    const {done, value} = await reader.read();
    if (done) break;
    chunks.push(value);
    got += value.length;
    onBytes(got, total);
  }
  const bytes = new Uint8Array(got);
  let at = 0;
  for (const c of chunks) { bytes.set(c, at); at += c.length; }
  return bytes.buffer;
}

const baseName = (url) => decodeURIComponent(String(url).split(/[?#]/)[0].split('/').pop()) || 'input.nii';

// `sources`: {anat, func, events} each a URL string, a File, or null (func: no run; events: no
// model, else the run's model is fitted here, in WebAssembly, as `--events FILE --glm`).
async function loadStudy(sources) {
  page.loading = true;
  window.boldray.loading = true;
  window.boldray.error = '';
  stopPlaying();
  try {
    const parts = [['anat', sources.anat], ['func', sources.func],
      ['events', sources.func ? sources.events : null]].filter(([, s]) => s);
    const progress = new Map(parts.map(([k]) => [k, [0, 0]]));
    const report = () => {
      let got = 0, total = 0;
      for (const [g, t] of progress.values()) { got += g; total += t || g; }
      showProgress(total ? got / total : 0, `Downloading ${(got / 1e6).toFixed(1)} MB`);
    };
    showProgress(0, 'Downloading');
    const inputs = {};
    await Promise.all(parts.map(async ([key, source]) => {
      if (source instanceof File) {
        inputs[key] = {name: source.name, bytes: await source.arrayBuffer()};
        progress.set(key, [source.size, source.size]);
      } else if (source.element) {  // an exported page's file
        inputs[key] = {name: source.name, bytes: embeddedBytes(source.element)};
        progress.set(key, [inputs[key].bytes.byteLength, inputs[key].bytes.byteLength]);
      } else {
        inputs[key] = {name: baseName(source), bytes: await download(source, (g, t) => {
          progress.set(key, [g, t]);
          report();
        })};
      }
      report();
    }));
    await storeLayers();
    showProgress(1, 'Preparing the study…');
    const transfer = Object.values(inputs).map((i) => i.bytes);
    const words = [...page.loadWords], extras = [...page.extras];
    if (inputs.events) {
      extras.push(inputs.events);
      words.push('--events', inputs.events.name, ...(words.includes('--glm') ? [] : ['--glm']));
    }
    // The first frame's picture: a new model shows its map (the engine's default).
    if (inputs.events) state.time = null;
    const info = await request({type: 'load', anat: inputs.anat, func: inputs.func || null,
      words, extras, picture: pictureWords()}, transfer);
    page.study = info;
    window.boldray.timePoints = info.timePoints;
    window.boldray.tr = info.tr;
    // Names and the description come from the files: shown as text, never as markup.
    const nameOf = (s) => (s instanceof File || s.element ? s.name : baseName(s));
    $('files').textContent = [nameOf(sources.anat) + (info.description ? ` (${info.description})` : ''),
      ...(sources.func ? [nameOf(sources.func)] : []),
      ...(inputs.events ? [nameOf(sources.events) + ' (model fitted)'] : [])].join(' + ');
    lastSources = {anat: sources.anat, func: sources.func || null, events: inputs.events ? sources.events : null};
    state.anat = sources.anat instanceof File ? state.anat : sources.anat;
    state.func = sources.func instanceof File ? state.func : (sources.func || '');
    state.events = inputs.events && !(sources.events instanceof File) ? sources.events : '';
    page.study.model = info.model;
    if (info.hasFunctional) {
      if (state.time === null || state.time > info.timePoints - 1 || (state.time === MODEL_MAP && !info.model))
        state.time = info.defaultTime;
      if (!state.mode) state.mode = 'combined';
    } else {
      state.mode = 'structural';
    }
    if (info.warnings) showBanner(info.warnings.trim(), 'warning');
    else hideBanner();
    window.boldray.loaded = true;
    syncControls();
    requestRender();
  } catch (e) {
    // The study shown before (if any) stays: the page keeps working.
    showBanner(e.message);
    window.boldray.error = e.message;
  } finally {
    page.loading = false;
    window.boldray.loading = false;
    showProgress(null);
  }
}

// ---- rendering ---------------------------------------------------------------------------

function requestRender() {
  page.dirty = true;
  window.boldray.idle = false;
  writeUrl();
  if (!page.inFlight) renderNow();
}

async function renderNow() {
  if (!page.study) return;
  page.dirty = false;
  page.inFlight = true;
  try {
    const m = await requestFrame();
    drawFrame(m);
  } catch (e) {
    if (state.renderer === 'webgl') {  // no WebGL2 here: the CPU draws instead
      state.renderer = 'cpu';
      syncControls();
      page.dirty = true;
    }
    showBanner(e.message);
    window.boldray.error = e.message;
  } finally {
    page.inFlight = false;
    if (page.dirty) renderNow();
    else window.boldray.idle = !page.playing;
  }
}

function drawFrame(m) {
  if (canvas.width !== m.width || canvas.height !== m.height) {
    canvas.width = m.width;
    canvas.height = m.height;
  }
  context2d.putImageData(new ImageData(new Uint8ClampedArray(m.pixels), m.width, m.height), 0, 0);
  page.spare = m.pixels;  // drawn: the next frame's pixels go there
  page.frames++;
  window.boldray.frames = page.frames;
  if (page.frames === 1) window.boldray.firstFrameMs = performance.now();
  const now = performance.now();
  page.frameTimes.push(now);
  while (page.frameTimes.length && now - page.frameTimes[0] > 2000) page.frameTimes.shift();
  const seconds = (now - page.frameTimes[0]) / 1000;
  const fps = page.frameTimes.length > 1 && seconds > 0 ? (page.frameTimes.length - 1) / seconds : 0;
  const where = m.backend === 'webgl' ? `WebGL2 (${m.gpu})` : `CPU, ${page.threads} thr`;
  $('fps').textContent = `${fps ? fps.toFixed(1) + ' fps · ' : ''}${m.renderMs.toFixed(0)} ms/frame · ${where}`;
  window.boldray.backend = m.backend;
}

// ---- playback ----------------------------------------------------------------------------

function stopPlaying() {
  page.playing = false;
  $('play').textContent = 'Play';
  if (!page.inFlight && !page.dirty) window.boldray.idle = true;  // nothing left to draw
}

function togglePlay() {
  if (!page.study || !page.study.hasFunctional) return;
  if (page.playing) return stopPlaying();
  page.playing = true;
  $('play').textContent = 'Pause';
  if (state.time === MODEL_MAP || state.time >= page.study.timePoints - 1) state.time = 0;
  page.playStartWall = performance.now();
  page.playStartTime = state.time;
  requestAnimationFrame(playStep);
}

// Time follows the wall clock (a volume per TR, times the speed); frames that cannot keep up
// are skipped rather than slowing the run down.
function playStep() {
  if (!page.playing) return;
  const last = page.study.timePoints - 1;
  const perVolumeMs = (page.study.tr > 0 ? page.study.tr * 1000 : 1000) / state.speed;
  let t = page.playStartTime + (performance.now() - page.playStartWall) / perVolumeMs;
  if (t > last) {
    if (!state.loop) {
      state.time = last;
      stopPlaying();
      syncControls();
      requestRender();
      return;
    }
    t %= last + 1;
  }
  const shown = Math.floor(t);
  if (shown !== state.time) {
    state.time = shown;
    syncTime();
    requestRender();
  }
  requestAnimationFrame(playStep);
}

// ---- controls ----------------------------------------------------------------------------

// The control of each picture option: the element whose id is its name, or one made for it
// under "More options" from its row of the table (a choice's list, a flag's checkbox, the help
// as its tooltip).
function optionControls() {
  const more = $('more-options-list');
  const controls = new Map();
  for (const o of PICTURE) {
    if (['size', 'azimuth', 'elevation', 'zoom', 'pan', 'time', 'clip', 'overlay'].includes(o.name)) continue;
    let el = $(o.name);
    if (!el) {
      const label = document.createElement('label');
      el = document.createElement(o.type === 'choice' ? 'select' : 'input');
      el.id = o.name;
      if (o.type === 'flag') {
        el.type = 'checkbox';
        label.append(el, ' ' + o.name);
      } else {
        if (el.tagName === 'INPUT') {
          el.type = o.type === 'number' || o.type === 'integer' ? 'number' : 'text';
          if (el.type === 'number') el.step = 'any';
          el.placeholder = o.default ?? 'auto';
        }
        label.append(o.name + ' ', el);
      }
      more.append(label);
    }
    if (el.tagName === 'SELECT' && !el.options.length)
      for (const c of o.choices) el.append(new Option(c, c));
    el.title = o.help;
    controls.set(o.name, el);
  }
  return controls;
}
let controls = new Map();

function syncTime() {
  const map = state.time === MODEL_MAP;
  $('time').value = map ? 0 : state.time ?? 0;
  $('time-out').textContent = !page.study || !page.study.hasFunctional ? '–'
    : map ? `the model's map (${page.study.model})`
      : `${state.time} / ${page.study.timePoints - 1} (${((state.time ?? 0) * page.study.tr).toFixed(1)} s)`;
}

function syncControls() {
  const hasRun = page.study && page.study.hasFunctional;
  for (const [name, el] of controls) {
    const v = state[name];
    if (el.type === 'checkbox') el.checked = v === true;
    else el.value = v === null ? (el.tagName === 'SELECT' ? defaultValue(name) ?? '' : '') : formatOption(v);
  }
  $('mode').value = state.mode || (hasRun ? 'combined' : 'structural');
  for (const o of $('mode').options) o.disabled = !hasRun && o.value !== 'structural';
  $('time').max = hasRun ? page.study.timePoints - 1 : 0;
  $('time-controls').hidden = !hasRun || page.study.statisticalMap;
  syncTime();
  $('step-out').textContent = state.step;
  const [nx, ny, nz, at] = (state.clip[0] || '').split(',');
  $('clip-axis').value = state.clip.length ? [nx, ny, nz].join(',') : '';
  $('clip-at').value = +at || 0;
  $('clip-out').textContent = +at || 0;
  $('renderer').value = state.renderer;
  $('speed').value = String(state.speed);
  $('loop').checked = state.loop;
  syncLayers();
}

function bindControls() {
  controls = optionControls();
  const on = (id, event, f) => $(id).addEventListener(event, (e) => { f(e.target); requestRender(); });
  for (const [name, el] of controls) {
    const o = OPTION.get(name);
    el.addEventListener(el.type === 'range' ? 'input' : 'change', () => {
      state[name] = parseOption(o, el.type === 'checkbox' ? (el.checked ? '1' : '0') : el.value);
      if (name === 'step') $('step-out').textContent = state.step;
      requestRender();
    });
  }
  on('time', 'input', (t) => { state.time = +t.value; syncTime(); if (page.playing) stopPlaying(); });
  const setClip = () => {
    const axis = $('clip-axis').value;
    state.clip = axis ? [`${axis},${+$('clip-at').value}`] : [];
    $('clip-out').textContent = $('clip-at').value;
  };
  on('clip-axis', 'change', setClip);
  on('clip-at', 'input', setClip);
  on('renderer', 'change', (t) => { state.renderer = t.value; });
  on('speed', 'change', (t) => {
    state.speed = +t.value;
    page.playStartWall = performance.now();
    page.playStartTime = state.time;
  });
  on('loop', 'change', (t) => { state.loop = t.checked; });
  $('play').addEventListener('click', togglePlay);
  $('reset-view').addEventListener('click', () => {
    for (const name of ['azimuth', 'elevation', 'zoom', 'pan']) state[name] = defaultValue(name);
    requestRender();
  });
  $('copy-link').addEventListener('click', () => navigator.clipboard && navigator.clipboard.writeText(location.href));
  $('save-scene').addEventListener('click', saveScene);
  $('scene-file').addEventListener('change', (e) => e.target.files[0] && openScene(e.target.files[0]));
  $('default-data').addEventListener('click', () => loadStudy(DEFAULT_DATA));
  $('layer-file').addEventListener('change', (e) => addLayers([...e.target.files]));
  $('anat-file').addEventListener('change', (e) => {
    if (e.target.files[0]) loadStudy({anat: e.target.files[0], func: pickedFunc()});
  });
  $('func-file').addEventListener('change', (e) => {
    if (e.target.files[0]) loadStudy({anat: pickedAnat(), func: e.target.files[0]});
  });
  $('events-file').addEventListener('change', (e) => {
    if (e.target.files[0]) loadStudy({anat: pickedAnat(), func: pickedFunc(), events: e.target.files[0]});
  });
  $('banner-close').addEventListener('click', hideBanner);
  bindDrop();
}

// The files a new load keeps: those of the study shown (a File stays a File).
let lastSources = {anat: null, func: null, events: null};
const pickedAnat = () => lastSources.anat || state.anat;
const pickedFunc = () => (lastSources.anat ? lastSources.func : state.func || null);

// A dropped run is told from an anatomy by its name (bold, func, task, rest, stat maps), two
// files by name or else by size (the run is the larger); a .tsv is the run's events (its model).
function bindDrop() {
  const stage = $('stage');
  const looksFunctional = (f) => /bold|func|task-|rest|stat|zmap|tmap|cope/i.test(f.name);
  stage.addEventListener('dragover', (e) => { e.preventDefault(); stage.classList.add('dragover'); });
  stage.addEventListener('dragleave', () => stage.classList.remove('dragover'));
  stage.addEventListener('drop', (e) => {
    e.preventDefault();
    stage.classList.remove('dragover');
    const all = [...e.dataTransfer.files];
    const events = all.find((f) => /\.tsv$/i.test(f.name));
    const files = all.filter((f) => f !== events).slice(0, 2);
    if (events && files.length === 0) return loadStudy({anat: pickedAnat(), func: pickedFunc(), events});
    if (files.length === 2) {
      let [a, f] = files;
      if (looksFunctional(a) && !looksFunctional(f)) [a, f] = [f, a];
      else if (looksFunctional(a) === looksFunctional(f) && a.size > f.size) [a, f] = [f, a];
      loadStudy({anat: a, func: f, events});
    } else if (files.length === 1) {
      const file = files[0];
      if (looksFunctional(file)) loadStudy({anat: pickedAnat(), func: file, events});
      else loadStudy({anat: file, func: pickedFunc()});
    }
  });
}

function showBanner(text, kind) {
  $('banner-text').textContent = text;
  $('banner').className = kind || '';
  $('banner').hidden = false;
}
function hideBanner() { $('banner').hidden = true; }

// ---- mouse and touch -----------------------------------------------------------------------

// Degrees per pixel of the canvas as shown, and mm per pixel for panning (the view spans about
// 200 mm at zoom 1).
const rotateRate = () => 180 / canvas.clientWidth;
const panRate = () => 200 / (canvas.clientWidth * state.zoom);

function rotateBy(dx, dy) {
  state.azimuth = ((state.azimuth - dx * rotateRate()) % 360 + 540) % 360 - 180;
  state.elevation = Math.max(-89, Math.min(89, state.elevation + dy * rotateRate()));
  requestRender();
}
function panBy(dx, dy) {
  const [x, y] = state.pan || [0, 0];
  state.pan = [x - dx * panRate(), y + dy * panRate()];
  requestRender();
}
function zoomBy(factor) {
  state.zoom = Math.max(0.1, Math.min(20, state.zoom * factor));
  requestRender();
}

function bindPointer() {
  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('mousedown', (e) => {
    drag = {x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey};
  });
  window.addEventListener('mousemove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) panBy(dx, dy);
    else rotateBy(dx, dy);
  });
  window.addEventListener('mouseup', () => { drag = null; });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    zoomBy(Math.exp(-e.deltaY * 0.001));
  }, {passive: false});

  // One finger rotates; two pinch (zoom) and move together (pan).
  let touches = null;
  const snapshot = (list) => [...list].map((t) => ({x: t.clientX, y: t.clientY}));
  const centre = (p) => ({x: (p[0].x + p[1].x) / 2, y: (p[0].y + p[1].y) / 2});
  const spread = (p) => Math.hypot(p[0].x - p[1].x, p[0].y - p[1].y);
  const touchChange = (e) => { e.preventDefault(); touches = snapshot(e.touches); };
  canvas.addEventListener('touchstart', touchChange, {passive: false});
  canvas.addEventListener('touchend', touchChange, {passive: false});
  canvas.addEventListener('touchcancel', touchChange, {passive: false});
  canvas.addEventListener('touchmove', (e) => {
    e.preventDefault();
    const now = snapshot(e.touches);
    if (touches && now.length === 1 && touches.length === 1) {
      rotateBy(now[0].x - touches[0].x, now[0].y - touches[0].y);
    } else if (touches && now.length >= 2 && touches.length >= 2) {
      const before = spread(touches), after = spread(now);
      if (before > 0 && after > 0) zoomBy(after / before);
      const c0 = centre(touches), c1 = centre(now);
      panBy(c1.x - c0.x, c1.y - c0.y);
    }
    touches = now;
  }, {passive: false});
}

// ---- bench (?bench=1): frames per second at the page's size, reported as JSON ------------------

async function bench() {
  const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
  // A frame's engine time in the worker (words, time point, ray casting, RGBA): what the native
  // bench times; and its round trip through the page to the canvas.
  const frame = async () => {
    const sent = performance.now();
    const m = await requestFrame();
    drawFrame(m);
    return {engine: m.totalMs, backend: m.renderMs, page: performance.now() - sent};
  };
  const results = {size: squareSize(), renderer: state.renderer, threads: page.threads, crossOriginIsolated: self.crossOriginIsolated,
    userAgent: navigator.userAgent, modes: {}};
  const startTime = state.time;
  const modes = page.study.hasFunctional ? ['structural', 'functional', 'combined'] : ['structural'];
  const runs = Math.max(1, Math.min(100, Number(new URLSearchParams(location.search).get('runs')) || 15));
  const summary = (frames) => (frames.length ? {
    fps: 1000 / median(frames.map((f) => f.engine)), ms: median(frames.map((f) => f.engine)),
    backendFps: 1000 / median(frames.map((f) => f.backend)),
    pageFps: 1000 / median(frames.map((f) => f.page)),
  } : null);
  for (const mode of modes) {
    state.mode = mode;
    state.time = startTime;
    await frame();  // the first frame of a view makes its tables
    const still = [];
    for (let i = 0; i < runs; ++i) still.push(await frame());
    const playback = [];
    if (page.study.hasFunctional && mode !== 'structural')
      for (let i = 0; i < runs; ++i) {
        state.time = (startTime + 1 + i) % page.study.timePoints;
        playback.push(await frame());
      }
    results.modes[mode] = {singleTimePoint: summary(still), playback: summary(playback)};
  }
  state.time = startTime;
  window.boldray.bench = results;
  $('bench').hidden = false;
  $('bench').textContent = JSON.stringify(results, null, 1);
  console.log('BOLDRAY_BENCH ' + JSON.stringify(results));
}

// ---- start ---------------------------------------------------------------------------------

async function main() {
  // ?scene=URL: a scene file's options first, the URL's own keys over them.
  const sceneUrl = !embedded && new URLSearchParams(location.search).get('scene');
  if (sceneUrl) {
    try {
      const response = await fetch(sceneUrl);
      if (!response.ok) throw new Error(`HTTP ${response.status}`);
      applyScene(await response.json());
    } catch (e) {
      showBanner(`scene ${sceneUrl}: ${e.message}`);
    }
  }
  readUrl();
  bindControls();
  syncControls();
  bindPointer();
  try {
    await startWorker();
  } catch (e) {
    showBanner('The engine could not start: ' + e.message);
    window.boldray.error = e.message;
    return;
  }
  if (embedded) {
    page.loadWords = embedded.loadWords || [];
    page.extras = (embedded.extras || []).map((x) => ({name: x.name, bytes: embeddedBytes(x.element)}));
    // The layers' files inside the page, stored before the study's first frame names them.
    for (const layer of embedded.layers || []) {
      const files = layer.files.map((f) => ({name: f.name, bytes: embeddedBytes(f.element)}));
      const stored = await request({type: 'layer', files}, files.map((f) => f.bytes));
      page.layers.set(layer.source, stored.path);
    }
    $('default-data').hidden = true;
    await loadStudy({anat: embedded.anat, func: embedded.func});
  } else {
    const live = await liveInfo();  // served with --follow DIR: a live run (live.js)
    if (live) {
      try {
        await followLive(live);
      } catch (e) {
        showBanner(e.message);
        window.boldray.error = e.message;
      }
      return;
    }
    await loadStudy({anat: state.anat, func: state.func || null, events: state.events || null});
  }
  if (state.bench && window.boldray.loaded) await bench();
}

main();
