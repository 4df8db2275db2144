#!/usr/bin/env bash
# Builds (scripts/setup.sh) and regenerates docs/physics.md: every committed scenario under each
# physics setting against the 0.05 ms reference, with each setting's cost on one core (about a
# minute on two cores). Extra arguments go to baleka_physics_table (see its --help).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh > /dev/null
./build/bench/baleka_physics_table --out docs/physics.md "$@"
