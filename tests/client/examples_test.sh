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
# Every one of the 120 frames of 2 s at 60 fps arrives or is counted as a gap (a late tick on a
# busy machine skips a frame), and the connection holds.
read -r frames gaps < <(sed -n 's/^done: \([0-9]*\) frames, \([0-9]*\) gaps, 0 reconnects$/\1 \2/p' "$work/game")
test "$((frames + gaps))" -eq 120
