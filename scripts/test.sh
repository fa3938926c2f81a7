#!/usr/bin/env bash
# README command 2: install, build, and run all tests — the Release build with the web page's
# browser tests (its WebAssembly site built by scripts/web.sh), the same suite under
# AddressSanitizer + UndefinedBehaviorSanitizer, then 60 s of fuzzing every parser of untrusted input.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --test

run_suite() {  # BUILD_DIR: runs CTest there, keeping its log for the summary
  (cd "$1" && ctest --output-on-failure --parallel "$(nproc)") | tee "$1/ctest.log"
}
bash scripts/build.sh -DBUILD_TESTING=ON
bash scripts/web.sh build
(cd web && npm ci --no-audit --no-fund)  # playwright-core, pinned by web/package-lock.json
run_suite build
BUILD_DIR=build-sanitize BUILD_TYPE=RelWithDebInfo bash scripts/build.sh -DBUILD_TESTING=ON -DBOLDRAY_SANITIZE=ON
run_suite build-sanitize
bash scripts/fuzz.sh 60

# Every step above stops the script on failure, so reaching here means all of them passed.
passed=$(grep -h "tests failed out of" build/ctest.log build-sanitize/ctest.log | awk '{n += $NF} END {print n}')
echo "tests: ${passed} passed, 0 failed"
