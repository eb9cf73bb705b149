#!/usr/bin/env bash
# scripts/build.sh BUILD_DIR BUILD_TYPE [CMAKE_ARGS...]: configures and builds strider.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
build_dir=$1 build_type=$2
shift 2
# With ccache, builds of the same type share their objects whatever their directory: the test
# build's, the image's and scripts/run.sh's Release builds compile each source once.
launcher=()
if command -v ccache >/dev/null; then
  # ccache keys on the locale too: one for every build, on the machine and in the image's.
  export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1 LANG=C.UTF-8
  unset LC_ALL LC_CTYPE LC_MESSAGES
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" "${launcher[@]}" "$@"
cmake --build "$build_dir" --parallel "$(nproc)"
