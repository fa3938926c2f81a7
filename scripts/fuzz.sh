#!/usr/bin/env bash
# Fuzzes every parser of untrusted input with libFuzzer (clang-14, AddressSanitizer + UBSan) for
# SECONDS of fuzzing in all (default 60, split between the targets; CI runs 60; a longer run:
# `bash scripts/fuzz.sh 3600`). The targets run side by side, one a core, so the wall time is
# about SECONDS / cores. Targets: nifti_fuzzer (NIfTI header, extensions, conversion, and
# the file path with gzip), events_fuzzer (BIDS events.tsv), colormap_fuzzer (colour-map JSON),
# script_fuzzer (the viewer's script parser), scene_fuzzer (scene files, --scene). Seeds are small (a header and a few voxels, short
# texts), so that a second holds thousands of executions; the minimized inputs kept in
# tests/fuzz/corpus/TARGET/ (the nifti fuzzer's in corpus/nifti/) are read as seeds too. The
# targets are built in the sanitizer tree, build-sanitize (scripts/sanitize-build.sh: clang-14,
# AddressSanitizer + UBSan), which scripts/test.sh also runs the suite in. Findings land in
# build-sanitize/fuzz/findings/ and fail the run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
targets=(nifti_fuzzer events_fuzzer colormap_fuzzer script_fuzzer scene_fuzzer)
# The corpus folder each target keeps its minimized findings in, under tests/fuzz/corpus/.
declare -A kept_corpus=([nifti_fuzzer]=nifti [events_fuzzer]=events [colormap_fuzzer]=colormap
                        [script_fuzzer]=script [scene_fuzzer]=scene)
for folder in tests/fuzz/corpus/*/; do  # a kept corpus no target reads is a corpus lost
  name=$(basename "$folder") owner=""
  for target in "${targets[@]}"; do [[ ${kept_corpus[$target]} == "$name" ]] && owner=$target; done
  [[ -n $owner ]] || { echo "fuzz: tests/fuzz/corpus/$name/ is read by no target"; exit 1; }
done
build_log=$(mktemp)
BUILD_TARGET="${targets[*]}" bash scripts/sanitize-build.sh >"$build_log" 2>&1 ||
  { tail -n 40 "$build_log"; echo "fuzz: the fuzz build failed"; exit 1; }
rm -f "$build_log"
work=build-sanitize/fuzz

seeds=$work/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{nifti_fuzzer,events_fuzzer,colormap_fuzzer,script_fuzzer,scene_fuzzer} $work/findings
# NIfTI: each real file Debian ships, cut to its header and first voxels, plain and gzipped.
for f in /usr/lib/python3/dist-packages/nibabel/tests/data/*.nii* \
         /usr/lib/python3/dist-packages/nibabel/tests/data/*.hdr \
         /usr/share/mricron/templates/ch2bet.nii.gz; do
  [[ -f "$f" ]] || continue
  name=$(basename "$f")
  if [[ "$f" == *.gz ]]; then gzip -dc "$f" 2>/dev/null | head -c 1024 >"$seeds/nifti_fuzzer/$name.head" || true
  else head -c 1024 "$f" >"$seeds/nifti_fuzzer/$name.head"; fi
  gzip -c "$seeds/nifti_fuzzer/$name.head" >"$seeds/nifti_fuzzer/$name.head.gz"
done
printf 'onset\tduration\ttrial_type\n0\t20\ttask\n40\t20\ttask\n' >"$seeds/events_fuzzer/blocks.tsv"
printf 'onset\tduration\n1.5\t2\n10\tn/a\n' >"$seeds/events_fuzzer/na.tsv"
printf 'duration\tonset\r\n3\t0\r\n' >"$seeds/events_fuzzer/crlf.tsv"
cp data/colormaps/*.json "$seeds/colormap_fuzzer/"
printf '{"boldray": "scene", "version": 1, "options": {"threshold": "3.1", "colorbar": true, "overlay": ["z.nii.gz:cmap=viridis"], "clip": ["1,0,0,5"], "zoom": 1.5}}\n' \
  >"$seeds/scene_fuzzer/scene.json"
printf 'mode combined\ntime 10.5\ndrag 40 -3 right\nclip 90 0 -5\n# comment\nstate out.json\nquit\n' \
  >"$seeds/script_fuzzer/script.txt"

per=$((seconds / ${#targets[@]} > 0 ? seconds / ${#targets[@]} : 1))
fuzz_one() {  # TARGET: fuzz it for $per seconds; its log in $work/TARGET.log, its status returned
  local target=$1 corpus=$work/corpus/$1 kept=()
  mkdir -p "$corpus"
  [[ -d tests/fuzz/corpus/${kept_corpus[$target]} ]] && kept=("tests/fuzz/corpus/${kept_corpus[$target]}")
  ./build-sanitize/bin/"$target" "$corpus" "$seeds/$target" "${kept[@]}" -max_total_time="$per" \
    -max_len=65536 -rss_limit_mb=2048 -artifact_prefix=$work/findings/ \
    -print_final_stats=1 >"$work/$target.log" 2>&1
}
# One target a core at a time: each still fuzzes for its $per seconds, in a fraction of the wall
# time.
jobs_at_once=$(nproc)
declare -A pid_of=()
failed=()
for target in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= jobs_at_once)); do wait -n || true; done
  fuzz_one "$target" & pid_of[$target]=$!
done
for target in "${targets[@]}"; do wait "${pid_of[$target]}" || failed+=("$target"); done
total=0
for target in "${targets[@]}"; do
  log=$work/$target.log
  if [[ " ${failed[*]} " == *" $target "* ]]; then
    tail -n 30 "$log"
    echo "fuzz: $target found a bug"
    continue
  fi
  runs=$(awk '/stat::number_of_executed_units/ {print $2}' "$log")
  rate=$(awk '/stat::average_exec_per_sec/ {print $2}' "$log")
  echo "fuzz: $target: $runs executions in ${per} s ($rate/s)"
  total=$((total + runs))
done
((${#failed[@]} == 0)) || exit 1
echo "fuzz: $total executions in all, no finding"
