#!/usr/bin/env bash
# README command 1: install, build, and run the main job on the built-in default data: the
# viewer when there is a display, else (or when no window can be opened) the headless job that
# writes the three modes, a turntable and the whole run as PNGs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DBUILD_TESTING=OFF
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  status=0
  ./build/bin/boldray view --data out || status=$?
  if ((status != 3)); then exit "$status"; fi  # 3: no window could be opened
  echo "main: no window could be opened; running the headless job instead" >&2
fi
./build/bin/boldray demo --out out
