#!/usr/bin/env bash
# Fuzzes the NIfTI reader with libFuzzer (clang-14, AddressSanitizer + UBSan) for SECONDS
# (default 60; CI runs 60, a longer run: `bash scripts/fuzz.sh 3600`). Seeds: the real NIfTI
# files Debian ships. Findings land in build-fuzz/findings/ and fail the run.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
CC=clang-14 CXX=clang++-14 BUILD_DIR=build-fuzz BUILD_TYPE=RelWithDebInfo \
  BUILD_TARGET=nifti_fuzzer bash scripts/build.sh -DBUILD_TESTING=OFF -DBOLDRAY_FUZZ=ON -DBOLDRAY_SANITIZE=ON >/dev/null
corpus=build-fuzz/corpus
mkdir -p "$corpus" build-fuzz/findings
for f in /usr/lib/python3/dist-packages/nibabel/tests/data/*.nii* \
         /usr/lib/python3/dist-packages/nibabel/tests/data/*.hdr \
         /usr/share/mricron/templates/ch2bet.nii.gz; do
  [[ -f "$f" ]] && head -c 1048576 "$f" > "$corpus/$(basename "$f")"
done
echo "fuzz: nifti_fuzzer for ${seconds} s"
./build-fuzz/bin/nifti_fuzzer "$corpus" -max_total_time="$seconds" -max_len=1048576 \
  -rss_limit_mb=2048 -artifact_prefix=build-fuzz/findings/ -print_final_stats=1 2>&1 | tail -n 12
