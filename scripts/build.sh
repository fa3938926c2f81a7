#!/usr/bin/env bash
# Configures and builds boldray into BUILD_DIR (default: build); BUILD_TYPE (Release) and
# BUILD_TARGET (all; several separated by spaces) as named. Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@"
# shellcheck disable=SC2086  # BUILD_TARGET may name several targets
cmake --build "$build_dir" --parallel "$(nproc)" ${BUILD_TARGET:+--target $BUILD_TARGET}
