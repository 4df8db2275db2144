#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (installing clang and its runtime when missing) in
# build-fuzz/ and runs each for FUZZ_SECONDS (default 60) from the committed seed corpus.
# A crash or hang fails the script and leaves its input in build-fuzz/artifacts/: commit it
# under fuzz/regressions/<target>/ so test_fuzz_regressions replays it from then on.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH="${FUZZ_SECONDS:-60}"
# Beyond scripts/setup.sh's packages (declared_packages.py reads this list for build-fuzz/).
PKGS=(clang libclang-rt-14-dev)
source scripts/lib/packages.sh
install_missing "${PKGS[@]}"
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DBALEKA_FUZZ=ON -DBALEKA_BUILD_TESTS=OFF \
  -DBALEKA_BUILD_BENCH=OFF -DBALEKA_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"  # as scripts/sanitize.sh builds
# The targets alone, one per fuzz/fuzz_<name>.cpp (they link the library; the tool and the
# view are not needed).
TARGETS=()
for src in fuzz/fuzz_*.cpp; do
  t=$(basename "$src" .cpp)
  TARGETS+=("${t#fuzz_}")
done
cmake --build build-fuzz -j"$(nproc)" --target "${TARGETS[@]/#/fuzz_}"
# What this build read comes from setup.sh's packages or this script's own.
scripts/declared_packages.py build-fuzz --also scripts/fuzz.sh
export LSAN_OPTIONS=suppressions="$PWD/tests/lsan.supp":print_suppressions=0
mkdir -p build-fuzz/artifacts
for t in "${TARGETS[@]}"; do
  work="build-fuzz/corpus/$t"
  mkdir -p "$work"
  cp -n fuzz/corpus/$t/* "$work"/ 2>/dev/null || true
  [ -d fuzz/regressions/$t ] && cp -n fuzz/regressions/$t/* "$work"/ 2>/dev/null || true
  [ "$t" = scenario_loader ] && cp -n scenarios/*.yaml scenarios/faults/*.yaml "$work"/
  echo "fuzz: $t for ${SECONDS_EACH} s"
  start=$(date +%s)
  dict=(); [ -f fuzz/$t.dict ] && dict=(-dict=fuzz/$t.dict)
  ./build-fuzz/fuzz_$t "${dict[@]}" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix=build-fuzz/artifacts/$t- -print_final_stats=1 "$work" 2> build-fuzz/fuzz_$t.log \
    || { tail -40 build-fuzz/fuzz_$t.log; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" build-fuzz/fuzz_$t.log | sed "s/^/fuzz: $t: /"
  echo "fuzz: $t: $(( $(date +%s) - start )) s"
done
