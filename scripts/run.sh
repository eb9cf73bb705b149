#!/usr/bin/env bash
# README command 1: installs what is missing, builds, and runs the main job: the strider tool
# printing a sampled pose of the embedded default humanoid (the thesis's Little).
set -euo pipefail
cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.."
bash scripts/install-deps.sh
bash scripts/build.sh build-release Release -DSTRIDER_BUILD_TESTS=OFF >/dev/null
build-release/cli/strider info
exec build-release/cli/strider fk --random 1
