#!/usr/bin/env bash
# README command 2: install, build, and run all tests — the Release build with the web page's
# browser tests (its WebAssembly site built by scripts/web.sh), the suite again in the sanitizer
# tree (clang, AddressSanitizer + UndefinedBehaviorSanitizer: scripts/sanitize-build.sh), then
# 60 s of fuzzing every parser of untrusted input from that tree. Each stage's time is printed at
# the end.
# `--quick`: only the Release build's unit and render tests (ctest -L 'unit|render'), a few
# minutes once the compiler cache is warm.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=false
case "${1:-}" in
  "") ;;
  --quick) quick=true ;;
  *) echo "test.sh: unknown argument '$1' (--quick, or nothing for the whole suite)" >&2; exit 2 ;;
esac

stages=()
stage() {  # NAME COMMAND...: runs the command, keeping its time for the summary
  local name=$1 start=$SECONDS
  shift
  "$@"
  stages+=("$name: $((SECONDS - start)) s")
}
run_suite() {  # BUILD_DIR [CTEST ARGS]: runs CTest there, keeping its log for the summary
  local dir=$1
  shift
  (cd "$dir" && ctest --output-on-failure --parallel "$(nproc)" "$@") | tee "$dir/ctest.log"
}
summary() {
  printf 'test.sh: %s\n' "${stages[@]}"
  ccache --show-stats 2>/dev/null | grep -Ei "^ *(hits|misses|cacheable calls)" | sed 's/^ */test.sh: ccache /' || true
  passed=$(grep -h "tests failed out of" "$@" | awk '{n += $NF} END {print n}')
  echo "tests: ${passed} passed, 0 failed"
}

stage install bash scripts/install-deps.sh --test
ccache --zero-stats >/dev/null 2>&1 || true  # the summary's hits and misses are this run's
stage "Release build" bash scripts/build.sh -DBUILD_TESTING=ON
if $quick; then
  stage "Release unit and render tests" run_suite build -L 'unit|render'
  summary build/ctest.log
  exit 0
fi
stage "web build" bash scripts/web.sh build
stage "npm packages" bash -c 'cd web && npm ci --no-audit --no-fund'  # playwright-core, pinned by web/package-lock.json
stage "Release tests" run_suite build
stage "sanitizer build" bash scripts/sanitize-build.sh
stage "sanitizer tests" run_suite build-sanitize
stage fuzzing bash scripts/fuzz.sh 60

# Every step above stops the script on failure, so reaching here means all of them passed.
summary build/ctest.log build-sanitize/ctest.log
