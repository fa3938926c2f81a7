#!/usr/bin/env bash
# Configures and builds boldray into BUILD_DIR (default: build); BUILD_TYPE (Release) and
# BUILD_TARGET (all; several separated by spaces) as named. Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
# Through ccache when it is installed (install-deps.sh installs it), its cache in the default
# place (~/.cache/ccache): a clean clone in another folder reuses it too, since paths under the
# checkout are hashed relative to it (base_dir) and debug info does not name the build folder
# (no hash_dir; the build folders lie at the same place in every checkout). Depend mode: on a miss
# the includes come from the compiler's own dependency file (Ninja asks for one), not from a
# second, preprocessing run.
launcher=()
if command -v ccache >/dev/null; then
  ccache_run="env;CCACHE_BASEDIR=$PWD;CCACHE_NOHASHDIR=1;CCACHE_DEPEND=1;ccache"
  launcher=("-DCMAKE_CXX_COMPILER_LAUNCHER=$ccache_run" "-DCMAKE_C_COMPILER_LAUNCHER=$ccache_run")
fi
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "${launcher[@]}" "$@"
# shellcheck disable=SC2086  # BUILD_TARGET may name several targets
cmake --build "$build_dir" --parallel "$(nproc)" ${BUILD_TARGET:+--target $BUILD_TARGET}
