#!/usr/bin/env bash
# install-deps.sh [--tests]: installs the Debian 12 packages strider builds with, and with --tests
# also those only its tests need. Idempotent: packages already present are skipped, and
# apt-get runs (update first) only when something is missing.
set -euo pipefail

packages=(
  g++ cmake make
  libboost1.81-dev nlohmann-json3-dev libtinyxml2-dev libglm-dev catch2
  liborocos-kdl-dev  # benchmarks and cross-checks only: the peer we measure against
)
# The web viewer is bundled with npm; a machine with a Node.js of its own keeps it.
if ! command -v npm >/dev/null; then packages+=(nodejs npm); fi
if [[ ${1:-} == --tests ]]; then
  packages+=(
    python3-jsonschema  # proto/check_examples.py validates the protocol's examples
    python3-websockets  # the Python client example and its test
    chromium fonts-liberation  # the web viewer's test drives it headless
    ccache  # the test command's builds and the image's share their objects (scripts/build.sh)
    nginx-light  # replicas behind nginx (tests/client/replicas_test.cpp)
  )
fi

missing=()
for package in "${packages[@]}"; do
  if [[ $(dpkg-query -W -f='${Status}' "$package" 2>/dev/null) != "install ok installed" ]]; then
    missing+=("$package")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=()
if ((EUID != 0)); then sudo=(sudo); fi
"${sudo[@]}" apt-get update -q
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
