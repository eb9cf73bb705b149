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
echo "docker/build-image.sh: strider installed under $root/usr/local"
