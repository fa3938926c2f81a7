#!/usr/bin/env bash
# Builds the sanitizer tree, build-sanitize: clang-14 with AddressSanitizer + UBSan
# (RelWithDebInfo), the library, its tests, the CLI (with the viewer) and the libFuzzer targets of
# every parser — one tree for both the sanitized suite (scripts/test.sh) and the fuzz run
# (scripts/fuzz.sh). Not the Python module: a sanitized module would need ASan's runtime
# preloaded into the interpreter, so its tests run in the Release tree only. BUILD_TARGET as in
# scripts/build.sh (default: everything).
set -euo pipefail
cd "$(dirname "$0")/.."
# Line tables only, not full debug info: what a sanitizer's report needs (file:line in each
# frame), at a fraction of the compile and link time.
CC=clang-14 CXX=clang++-14 BUILD_DIR=build-sanitize BUILD_TYPE=RelWithDebInfo \
  bash scripts/build.sh -DBUILD_TESTING=ON -DBOLDRAY_SANITIZE=ON -DBOLDRAY_FUZZ=ON \
  -DBOLDRAY_PYTHON=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG" "$@"
