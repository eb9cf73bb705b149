#!/usr/bin/env bash
# consumer_test.sh BUILD_DIR STRIDERD: installs the build under a temporary prefix, builds
# tests/client/consumer against that prefix with find_package(strider) alone, and runs it against a
# striderd on a free port.
set -euo pipefail
build=$1
striderd=$2
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
source "$here/striderd.sh"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
start_striderd "$striderd"
"$work/build/consumer" "$tcp_port"
