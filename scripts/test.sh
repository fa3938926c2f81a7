#!/usr/bin/env bash
# README command 2: install, build, and run all tests — the Release build, the same suite under
# AddressSanitizer + UndefinedBehaviorSanitizer, then 60 s of fuzzing the NIfTI reader.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --test
bash scripts/build.sh -DBUILD_TESTING=ON
(cd build && ctest --output-on-failure --parallel "$(nproc)")
BUILD_DIR=build-sanitize BUILD_TYPE=RelWithDebInfo bash scripts/build.sh -DBUILD_TESTING=ON -DBOLDRAY_SANITIZE=ON
(cd build-sanitize && ctest --output-on-failure --parallel "$(nproc)")
bash scripts/fuzz.sh 60
