#!/usr/bin/env bash
# A full disk, for real: a small tmpfs (mounting needs root; exits 77, CTest's skip, without
# it). A run that cannot write its files must exit 4, say why, keep the previous result
# byte for byte and leave what it has in DIR.partial/; a sweep must stop with exit 4 (never
# crash) and, once there is room, resume to the results of a run on a roomy disk.
set -uo pipefail
cli="$1"; scenario="$2"; sweep="$3"; work="$4"
rm -rf "$work"; mkdir -p "$work/mnt"
fail() { echo "FAIL: $*"; exit 1; }
# The size of one result, to make a disk that holds one but not two.
"$cli" run "$scenario" --out "$work/probe" > /dev/null || fail "the probe run failed"
kb=$(du -sk "$work/probe" | cut -f1)
size=$(( kb * 3 / 2 ))
if ! mount -t tmpfs -o size=${size}k tmpfs "$work/mnt" 2>/dev/null; then
  echo "SKIP: cannot mount a tmpfs here (needs root)"; exit 77
fi
trap 'umount "$work/mnt" 2>/dev/null' EXIT
dir="$work/mnt/j"
"$cli" run "$scenario" --out "$dir" > /dev/null || fail "the first run did not fit a ${size} KB disk"
sums() { (cd "$dir" && find . -type f -exec md5sum {} + | sort -k2); }
before=$(sums)
"$cli" run "$scenario" --set drive.peak_current_a=50 --out "$dir" > "$work/out" 2> "$work/err"
rc=$?
cat "$work/err"
[ "$rc" -eq 4 ] || fail "a run on a full disk exited $rc, not 4"
grep -q "No space left on device" "$work/err" || fail "the message does not say why"
grep -q "partial results in .*j.partial/" "$work/err" || fail "the message does not say where"
[ "$(sums)" = "$before" ] || fail "the previous result changed"
[ -d "$dir.partial" ] || fail "no $dir.partial/"
ls "$dir".tmp-* > /dev/null 2>&1 && fail "a temporary directory was left behind"
# The sweep, on the disk the partial result has filled.
"$cli" sweep "$sweep" --jobs 1 --out "$work/mnt/s" > /dev/null 2> "$work/err"
rc=$?
cat "$work/err"
[ "$rc" -eq 4 ] || fail "a sweep on a full disk exited $rc, not 4"
grep -q "No space left on device" "$work/err" || fail "the sweep's message does not say why"
rm -rf "$dir.partial" "$dir"
"$cli" sweep "$sweep" --jobs 1 --out "$work/mnt/s" > /dev/null || fail "the resumed sweep failed"
"$cli" sweep "$sweep" --jobs 1 --out "$work/roomy" > /dev/null || fail "the roomy sweep failed"
cmp "$work/mnt/s/results.csv" "$work/roomy/results.csv" || fail "the resumed sweep differs"
echo "disk full: run exit 4, previous result kept, partial kept; sweep exit 4, resumed equal"
