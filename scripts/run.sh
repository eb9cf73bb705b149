#!/usr/bin/env bash
# README command 1: installs what is missing, builds, and runs the main job: striderd on its
# embedded default humanoid (the thesis's Little), on 127.0.0.1:7600 (TCP) and :7601 (HTTP and
# WebSocket, and the web viewer at http://127.0.0.1:7601/), until Ctrl-C or SIGTERM.
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
bash scripts/install-deps.sh
bash scripts/build.sh build-release Release -DSTRIDER_BUILD_TESTS=OFF >/dev/null
exec build-release/server/striderd --web-root build-release/web "$@"
