#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh) and runs the main job: a closed-loop drop of the
# leg from 0.5 m through the drives and the bus, results in out/drop/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
./build/baleka drop --height 0.5 --out out/drop
