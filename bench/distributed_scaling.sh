#!/usr/bin/env bash
# Wall time of one manifest run by one process (1 and 2 threads), by 2 shard
# processes side by side and by `mpirun -n 2` (1 thread each; ranks take units
# from the shared queue), in alternating rounds (every setup once per round,
# so a slow minute of the machine hits all alike); reports each setup's median
# and the per-round ratios to one process with 1 thread. Writes
# bench/results/distributed_scaling.csv and docs/images/distributed-scaling.png
# (docs/distributed.md).
# usage: ROUNDS=3 bench/distributed_scaling.sh [MANIFEST] [key=value ...]   (from the repository root, after a build)
set -euo pipefail
cd "$(dirname "$0")/.."
manifest=${1:-experiments/table2-nordland.yaml}
shift || true
rounds=${ROUNDS:-3}
advpr=$PWD/build/bin/advpr
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
common=(report=false "cache_dir=$work/cache" "output=$work/out" "$@")
mpi=(mpirun --oversubscribe -n 2)
[ "$(id -u)" -eq 0 ] && mpi=(mpirun --allow-run-as-root --oversubscribe -n 2)
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
"$advpr" run "$manifest" "${common[@]}" trials=2 >/dev/null 2>&1  # fill the feature cache
now() { date +%s.%N; }
mkdir -p bench/results
csv=bench/results/distributed_scaling.csv
echo "round,setup,processes,threads_each,wall_seconds,work_seconds" >"$csv"
measure() {  # round label processes threads command...
  local round=$1 label=$2 procs=$3 threads=$4; shift 4
  rm -rf "$work/out"
  local t0 t1 work_s; t0=$(now)
  "$@" >/dev/null 2>&1
  t1=$(now)
  work_s=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$work/out/record.json")
  units=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['work_units'])" "$work/out/record.json")
  echo "$round,$label,$procs,$threads,$(echo "$t1 - $t0" | bc),$work_s" | tee -a "$csv"
}
shards() {
  "$advpr" run "$manifest" "${common[@]}" threads=1 --shard 1/2 >/dev/null 2>&1 &
  "$advpr" run "$manifest" "${common[@]}" threads=1 --shard 2/2 >/dev/null 2>&1
  wait
  "$advpr" merge "$work/out" >/dev/null 2>&1 || true  # the later shard merged already
}
for round in $(seq 1 "$rounds"); do
  measure "$round" "1 process" 1 1 "$advpr" run "$manifest" "${common[@]}" threads=1
  measure "$round" "1 process" 1 2 "$advpr" run "$manifest" "${common[@]}" threads=2
  measure "$round" "2 shards" 2 1 shards
  if command -v mpirun >/dev/null; then
    measure "$round" "mpirun -n 2" 2 1 "${mpi[@]}" "$advpr" run "$manifest" "${common[@]}" threads=1
  fi
done
/usr/bin/python3 - "$csv" "$manifest" "$units" <<'PY'
import csv, statistics, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
setups = []
for r in rows:
    key = (r["setup"], r["processes"], r["threads_each"])
    if key not in setups:
        setups.append(key)
wall = {k: [float(r["wall_seconds"]) for r in rows if (r["setup"], r["processes"], r["threads_each"]) == k] for k in setups}
base = wall[setups[0]]
print(f"{sys.argv[2]}, {sys.argv[3]} work units, {len(base)} rounds")
print("| setup | processes x threads | median wall (s) | speed-up (median of per-round ratios) |")
print("| --- | --- | --- | --- |")
medians, ratios = [], []
for k in setups:
    per_round = [b / w for b, w in zip(base, wall[k])]
    medians.append(statistics.median(wall[k]))
    ratios.append(statistics.median(per_round))
    print(f"| {k[0]} | {k[1]} x {k[2]} | {medians[-1]:.1f} | {ratios[-1]:.2f} "
          f"({', '.join(f'{x:.2f}' for x in per_round)}) |")
labels = [f"{k[0]}\n{k[1]}x{k[2]} thread(s)" for k in setups]
fig, ax = plt.subplots(figsize=(7, 3.6))
bars = ax.bar(labels, medians, color=["#777", "#4a7", "#47a", "#a74"][: len(setups)])
for b, w, x in zip(bars, medians, ratios):
    ax.text(b.get_x() + b.get_width() / 2, w, f"{w:.1f} s\n{x:.2f}x", ha="center", va="bottom", fontsize=8)
ax.set_ylabel("median wall time (s)")
ax.set_ylim(0, max(medians) * 1.3)
ax.set_title(f"{sys.argv[2].split('/')[-1]} ({sys.argv[3]} units): one process vs two, 2-core machine, "
             f"median of {len(base)} rounds", fontsize=9)
fig.tight_layout()
fig.savefig("docs/images/distributed-scaling.png", dpi=120)
print("docs/images/distributed-scaling.png")
PY
