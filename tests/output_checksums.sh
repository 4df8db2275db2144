#!/usr/bin/env bash
# Every committed scenario's trajectory.csv and summary.json against the stored checksums
# (tests/data/output_checksums.sha256): a change that moves any output fails here until the
# list is regenerated (scripts/update_checksums.sh) with the reason.
set -euo pipefail
cli="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"; cd "$work"
"$cli" run "$src"/scenarios/*.yaml "$src"/scenarios/faults/*.yaml > run.log 2>&1 || { cat run.log; exit 1; }
grep -v '^#' "$src/tests/data/output_checksums.sha256" > expected.sha256
n_expected=$(wc -l < expected.sha256)
n_now=$(cd out && ls -1 */trajectory.csv */summary.json | wc -l)
[ "$n_expected" -eq "$n_now" ] || { echo "FAIL: $n_now outputs, the list has $n_expected (a scenario added or removed?)"; exit 1; }
(cd out && sha256sum --check --quiet ../expected.sha256) || { echo "FAIL: outputs moved (above); if on purpose, run scripts/update_checksums.sh and say why"; exit 1; }
echo "output checksums: $n_now files of $(ls out | wc -l) scenarios unchanged"
