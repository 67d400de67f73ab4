#!/usr/bin/env bash
# Sharding, merging, MPI and SLURM give results byte-identical to one process
# (issue 12): separate shard processes (the last merges), shards on separate
# folders + `advpr merge`, `mpirun -n 2` on a sweep and on Corridor, the SLURM
# array script with its environment variables, and a rank killed mid-run then
# re-run. Usage: cli_distributed.sh ADVPR SRC WITH_MPI
set -euo pipefail
advpr=$1; src=$2; with_mpi=${3:-OFF}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
compare() { python3 "$src/tests/distributed_compare.py" "$1" "$2"; }
"$advpr" generate-route "$work/route" frames=120 >/dev/null
export ADVPR_ROUTE="$work/route"
manifest="$src/experiments/default.yaml"
args=(trials=24 report=false threads=0 "cache_dir=$work/cache" "output=$work/out")

# One process: the reference.
"$advpr" run "$manifest" "${args[@]}" >/dev/null 2>"$work/log_single"
test -s "$work/out/record.json"
mv "$work/out" "$work/single"

# Three shard processes, one after another: the third completes the parts and merges.
for k in 1 2 3; do "$advpr" run "$manifest" "${args[@]}" --shard "$k/3" >/dev/null 2>"$work/log_shard$k"; done
grep -q "wait for other shards" "$work/log_shard1"
test ! -e "$work/single/parts"
compare "$work/single" "$work/out"
test ! -d "$work/out/parts" || { echo "parts left after merging"; exit 1; }
rm -rf "$work/out"

# Shards that do not share a filesystem: each folder holds only its own parts; merge gathers them.
"$advpr" run "$manifest" "${args[@]}" --shard 1/2 >/dev/null 2>&1
mv "$work/out" "$work/partA"
"$advpr" run "$manifest" "${args[@]}" --shard 2/2 >/dev/null 2>&1
test ! -e "$work/out/record.json"
if "$advpr" merge "$work/out" 2>"$work/err" >/dev/null; then echo "merge without shard 1's parts succeeded"; exit 1; fi
grep -q "have no usable part" "$work/err"
grep -q "missing shards: 1 (of 2)" "$work/err"
# A mistyped part folder is named, not ignored (issue 41, finding 10).
if "$advpr" merge "$work/out" "$work/partB" 2>"$work/err" >/dev/null; then echo "merge with a missing part folder succeeded"; exit 1; fi
grep -q "part folder $work/partB does not exist" "$work/err"
"$advpr" merge "$work/out" "$work/partA" >/dev/null 2>&1
compare "$work/single" "$work/out"
rm -rf "$work/out" "$work/partA"

# A bad --shard is a clear error.
for bad in 4/3 1/3x 3/3/3 0/2 /2 1/ -1/2 2/1000000; do
  if "$advpr" run "$manifest" "${args[@]}" --shard "$bad" 2>"$work/err" >/dev/null; then echo "--shard $bad accepted"; exit 1; fi
  grep -q "expected K/N, whole numbers with 1 <= K <= N <= 999999" "$work/err"  # 2/1000000: the bound is stated (issue 41, finding 10)
done

# SLURM: the array script for each task with the variables SLURM sets, then
# the merge script (tests/slurm_cluster.sh runs them on a real cluster).
for id in 3 1 2; do
  SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=3 ADVPR_SHARDS=3 ADVPR="$advpr" \
    bash "$src/scripts/slurm/array.sbatch" "$manifest" "${args[@]}" >/dev/null 2>"$work/log_slurm$id"
done
grep -q "shard 1/3" "$work/log_slurm1"
grep -q "shard 3/3" "$work/log_slurm3"
if SLURM_ARRAY_TASK_ID=4 ADVPR_SHARDS=3 bash "$src/scripts/slurm/array.sbatch" "$manifest" 2>"$work/err"; then exit 1; fi
grep -q "array task 4 is not a shard of 3" "$work/err"
ADVPR="$advpr" bash "$src/scripts/slurm/merge.sbatch" "$work/out" >/dev/null 2>&1
compare "$work/single" "$work/out"
rm -rf "$work/out"

# A sweep computes what no swept key changes once (issue 42, finding 3): the
# attack ablation is run000's, shared by run001, whose ablation files are
# those of a run of its point alone; shards of the sweep merge to the same bytes.
sweep=(-m scenario.zones=3,4)
"$advpr" run "$manifest" "${args[@]}" "${sweep[@]}" >/dev/null 2>"$work/log_sweep"
mv "$work/out" "$work/single_sweep"
python3 - "$work/single_sweep/plan.json" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["runs"]
ablation = [[u for u in r["units"] if u["study"] == "attack_ablation"] for r in runs]
assert ablation[0] and all(u["shared"] and u["shared_owner"] == -1 for u in ablation[0]), ablation[0]
assert [u["shared"] for u in ablation[1]] == [u["shared"] for u in ablation[0]], "the points share one part per unit"
assert all(u["shared_owner"] == 0 and u["cost"] == 0 for u in ablation[1]), ablation[1]
assert all(not u["shared"] for r in runs for u in r["units"] if u["study"] == "paradigm"), "the paradigm is swept"
PY
test ! -e "$work/single_sweep/parts" || { echo "shared parts left after the sweep"; exit 1; }
"$advpr" run "$manifest" "${args[@]}" scenario.zones=4 >/dev/null 2>&1
for f in ablation.csv ablation_summary.csv ablation.md; do cmp "$work/out/$f" "$work/single_sweep/run001/$f"; done
rm -rf "$work/out"
for k in 2 1; do "$advpr" run "$manifest" "${args[@]}" "${sweep[@]}" --shard "$k/2" >/dev/null 2>&1; done
compare "$work/single_sweep" "$work/out"
rm -rf "$work/out"

if [ "$with_mpi" != "ON" ] || ! command -v mpirun >/dev/null; then
  echo "SKIP the MPI part: advpr built without MPI or no mpirun (install libopenmpi-dev openmpi-bin)"
  exit 0
fi
mpi=(mpirun --oversubscribe -n 2)
[ "$(id -u)" -eq 0 ] && mpi=(mpirun --allow-run-as-root --oversubscribe -n 2)
export OMPI_MCA_btl=self,vader OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none 2>/dev/null || true

# A sweep under mpirun -n 2 against one process.
"${mpi[@]}" "$advpr" run "$manifest" "${args[@]}" "${sweep[@]}" >/dev/null 2>"$work/log_mpi"
compare "$work/single_sweep" "$work/out"
rm -rf "$work/out"

# A rank killed mid-run: mpirun stops, a re-run resumes from the parts on disk.
big=(trials=160 report=false threads=1 "cache_dir=$work/cache" "output=$work/out")
"$advpr" run "$manifest" "${big[@]}" >/dev/null 2>&1
mv "$work/out" "$work/single_big"
"${mpi[@]}" "$advpr" run "$manifest" "${big[@]}" >/dev/null 2>"$work/log_kill" &
launcher=$!
for _ in $(seq 1 600); do
  compgen -G "$work/out/parts/*.part" >/dev/null && break
  sleep 0.05
done
# Match on this test's own output folder: other tests run the same manifest
# in parallel under ctest -j, and killing one of theirs fails them.
victim=$(pgrep -f -- "output=$work/out" | grep -v "^$launcher\$" | tail -1 || true)
[ -n "$victim" ] && kill -9 "$victim" 2>/dev/null || true
wait "$launcher" && { echo "note: the run finished before a rank could be killed"; } || true
test ! -e "$work/out/record.json" || echo "note: record written before the kill"
"${mpi[@]}" "$advpr" run "$manifest" "${big[@]}" >/dev/null 2>"$work/log_rerun"
compare "$work/single_big" "$work/out"
rm -rf "$work/out"

# Corridor (real data) under mpirun -n 2 against one process.
corridor="$src/../shared/data/corridor"
if [ -d "$corridor" ]; then
  c=(trials=10 report=false "cache_dir=$work/cache" "output=$work/out")
  "$advpr" run "$src/experiments/table2-corridor.yaml" "${c[@]}" >/dev/null 2>&1
  mv "$work/out" "$work/single_corridor"
  "${mpi[@]}" "$advpr" run "$src/experiments/table2-corridor.yaml" "${c[@]}" >/dev/null 2>"$work/log_corridor"
  compare "$work/single_corridor" "$work/out"
else
  echo "SKIP the Corridor part: $corridor not found (see README: real data)"
fi
echo "distributed: all comparisons identical"
