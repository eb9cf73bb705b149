#!/usr/bin/env bash
# load_test.sh STRIDERD STRIDER_LOAD: strider-load in both modes, briefly, against a striderd on a free
# port; its JSON report must show the load it was asked for, without errors or gaps.
set -euo pipefail
work=$(mktemp -d)
trap 'kill "${pid:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT
"$1" --port 0 --log-level error >"$work/out" &
pid=$!
for _ in $(seq 100); do grep -q listening "$work/out" 2>/dev/null && break; sleep 0.05; done
port=$(sed -n 's/.*tcp=127.0.0.1:\([0-9]*\).*/\1/p' "$work/out")
"$2" ik --port "$port" --rate 2000 --connections 2 --seconds 1 --json >"$work/ik.json"
"$2" stream --port "$port" --connections 2 --characters 50 --fps 30 --seconds 1 --json >"$work/stream.json"
"$2" stream --port "$port" --connections 1 --characters 10 --fps 30 --seconds 1 --encoding json >"$work/text"
grep -q "^stream: 1 connections, .*: 30 frames" "$work/text"
/usr/bin/python3 - "$work/ik.json" "$work/stream.json" <<'PY'
import json, sys
ik = json.load(open(sys.argv[1]))
stream = json.load(open(sys.argv[2]))
assert ik["mode"] == "ik" and ik["errors"] == 0, ik
assert 1900 <= ik["replies"] <= 2000, ik  # a constant rate for a bounded time
assert 0 < ik["latency_ms"]["p50"] <= ik["latency_ms"]["p99"] <= ik["latency_ms"]["p999"], ik
assert stream["mode"] == "stream" and stream["errors"] == 0 and stream["gaps"] == 0, stream
assert stream["frames"] == 2 * 30, stream
PY
