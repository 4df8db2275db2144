#!/usr/bin/env bash
# Regenerates the stored output checksums (tests/data/output_checksums.sha256) from the
# current build, keeping the file's comment lines: add a line there saying why each moved.
set -euo pipefail
cd "$(dirname "$0")/.."
src="$PWD"; work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
(cd "$work" && "$src/build/baleka" run "$src"/scenarios/*.yaml "$src"/scenarios/faults/*.yaml > /dev/null)
list=tests/data/output_checksums.sha256
{ grep '^#' "$list"; (cd "$work/out" && sha256sum */trajectory.csv */summary.json); } > "$list.new"
diff <(grep -v '^#' "$list") <(grep -v '^#' "$list.new") | grep '^>' | awk '{print "moved:", $3}' || true
mv "$list.new" "$list"
