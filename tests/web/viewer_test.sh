#!/usr/bin/env bash
# viewer_test.sh STRIDERD WEB_ROOT NODE_MODULES SCREENSHOT: serves the built web viewer from a
# striderd on free ports and drives it in headless Chromium (viewer_test.cjs).
set -euo pipefail
here=$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")
source "$here/../client/striderd.sh"
start_striderd "$1" --web-root "$2"
mkdir -p "$(dirname "$4")"
NODE_PATH=$3 node "$here/viewer_test.cjs" "http://127.0.0.1:$http_port/" "$4"
