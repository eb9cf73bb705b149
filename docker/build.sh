#!/usr/bin/env bash
# docker/build.sh: builds the strider image (docker/Dockerfile) with podman and checks it runs:
# /livez, /readyz, the viewer at /, one ik.solve over TCP, and a clean stop on SIGTERM. Prints the
# image's size. Then builds docker/compose.yaml's nginx image (docker/nginx.Dockerfile), which
# docker/compose-check.sh runs. Where no debian:12 image is present (no registry is reachable
# here) it makes one from Debian's packages with debootstrap. As root, with podman as docker/lib.sh
# runs it, builds on the host's network.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
source docker/lib.sh
image=${STRIDER_IMAGE:-localhost/strider:latest}
limits+=(--network host)

missing=()
for tool in podman debootstrap; do command -v "$tool" >/dev/null || missing+=("$tool"); done
if ((${#missing[@]} > 0)); then
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends podman debootstrap runc
fi

if ! "${podman[@]}" image exists docker.io/library/debian:12; then
  base=$(mktemp -d)
  debootstrap --variant=minbase bookworm "$base" >/dev/null
  # As Debian's own slim image: no package caches or lists, documentation or translations.
  rm -rf "$base"/var/cache/apt/* "$base"/var/lib/apt/lists/* "$base"/usr/share/doc/* "$base"/usr/share/man/* \
    "$base"/usr/share/locale/*
  tar -C "$base" -c . | "${podman[@]}" import - docker.io/library/debian:12 >/dev/null
  rm -rf "$base"
fi

# The host's extra CA for npm behind a TLS proxy, and ccache's objects of the builds outside.
secret=()
if [[ -s /etc/ssl/certs/ca-certificates.crt ]]; then secret=(--secret id=extra_ca,src=/etc/ssl/certs/ca-certificates.crt); fi
cache=${CCACHE_DIR:-$HOME/.cache/ccache}
mkdir -p "$cache"
began=$(date +%s)
"${podman[@]}" build --pull=never --format docker "${limits[@]}" "${secret[@]}" -v "$cache:/root/.cache/ccache" \
  -f docker/Dockerfile -t "$image" .
echo "docker/build.sh: built $image in $(($(date +%s) - began)) s, $("${podman[@]}" image inspect --format '{{.Size}}' "$image") bytes"

# Run it on free ports, check it, stop it.
read -r tcp_port http_port < <(free_ports 2)
container=$("${podman[@]}" run -d "${limits[@]}" "$image" striderd --host 127.0.0.1 --port "$tcp_port" --http-port "$http_port" --models /models)
trap '"${podman[@]}" rm -f "$container" >/dev/null 2>&1 || true' EXIT
get() { http_get "$http_port" "$1"; }
for _ in $(seq 100); do get /livez 2>/dev/null | grep -q ' 200 ' && break; sleep 0.1; done
get /livez | grep -q ' 200 ' || { echo "docker/build.sh: /livez does not answer" >&2; exit 1; }
get /readyz | grep -q ' 200 ' || { echo "docker/build.sh: /readyz is not 200" >&2; exit 1; }
get / | grep -q 'src="viewer.js"' || { echo "docker/build.sh: the viewer is not served at /" >&2; exit 1; }
exec 4<>"/dev/tcp/127.0.0.1/$tcp_port"
printf '%s\n' '{"id":1,"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[1.1,5.8,1.4]}}' >&4
read -r -t 10 reply <&4
exec 4<&-
[[ $reply == *'"ok":true'* && $reply == *'"reached":true'* ]] || { echo "docker/build.sh: ik.solve answered $reply" >&2; exit 1; }
[[ $("${podman[@]}" inspect --format '{{.Config.User}}' "$container") == 10001:10001 ]] || { echo "docker/build.sh: not run as 10001" >&2; exit 1; }
"${podman[@]}" stop --time 10 "$container" >/dev/null
status=$("${podman[@]}" inspect --format '{{.State.ExitCode}}' "$container")
[[ $status == 0 ]] || { echo "docker/build.sh: striderd exited $status on SIGTERM" >&2; exit 1; }
echo "docker/build.sh: $image serves /livez, /readyz, the viewer and ik.solve, and stops on SIGTERM"

nginx_image=localhost/strider-nginx:latest
"${podman[@]}" build --pull=never --format docker "${limits[@]}" -f docker/nginx.Dockerfile -t "$nginx_image" docker
echo "docker/build.sh: built $nginx_image, $("${podman[@]}" image inspect --format '{{.Size}}' "$nginx_image") bytes"
