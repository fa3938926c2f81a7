#!/usr/bin/env bash
# boldray in the browser. `bash scripts/web.sh` builds the site into build-web/site/: the engine
# compiled to WebAssembly twice (with pthreads for cross-origin isolated pages, and single-thread),
# the page (web/), and the default data made there with `boldray synth`.
# `bash scripts/web.sh serve [--port N] [--data DIR] [--follow DIR]` builds it and serves it on
# http://127.0.0.1:N/ (default 8080) with the COOP/COEP headers threads need, DIR under /data/;
# with --follow DIR the page follows the live run whose volumes appear in DIR (docs/live.md).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
out=build-web

command=build
if [[ "${1:-}" == serve || "${1:-}" == build ]]; then command=$1; shift; fi
serve_args=()
while (($#)); do
  case "$1" in
    --port|--data|--follow) (($# >= 2)) || { echo "web.sh: $1 needs a value" >&2; exit 2; }
                   serve_args+=("$1" "$2"); shift 2 ;;
    *) echo "web.sh: unknown argument '$1' (usage: web.sh [build] | serve [--port N] [--data DIR] [--follow DIR])" >&2; exit 2 ;;
  esac
done
if ((${#serve_args[@]})) && [[ $command != serve ]]; then
  echo "web.sh: --port, --data and --follow go with 'serve'" >&2; exit 2
fi

bash scripts/install-deps.sh --web

# Emscripten's libraries are prebuilt in Debian's cache; without NODE_PATH its -O2 link cannot
# find 'acorn' (Debian's emscripten 3.1.6 takes its node modules from /usr/share/nodejs).
export EM_CACHE=/usr/share/emscripten/cache NODE_PATH=/usr/share/nodejs
# em++ itself through ccache, sharing scripts/build.sh's cache and its settings (paths relative to
# the checkout): a hit then skips em++'s Python start as well as the compile (60 s against 22 s
# for an engine whose every object is cached). ccache reads em++'s arguments as clang's, which
# they are; em++ (its mtime) and every header it includes are in the hash. Depend mode, as in
# build.sh: a miss runs em++ once, not once more to preprocess.
launcher=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1 CCACHE_COMPILERTYPE=clang CCACHE_DEPEND=1
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

# zlib, libdeflate, Highway's target table and libpng for WebAssembly: Debian's own sources.
sources=$out/sources
if [[ ! -f $sources/.complete ]]; then
  rm -rf "$sources" && mkdir -p "$sources"
  (cd "$sources" && apt-get source -q zlib libdeflate highway libpng1.6 >apt-source.log 2>&1) || {
    echo "web.sh: apt-get source failed (is a deb-src line for bookworm configured? install-deps.sh --web adds one):" >&2
    tail -5 "$sources/apt-source.log" >&2; exit 1; }
  touch "$sources/.complete"
fi

build_engine() {  # DIR THREADS
  emcmake cmake -S . -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
    -DBOLDRAY_WEB_SOURCES="$root/$sources" -DBOLDRAY_WEB_THREADS="$2" "${launcher[@]}" \
    >"$1.configure.log" 2>&1 ||
    { cat "$1.configure.log" >&2; exit 1; }
  cmake --build "$1"
}
mkdir -p $out
build_engine $out/mt ON
build_engine $out/st OFF

# The default data and the option table, from the native CLI (built once if this machine has not
# built it, else brought up to date).
if [[ ! -x build/bin/boldray ]]; then bash scripts/build.sh -DBUILD_TESTING=OFF
else cmake --build build --target boldray >/dev/null; fi
data=$out/default-data
if [[ ! -f $data/func.nii.gz ]]; then ./build/bin/boldray synth --dataset 1 --out "$data"; fi

site=$out/site
rm -rf "$site.tmp" && mkdir -p "$site.tmp/wasm-mt" "$site.tmp/wasm-st" "$site.tmp/data/default"
cp web/index.html web/engine_worker.js web/style.css "$site.tmp/"
# The page's script after the engine's option table, which it writes its words by (its live
# mode, live.js, with it).
{ printf "'use strict';\n// The engine's option table (boldray options --json), put here by scripts/web.sh.\n"
  printf 'const BOLDRAY_OPTIONS = '; ./build/bin/boldray options --json; printf ';\n'
  cat web/live.js web/app.js; } >"$site.tmp/app.js"
cp $out/mt/bin/boldray.js $out/mt/bin/boldray.wasm $out/mt/bin/boldray.worker.js "$site.tmp/wasm-mt/"
cp $out/st/bin/boldray.js $out/st/bin/boldray.wasm "$site.tmp/wasm-st/"
cp "$data/anat.nii.gz" "$data/func.nii.gz" "$site.tmp/data/default/"
rm -rf "$site" && mv "$site.tmp" "$site"
echo "web.sh: site in $site/ ($(du -sh "$site" | cut -f1)); serve it with: bash scripts/web.sh serve"

if [[ $command == serve ]]; then
  exec node web/serve.mjs --root "$site" "${serve_args[@]}"
fi
