#!/usr/bin/env bash
# README command 2: installs what is missing, builds, and runs every test; then builds again with
# sanitizers and runs the tests under them (scripts/sanitize.sh). Non-zero on any failure or report.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
bash scripts/install-deps.sh --tests
bash scripts/build.sh build RelWithDebInfo -DSTRIDER_BUILD_TESTS=ON
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 300
bash scripts/sanitize.sh address  # AddressSanitizer and UndefinedBehaviorSanitizer: every test
bash scripts/sanitize.sh thread   # ThreadSanitizer: the tests that run threads or start a striderd
