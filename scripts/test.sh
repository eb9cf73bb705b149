#!/usr/bin/env bash
# README command 2: installs what is missing, builds, and runs every test, then the whole suite again
# under AddressSanitizer and UndefinedBehaviorSanitizer and the threaded tests under
# ThreadSanitizer (scripts/sanitize.sh); non-zero on any failure or any sanitizer report.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
bash scripts/install-deps.sh --tests
# Release, as the image and scripts/run.sh build: what is tested is what ships, and ccache (when
# installed) compiles the image's sources once for both. The benchmarks are built, not run.
bash scripts/build.sh build Release -DSTRIDER_BUILD_TESTS=ON -DSTRIDER_BUILD_BENCH=ON
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 300
bash scripts/sanitize.sh address
bash scripts/sanitize.sh thread
