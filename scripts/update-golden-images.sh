#!/usr/bin/env bash
# The only way golden images change: re-render them from the current code into
# tests/render/golden/. Look at the new images (and the diff in git) before committing them.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DBUILD_TESTING=ON
BOLDRAY_UPDATE_GOLDEN=1 ./build/bin/boldray_render_tests --gtest_filter='Golden.*'
git status --short tests/render/golden
