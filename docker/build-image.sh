#!/usr/bin/env bash
# docker/build-image.sh ROOT: the image's build steps. Installs the build dependencies, builds a
# Release strider, installs it under ROOT/usr/local and checks that the installed programs run.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
root=$(readlink -f "$1")
bash scripts/install-deps.sh
bash scripts/build.sh build-image Release -DSTRIDER_BUILD_TESTS=OFF -DCMAKE_INSTALL_PREFIX=/usr/local
DESTDIR=$root cmake --install build-image
"$root/usr/local/bin/strider" info >/dev/null
"$root/usr/local/bin/striderd" --version >/dev/null
# The installed striderd serves the installed viewer, found beside it.
log=$(mktemp)
"$root/usr/local/bin/striderd" --port 0 --log-level error >"$log" &
trap 'kill $! 2>/dev/null || true; rm -f "$log"' EXIT
for _ in $(seq 100); do grep -q listening "$log" && break; sleep 0.05; done
http_port=$(sed -n 's/.*http=127.0.0.1:\([0-9]*\).*/\1/p' "$log")
exec 3<>"/dev/tcp/127.0.0.1/$http_port"
printf 'GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n' >&3
grep -q 'src="viewer.js"' <&3 || { echo "docker/build-image.sh: the installed striderd does not serve the viewer" >&2; exit 1; }
echo "docker/build-image.sh: strider installed under $root/usr/local"
