#!/usr/bin/env bash
# Installs boldray's Debian 12 packages. Run as root (CI and a fresh machine have no sudo and no
# terminal). `--test` adds what the tests need: real NIfTI files (nibabel's and mricron's) and
# nibabel itself as the oracle, clang for the fuzz run, and the browser tests' Chromium. `--web`
# adds what scripts/web.sh builds with: Debian's Emscripten, dpkg-dev for `apt-get source` (with a
# deb-src line for bookworm, added here) and Node.js where none is installed. Skips apt entirely
# when everything is already installed.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config ca-certificates
  ccache  # scripts/build.sh compiles through it: a later build of the same sources reuses objects
  zlib1g-dev libpng-dev libdeflate-dev libtbb-dev libhwy-dev
  libcli11-dev nlohmann-json3-dev
  libeigen3-dev libboost-dev  # the GLM: Eigen's linear algebra, Boost.Math's t and normal
  libcairo2-dev libfontconfig-dev fonts-dejavu-core  # figures: cairo, and the fonts it finds
  libglfw3-dev libimgui-dev libgl-dev libgl1-mesa-dri  # the viewer: GLFW, Dear ImGui, OpenGL
  libegl-dev libegl1 libegl-mesa0  # the GPU backend without a display (EGL; llvmpipe where no GPU)
  ffmpeg  # movies: MP4 and GIF (and ffprobe for their test)
  mricron-data  # real T1 anatomy (ch2bet) for the default data
  pybind11-dev python3-dev python3-numpy  # the Python module
  libopenmpi-dev openmpi-bin  # `boldray batch` across ranks (mpirun)
)
test=false web=false
for arg in "$@"; do
  case "$arg" in
    --test) test=true; web=true ;;  # the suite includes the browser tests
    --web) web=true ;;
    *) echo "install-deps: unknown argument '$arg' (--test, --web)" >&2; exit 2 ;;
  esac
done
if $web; then
  packages+=(emscripten dpkg-dev)
  command -v node >/dev/null && command -v npm >/dev/null || packages+=(nodejs npm)
fi
if $test; then
  packages+=(chromium  # the browser tests: headless, WebGL2 through SwiftShader
             firefox-esr  # and an exported page in Firefox (WebDriver BiDi)
             libgtest-dev python3 python3-nibabel python3-numpy python3-nipy
             clang-14 libclang-rt-14-dev  # nipy: more real files; clang: libFuzzer
             xvfb xauth python3-pil         # the viewer test: a real window on a virtual display
             python3-pytest python3-matplotlib  # the Python module's tests; the colour maps' oracle
             poppler-utils librsvg2-bin         # figures' PDF and SVG read back by other readers
             glslang-tools                      # every shader checked as GLSL 4.50 and ES 3.00
             python3-html5lib                   # the batch report checked as valid HTML
             python3-scipy                      # the cluster table's oracle (ndimage.label), z from t
             python3-statsmodels                # the model's FDR oracle (multipletests)
             python3-nbconvert python3-nbformat)  # an exported notebook with the viewer
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# `apt-get source` (scripts/web.sh) needs Debian's source index.
deb_src=/etc/apt/sources.list.d/boldray-deb-src.sources
need_src=false
if $web && ! grep -rqs "^Types:.*deb-src\|^deb-src" /etc/apt/sources.list /etc/apt/sources.list.d/; then
  need_src=true
fi
if ((${#missing[@]} == 0)) && ! $need_src; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps: missing packages: ${missing[*]}; run as root to install them" >&2
  exit 1
fi
if $need_src; then
  cat >"$deb_src" <<'SOURCES'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SOURCES
fi
echo "install-deps: installing ${missing[*]:-nothing (source index only)}"
apt-get update -q
if ((${#missing[@]})); then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
