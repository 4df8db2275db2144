#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh) and runs the main job: every committed scenario
# (the thesis experiments), results in out/<scenario>/, and one table of headline numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
./build/baleka run scenarios/*.yaml
