#!/usr/bin/env bash
# Builds (scripts/setup.sh) and runs the micro-benchmarks: 5 repetitions, randomly
# interleaved, medians reported; JSON in build/bench/bench.json. Extra arguments go to Google
# Benchmark (e.g. --benchmark_filter=Controller). The 1,000-point sweep: scripts/bench_sweep.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh > /dev/null
./build/bench/baleka_bench --benchmark_filter=-BM_DropSweep1000 --benchmark_repetitions=5 \
  --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=true --benchmark_out=build/bench/bench.json \
  --benchmark_out_format=json "$@" | grep -E "^(Benchmark|-|BM_.*_median)"
