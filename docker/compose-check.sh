#!/usr/bin/env bash
# docker/compose-check.sh: runs docker/compose.yaml with podman-compose (the images built by
# docker/build.sh) and checks what it promises: the replicas' and nginx's health checks pass; nginx
# serves /readyz and spreads WebSocket connections over all three replicas; a crowd streaming
# through nginx loses no frame while the replica serving one of its streams stops; that replica,
# started again on a new address, is found again by nginx. Then takes it all down. As root, with
# podman as docker/lib.sh runs it and the CNI dnsname plugin for the compose network's DNS.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
source docker/lib.sh
project=strider-check
compose=(podman-compose --podman-args "${podman[*]:1}" --podman-run-args "${limits[*]}" -p "$project" -f docker/compose.yaml)

if ! command -v podman-compose >/dev/null || [[ ! -x /usr/lib/cni/dnsname ]]; then
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends podman-compose \
    golang-github-containernetworking-plugin-dnsname
fi

fail() { echo "docker/compose-check.sh: $*" >&2; exit 1; }
down() {
  "${compose[@]}" down >/dev/null 2>&1 || true
  "${podman[@]}" network rm -f "${project}_default" >/dev/null 2>&1 || true
}
down
trap down EXIT
STRIDER_HTTP_PORT=$(free_ports 1)
export STRIDER_HTTP_PORT
"${compose[@]}" up -d >/dev/null 2>&1 || fail "podman-compose up failed"

get() { http_get "$STRIDER_HTTP_PORT" "$1"; }  # PATH: through nginx
metric() {  # REPLICA NAME: the sum of a metric's samples on one replica
  "${podman[@]}" exec "${project}_striderd_$1" bash -c 'exec 3<>/dev/tcp/127.0.0.1/7601 &&
    printf "GET /metrics HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n" >&3 && cat <&3' |
    awk -v name="$2" '$1 == name || index($1, name "{") == 1 { sum += $2 } END { print sum + 0 }'
}
load() {  # strider-load ARGS... through nginx, from the image, its JSON report
  "${podman[@]}" run --rm "${limits[@]}" --network host localhost/strider:latest \
    strider-load "$@" --port "$STRIDER_HTTP_PORT" --websocket --json 2>/dev/null
}
field() { /usr/bin/python3 -c 'import json, sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"; }

for _ in $(seq 20); do get /readyz 2>/dev/null | grep -q ' 200 ' && break; sleep 0.5; done
get /readyz | grep -q ' 200 ' || fail "/readyz through nginx is not 200"
for container in "${project}"_striderd_{1,2,3} "${project}_nginx_1"; do
  "${podman[@]}" healthcheck run "$container" >/dev/null 2>&1 || fail "$container is not healthy"
done

# 24 connections: the chance that nginx's random choice leaves a replica without one is 2 in 10^4.
report=$(load ik --rate 2400 --connections 24 --seconds 2)
[[ $(field "$report" errors) == 0 && $(field "$report" replies) == 4800 ]] || fail "ik through nginx: $report"
for replica in 1 2 3; do
  (($(metric "$replica" strider_requests_total) > 0)) || fail "replica $replica got no request through nginx"
done
echo "docker/compose-check.sh: 4,800 ik.solve through nginx over 3 replicas, $(field "$report" replies_per_s) replies/s"

# A crowd of 3 streams for 8 s; once they run, the replica of one of them stops (SIGTERM, drain).
load stream --connections 3 --characters 50 --fps 30 --seconds 8 >/tmp/$project-stream.json &
streaming=$!
lost=
for _ in $(seq 10); do
  sleep 0.5
  for replica in 1 2 3; do
    if (($(metric "$replica" strider_streams) > 0)); then lost=$replica; break 2; fi
  done
done
[[ -n $lost ]] || fail "no replica serves a stream"
"${podman[@]}" stop --time 10 "${project}_striderd_$lost" >/dev/null 2>&1
wait "$streaming"
report=$(cat /tmp/$project-stream.json)
rm -f /tmp/$project-stream.json
[[ $(field "$report" errors) == 0 && $(field "$report" gaps) == 0 && $(field "$report" frames) -ge 700 ]] ||
  fail "the streams through nginx, replica $lost stopped: $report"
echo "docker/compose-check.sh: $(field "$report" frames) frames of 3 streams, none lost, while replica $lost stopped"

"${podman[@]}" start "${project}_striderd_$lost" >/dev/null 2>&1
for _ in $(seq 30); do
  load ik --rate 1200 --connections 12 --seconds 1 >/dev/null
  (($(metric "$lost" strider_requests_total) > 0)) && break
done
(($(metric "$lost" strider_requests_total) > 0)) || fail "nginx sends nothing to replica $lost after its restart"
echo "docker/compose-check.sh: replica $lost, restarted, serves through nginx again"
