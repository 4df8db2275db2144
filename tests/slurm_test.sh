#!/usr/bin/env bash
# A sweep as a Slurm job array on the local cluster (scripts/slurm_setup.sh): submit with
# `baleka sweep --slurm --submit`, wait, merge the shards, and compare with a local run byte
# for byte. Exits 77 (CTest: skipped) with the reason when no Slurm cluster answers.
set -euo pipefail
cli="$1"; sweep="$2"; work="$3"
if ! command -v sbatch >/dev/null 2>&1; then echo "SKIP: sbatch is not installed (run scripts/slurm_setup.sh as root)"; exit 77; fi
if ! sinfo -h -o '%T' 2>/dev/null | grep -qE 'idle|mix|alloc'; then
  echo "SKIP: no Slurm node is up (run scripts/slurm_setup.sh as root)"; exit 77
fi
rm -rf "$work"; mkdir -p "$work"
"$cli" sweep "$sweep" --slurm --shards 3 --out "$work/slurm" --submit
name=$(grep -m1 '^name:' "$sweep" | awk '{print $2}')
for i in $(seq 1 300); do
  if [ -z "$(squeue -h -n "baleka-$name" 2>/dev/null)" ]; then break; fi
  sleep 1
done
[ -z "$(squeue -h -n "baleka-$name")" ] || { echo "FAIL: the job array did not finish in 300 s"; squeue; exit 1; }
ls "$work/slurm"
for k in 0 1 2; do
  [ -f "$work/slurm/shard-$k/results.csv" ] || { echo "FAIL: shard $k wrote nothing"; cat "$work"/slurm/slurm-*_"$k".out || true; exit 1; }
done
"$cli" sweep merge "$work"/slurm/shard-* --out "$work/merged"
"$cli" sweep "$sweep" --out "$work/local"
cmp "$work/merged/results.csv" "$work/local/results.csv"
echo "slurm sweep: $(($(wc -l < "$work/merged/results.csv") - 1)) points over 3 array tasks, merged results equal the local run"
