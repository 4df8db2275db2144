#!/usr/bin/env bash
# Installs the Debian packages baleka needs (when missing) and builds it in build/.
# Usage: scripts/setup.sh            (as root, or with sudo available)
set -euo pipefail
cd "$(dirname "$0")/.."

PKGS=(cmake g++ make pkg-config libmujoco-dev libqhull-dev libnlopt-cxx-dev libeigen3-dev libyaml-cpp-dev
      libgtest-dev libbenchmark-dev libosmesa6-dev libpng-dev libglfw3-dev libxrandr-dev libx11-dev xvfb xauth xdotool
      python3-dev python3-numpy python3-pytest pybind11-dev python3-serial)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
