#!/usr/bin/env bash
# README command 1: install, build, and run the main job on the built-in default data.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DBUILD_TESTING=OFF
./build/bin/boldray demo --out out
