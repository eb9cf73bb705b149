#!/usr/bin/env bash
# README command 2: installs what is missing, builds, and runs every test, then the whole suite again
# under AddressSanitizer and UndefinedBehaviorSanitizer and the threaded tests under
# ThreadSanitizer (scripts/sanitize.sh); non-zero on any failure or any sanitizer report.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
bash scripts/install-deps.sh --tests
bash scripts/build.sh build RelWithDebInfo -DSTRIDER_BUILD_TESTS=ON -DSTRIDER_BUILD_BENCH=ON  # benchmarks built, not run
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 300
bash scripts/sanitize.sh address
bash scripts/sanitize.sh thread
