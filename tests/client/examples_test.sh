#!/usr/bin/env bash
# examples_test.sh STRIDERD POSE_REQUEST GAME_SERVER: runs the C++ client examples against a striderd
# on a free port and checks what they print.
set -euo pipefail
work=$(mktemp -d)
trap 'kill "${pid:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT
"$1" --port 0 --log-level error >"$work/out" &
pid=$!
for _ in $(seq 100); do grep -q listening "$work/out" 2>/dev/null && break; sleep 0.05; done
port=$(sed -n 's/.*tcp=127.0.0.1:\([0-9]*\).*/\1/p' "$work/out")
"$2" 127.0.0.1 "$port" | tee "$work/pose"
grep -q "reached" "$work/pose"
grep -q "l_elbow" "$work/pose"
"$3" 127.0.0.1 "$port" 50 2 | tee "$work/game"
grep -q "^second 1: " "$work/game"
grep -q "^done: 120 frames, 0 gaps, 0 reconnects" "$work/game"
