# Sourced by the client tests' scripts: start_striderd STRIDERD [ARGS...] starts a striderd on free
# ports, stopped when the script exits, and sets work (a temporary directory, removed then too),
# tcp_port and http_port.
work=$(mktemp -d)
trap 'kill "${striderd_pid:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT

start_striderd() {
  "$1" --port 0 --log-level error "${@:2}" >"$work/striderd.out" &
  striderd_pid=$!
  for _ in $(seq 100); do grep -q listening "$work/striderd.out" 2>/dev/null && break; sleep 0.05; done
  tcp_port=$(sed -n 's/.*tcp=127.0.0.1:\([0-9]*\).*/\1/p' "$work/striderd.out")
  http_port=$(sed -n 's/.*http=127.0.0.1:\([0-9]*\).*/\1/p' "$work/striderd.out")
}
