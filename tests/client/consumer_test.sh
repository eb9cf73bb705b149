#!/usr/bin/env bash
# consumer_test.sh BUILD_DIR STRIDERD: installs the build under a temporary prefix, builds
# tests/client/consumer against that prefix with find_package(strider) alone, and runs it against a
# striderd on a free port.
set -euo pipefail
build=$1
striderd=$2
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
work=$(mktemp -d)
trap 'kill "${pid:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
"$striderd" --port 0 --log-level error >"$work/out" &
pid=$!
for _ in $(seq 100); do grep -q listening "$work/out" 2>/dev/null && break; sleep 0.05; done
port=$(sed -n 's/.*tcp=127.0.0.1:\([0-9]*\).*/\1/p' "$work/out")
"$work/build/consumer" "$port"
