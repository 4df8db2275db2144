#!/usr/bin/env bash
# Builds (scripts/setup.sh) and times the 1,000-point drop sweep (scenarios/sweeps/drop_1000.yaml)
# with 1 and 2 workers, 5 runs each, medians, with bare MuJoCo's step rate measured in the same
# runs (about 3 minutes). JSON in build/bench/bench_sweep.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh > /dev/null
./build/bench/baleka_bench --benchmark_filter='BM_DropSweep1000' --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_out=build/bench/bench_sweep.json \
  --benchmark_out_format=json "$@" | grep -E "^(Benchmark|-|BM_.*_median)"
