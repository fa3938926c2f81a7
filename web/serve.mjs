// Serves the built site (scripts/web.sh serve) with the headers that make the page cross-origin
// isolated (COOP/COEP), which SharedArrayBuffer and so the engine's threads need, and a data
// folder under /data/. Node's own http module: a static server of a few lines needs no package.
import {closeSync, createReadStream, openSync, readSync, readdirSync, statSync} from 'node:fs';
import {createServer} from 'node:http';
import {extname, join, normalize, resolve, sep} from 'node:path';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const root = resolve(option('--root', '.'));
const dataDir = option('--data', '') ? resolve(option('--data', '')) : '';
const port = Number(option('--port', '8080'));
const host = option('--host', '127.0.0.1');
// Without the headers the page runs the single-thread build (the browser tests check both).
const isolated = !args.includes('--no-isolation');
// --follow DIR: a live run (docs/live.md). The page asks live/info, reads live/files/NAME (the
// anatomy, the events, each volume) and hears of each volume once it is complete on
// live/stream (server-sent events), in name order.
const followDir = option('--follow', '') ? resolve(option('--follow', '')) : '';

// Whether a volume file is complete: a NIfTI-1 `.nii` as long as its header declares (a writer
// may write it in place), anything else once its size has not changed between two polls.
function declaredSize(file) {
  const header = Buffer.alloc(348);
  const fd = openSync(file, 'r');
  try {
    if (readSync(fd, header, 0, 348, 0) < 348) return Infinity;
  } finally {
    closeSync(fd);
  }
  const little = header.readInt32LE(0) === 348;
  if (!little && header.readInt32BE(0) !== 348) return null;  // NIfTI-2 or other: by stability
  const int16 = (at) => (little ? header.readInt16LE(at) : header.readInt16BE(at));
  let voxels = 1;
  for (let d = 1; d <= Math.min(7, Math.max(1, int16(40))); ++d) voxels *= Math.max(1, int16(40 + 2 * d));
  const offset = little ? header.readFloatLE(108) : header.readFloatBE(108);
  return Math.max(352, offset) + voxels * (int16(72) / 8);
}

const liveFiles = new Set();  // names already announced
const liveSizes = new Map();  // name -> size at the last poll
const listeners = new Set();
function pollFolder() {
  let names;
  try {
    names = readdirSync(followDir).filter((n) => /\.nii(\.gz)?$/.test(n) && !n.startsWith('.') &&
      n !== 'anat.nii.gz' && !liveFiles.has(n)).sort();
  } catch {
    return;
  }
  const fresh = [];
  for (const name of names) {  // in name order: a later one waits for an earlier
    const file = join(followDir, name);
    let size;
    try {
      size = statSync(file).size;
    } catch {
      break;
    }
    const stable = liveSizes.get(name) === size;
    liveSizes.set(name, size);
    let complete = stable;
    if (name.endsWith('.nii')) {
      const declared = declaredSize(file);
      complete = declared === null ? stable : size >= declared;
    }
    if (!complete) break;
    liveFiles.add(name);
    fresh.push(name);
  }
  if (fresh.length)
    for (const res of listeners) res.write(`data: ${JSON.stringify({names: fresh})}\n\n`);
}
if (followDir) setInterval(pollFolder, 100);

function serveLive(path, req, res) {
  if (path === '/live/info') {
    const has = (n) => { try { return statSync(join(followDir, n)).isFile(); } catch { return false; } };
    res.writeHead(200, {'Content-Type': 'application/json'});
    return res.end(JSON.stringify({folder: followDir, anat: has('anat.nii.gz') ? 'anat.nii.gz' : null,
      events: has('events.tsv') ? 'events.tsv' : null}));
  }
  if (path === '/live/stream') {
    res.writeHead(200, {'Content-Type': 'text/event-stream', 'Connection': 'keep-alive'});
    res.write(`data: ${JSON.stringify({names: [...liveFiles].sort()})}\n\n`);
    listeners.add(res);
    req.on('close', () => listeners.delete(res));
    return true;
  }
  return false;
}

const types = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm', '.json': 'application/json', '.png': 'image/png',
  '.gz': 'application/gzip', '.nii': 'application/octet-stream',
};

// The file a URL path names under `base`, or null when it leaves `base`.
function inside(base, urlPath) {
  const file = normalize(join(base, decodeURIComponent(urlPath)));
  return file === base || file.startsWith(base + sep) ? file : null;
}

const server = createServer((req, res) => {
  if (isolated) {
    res.setHeader('Cross-Origin-Opener-Policy', 'same-origin');
    res.setHeader('Cross-Origin-Embedder-Policy', 'require-corp');
    res.setHeader('Cross-Origin-Resource-Policy', 'same-origin');
  }
  res.setHeader('Cache-Control', 'no-cache');
  const path = new URL(req.url, 'http://localhost').pathname;
  if (followDir && (path === '/live/info' || path === '/live/stream')) return serveLive(path, req, res);
  let file = followDir && path.startsWith('/live/files/')
    ? inside(followDir, path.slice('/live/files/'.length))
    : dataDir && path.startsWith('/data/') && !path.startsWith('/data/default/')
      ? inside(dataDir, path.slice('/data/'.length)) : inside(root, path);
  try {
    if (file && statSync(file).isDirectory()) file = join(file, 'index.html');
    const size = file ? statSync(file).size : -1;
    if (size < 0) throw new Error('outside');
    res.writeHead(200, {'Content-Type': types[extname(file)] || 'application/octet-stream',
      'Content-Length': size});
    if (req.method === 'HEAD') return res.end();
    createReadStream(file).pipe(res);
  } catch {
    res.writeHead(404, {'Content-Type': 'text/plain'});
    res.end(`not found: ${path}\n`);
  }
});
server.listen(port, host, () => {
  const {port: bound} = server.address();
  console.log(`boldray: serving ${root}${dataDir ? ` and ${dataDir} under /data/` : ''}` +
    `${followDir ? `, following ${followDir}` : ''} on http://${host}:${bound}/`);
});
