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
# A fit on a full disk stops at its first evaluation that cannot be stored, not at its end,
# and every line it did store holds (a rerun with room replays them).
umount "$work/mnt"
mount -t tmpfs -o size=24k tmpfs "$work/mnt" || fail "cannot mount the fit's small tmpfs"
rec="$work/rec.csv"
awk 'BEGIN { print "t,body_z"; for (i = 0; i < 200; i++) printf "%.3f,0.5\n", i * 0.001 }' > "$rec"
cat > "$work/f.fit.yaml" <<FIT
name: full
scenarios: [{name: s, file: $scenario, set: {duration_s: 0.7}}]
parameters: [{key: model.guide_friction_n, lo: 0, hi: 2, start: 0.66}]
targets: [{scenario: s, series: $rec, columns: {body_z: 0.01}}]
optimizer: {max_evaluations: 200}
FIT
"$cli" fit "$work/f.fit.yaml" --jobs 1 --out "$work/mnt/f" > /dev/null 2> "$work/err"
rc=$?
cat "$work/err"
[ "$rc" -eq 4 ] || fail "a fit on a full disk exited $rc, not 4"
grep -q "evaluations.csv: No space left on device" "$work/err" || fail "the fit's message does not say why"
stored=$(($(wc -l < "$work/mnt/f/evaluations.csv") - 1))
[ "$stored" -lt 20 ] || fail "the fit went on after its disk was full ($stored evaluations stored)"
cp -r "$work/mnt/f" "$work/f_room"
"$cli" fit "$work/f.fit.yaml" --jobs 1 --out "$work/f_room" > "$work/out" 2>&1 \
  || { cat "$work/out"; fail "the fit with room failed"; }
grep -q "evaluations (0 from the cache)" "$work/out" && fail "the stored evaluations did not replay"
echo "disk full: run exit 4, previous result kept, partial kept; sweep exit 4, resumed equal;" \
  "fit exit 4 after $stored evaluations, which replay"
