#!/usr/bin/env bash
# installed_viewer_test.sh BUILD_DIR: installs the build under a temporary prefix and fetches / from
# the installed striderd, given no --web-root: it must serve the viewer installed beside it.
set -euo pipefail
build=$1
source "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/../client/striderd.sh"
prefix="$work/some where/prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
start_striderd "$prefix/bin/striderd"
exec 3<>"/dev/tcp/127.0.0.1/$http_port"
printf 'GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n' >&3
page=$(cat <&3)
grep -q '^HTTP/1.1 200' <<<"$page" || { echo "GET / from the installed striderd: ${page%%$'\r'*}" >&2; exit 1; }
grep -q 'src="viewer.js"' <<<"$page" || { echo "GET / from the installed striderd is not the viewer" >&2; exit 1; }
