#!/usr/bin/env bash
# examples_test.sh STRIDERD POSE_REQUEST GAME_SERVER: runs the C++ client examples against a striderd
# on a free port and checks what they print.
set -euo pipefail
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/striderd.sh"
start_striderd "$1"
"$2" 127.0.0.1 "$tcp_port" | tee "$work/pose"
grep -q "reached" "$work/pose"
grep -q "l_elbow" "$work/pose"
"$3" 127.0.0.1 "$tcp_port" 50 2 | tee "$work/game"
grep -q "^second 1: " "$work/game"
grep -q "^done: 120 frames, 0 gaps, 0 reconnects" "$work/game"
