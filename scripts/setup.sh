#!/usr/bin/env bash
# Installs the Debian packages baleka needs (when missing) and builds it in build/.
# Usage: scripts/setup.sh            (as root, or with sudo available)
set -euo pipefail
cd "$(dirname "$0")/.."

# Every package the build and the tests read, each for its own reason (the README's
# Dependencies table): hard dependencies come along, recommended ones do not.
PKGS=(cmake g++ make pkg-config
      libmujoco-dev libqhull-dev libnlopt-cxx-dev libeigen3-dev libyaml-cpp-dev
      libgtest-dev libbenchmark-dev libosmesa6-dev libpng-dev
      libglfw3-dev libxrandr-dev libx11-dev xvfb xauth xdotool
      python3-dev python3-numpy python3-pytest pybind11-dev python3-serial
      mount)
source scripts/lib/packages.sh
install_missing "${PKGS[@]}"

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
