#!/usr/bin/env bash
# Builds the whole project and its tests with AddressSanitizer + UndefinedBehaviorSanitizer
# in build-asan/ and runs the test suite there (packages: scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
# -O1 -g1: what the sanitizers' own documentation suggests (line tables are enough for their
# reports), and a build that takes far less time than -O2 -g on two cores.
cmake -S . -B build-asan -DBALEKA_SANITIZE=ON -DBALEKA_BUILD_BENCH=OFF -DBALEKA_BUILD_PYTHON=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
cmake --build build-asan -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions="$PWD/tests/lsan.supp":print_suppressions=0
# Left out here (they run in scripts/test.sh): the slow and view labels, and four tests that
# run every committed scenario or a whole fit again, code the rest of the suite already runs
# under the sanitizers, at four times the time.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE "slow|view" \
  -E "^(output_checksums|MetricRegistry\.EveryMetricIsProducedInSummaryAndBoundableByExpect|Fit\.RecoversThreeParametersFromARecordingOfTheModel|Fit\.TheFreeSwingRecoversTheMotorsFrictionAndDampingAndTheReach)$"
