#!/usr/bin/env bash
# Installs every Debian package that trimo's build, tests and demo need,
# and the web pages' npm packages (three.js for the viewer; uPlot for the
# reports; playwright-core for the browser tests) into web/node_modules.
# Idempotent: on a machine that has everything it changes nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  clang libclang-rt-14-dev clang-format clang-tidy
  libeigen3-dev libceres-dev
  libboost-dev libboost-system-dev
  libprotobuf-dev protobuf-compiler python3-protobuf
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev liblo-dev
  python3 chromium
)
# Node.js and npm from Debian unless the machine has them already.
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  packages+=(nodejs npm)
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} Debian packages already installed"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The viewer's web packages, pinned by web/package-lock.json.
web="$(dirname "$0")/../web"
if [ ! -f "$web/node_modules/three/build/three.module.js" ] ||
   [ ! -f "$web/node_modules/uplot/dist/uPlot.iife.min.js" ] ||
   [ ! -d "$web/node_modules/playwright-core" ]; then
  echo "install-deps: installing the viewer's npm packages in web/"
  (cd "$web" && npm ci --no-audit --no-fund)
fi
