// Serves the built site (scripts/web.sh serve) with the headers that make the page cross-origin
// isolated (COOP/COEP), which SharedArrayBuffer and so the engine's threads need, and a data
// folder under /data/. Node's own http module: a static server of a few lines needs no package.
import {createReadStream, statSync} from 'node:fs';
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
  let file = dataDir && path.startsWith('/data/') && !path.startsWith('/data/default/')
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
  console.log(`boldray: serving ${root}${dataDir ? ` and ${dataDir} under /data/` : ''} on http://${host}:${bound}/`);
});
