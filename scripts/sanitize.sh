#!/usr/bin/env bash
# Builds the whole project and its tests with AddressSanitizer + UndefinedBehaviorSanitizer
# in build-asan/ and runs the test suite there (packages: scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DBALEKA_SANITIZE=ON -DBALEKA_BUILD_BENCH=OFF -DBALEKA_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build-asan -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions="$PWD/tests/lsan.supp":print_suppressions=0
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE "slow|view"
