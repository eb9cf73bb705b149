#!/usr/bin/env bash
# python_example_test.sh STRIDERD EXAMPLE: runs the Python client example (python3-websockets) against
# a striderd on free ports and checks what it prints.
set -euo pipefail
work=$(mktemp -d)
trap 'kill "${pid:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT
"$1" --port 0 --log-level error >"$work/out" &
pid=$!
for _ in $(seq 100); do grep -q listening "$work/out" 2>/dev/null && break; sleep 0.05; done
http_port=$(sed -n 's/.*http=127.0.0.1:\([0-9]*\).*/\1/p' "$work/out")
/usr/bin/python3 "$2" 127.0.0.1 "$http_port" 10 | tee "$work/printed"
grep -q "^ik.solve: reached True" "$work/printed"
grep -q "^  l_elbow" "$work/printed"
grep -q "^frame 9 at 0.300 s: " "$work/printed"
grep -q "^stream closed: finished, 10 sent, 0 dropped" "$work/printed"
