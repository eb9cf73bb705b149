#!/usr/bin/env bash
# load_test.sh STRIDERD STRIDER_LOAD: strider-load in both modes, briefly, against a striderd on a free
# port; its JSON report must show the load it was asked for, without errors, every frame received
# or counted as a gap (a late tick on a busy machine skips one).
set -euo pipefail
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/striderd.sh"
start_striderd "$1"
"$2" ik --port "$tcp_port" --rate 2000 --connections 2 --seconds 1 --json >"$work/ik.json"
"$2" stream --port "$tcp_port" --connections 2 --characters 50 --fps 30 --seconds 1 --json >"$work/stream.json"
"$2" stream --port "$tcp_port" --connections 1 --characters 10 --fps 30 --seconds 1 --encoding json --poses >"$work/text"
grep -q "^stream: 1 connections, .*: [0-9]* frames .*, 0 errors$" "$work/text"
/usr/bin/python3 - "$work/ik.json" "$work/stream.json" <<'PY'
import json, sys
ik = json.load(open(sys.argv[1]))
stream = json.load(open(sys.argv[2]))
assert ik["mode"] == "ik" and ik["errors"] == 0, ik
assert 1900 <= ik["replies"] <= 2000, ik  # a constant rate for a bounded time
assert 0 < ik["latency_ms"]["p50"] <= ik["latency_ms"]["p99"] <= ik["latency_ms"]["p999"], ik
assert stream["mode"] == "stream" and stream["errors"] == 0 and stream["decoded"] == "header", stream
assert stream["frames"] + stream["gaps"] == 2 * 30 and stream["frames"] > 0, stream
PY
