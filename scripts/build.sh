#!/usr/bin/env bash
# scripts/build.sh BUILD_DIR BUILD_TYPE [CMAKE_ARGS...]: configures and builds strider.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
build_dir=$1 build_type=$2
shift 2
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" "$@"
cmake --build "$build_dir" --parallel "$(nproc)"
