#!/usr/bin/env bash
# README command 2: installs what is missing, builds, and runs every test; non-zero on any failure.
# The sanitizer phases (scripts/sanitize.sh address, then thread) are not yet part of it: under
# AddressSanitizer at -O0 a timing test still failed (see issue 14's notes); run them by hand.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
bash scripts/install-deps.sh --tests
bash scripts/build.sh build RelWithDebInfo -DSTRIDER_BUILD_TESTS=ON
ctest --test-dir build --output-on-failure --parallel "$(nproc)" --timeout 300
