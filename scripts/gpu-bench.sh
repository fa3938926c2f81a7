#!/usr/bin/env bash
# The GPU backend's figures on a machine with a GPU (issue "GPU ray caster"), in one short run:
# the context in use, then `bench --renderer gpu` on both synth datasets at 512² and 1024²
# (EGL's device platform, no X), and the fast CPU renderer at 512² in the same run for the
# ratio. Not part of the tests: CI has no GPU. Usage: scripts/gpu-bench.sh [BOLDRAY] [OUT_DIR]
set -euo pipefail
boldray=${1:-build/bin/boldray}
out=${2:-out/gpu-bench}
mkdir -p "$out"
"$boldray" info --gpu | tee "$out/gpu.txt"
for size in 512x512 1024x1024; do
  "$boldray" bench --renderer gpu --frames-only --runs 3 --frames 200 --size "$size" \
    --data "$out/data" | tee "$out/gpu-$size.md"
done
"$boldray" bench --renderer fast --frames-only --runs 3 --frames 50 --size 512x512 \
  --data "$out/data" | tee "$out/fast-512x512.md"
