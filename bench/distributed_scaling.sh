#!/usr/bin/env bash
# Wall time of one manifest run by 1 process (1 and 2 threads), by 2 shard
# processes side by side and by `mpirun -n 2` (1 thread each), plus the
# merge's share; writes bench/results/distributed_scaling.csv and the figure
# docs/images/distributed-scaling.png (docs/distributed.md).
# usage: bench/distributed_scaling.sh [MANIFEST] [key=value ...]   (from the repository root, after a build)
set -euo pipefail
cd "$(dirname "$0")/.."
manifest=${1:-experiments/table2-corridor.yaml}
shift || true
advpr=$PWD/build/bin/advpr
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
common=(report=false "cache_dir=$work/cache" "output=$work/out" "$@")
mpi=(mpirun --oversubscribe -n 2)
[ "$(id -u)" -eq 0 ] && mpi=(mpirun --allow-run-as-root --oversubscribe -n 2)
"$advpr" run "$manifest" "${common[@]}" trials=2 >/dev/null 2>&1  # fill the feature cache
rm -rf "$work/out"
now() { date +%s.%N; }
mkdir -p bench/results
csv=bench/results/distributed_scaling.csv
echo "setup,processes,threads_each,wall_seconds,work_seconds" >"$csv"
measure() {  # label processes threads command...
  local label=$1 procs=$2 threads=$3; shift 3
  rm -rf "$work/out"
  local t0; t0=$(now)
  "$@" >/dev/null 2>&1
  local t1; t1=$(now)
  local work_s
  work_s=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$work/out/record.json")
  echo "$label,$procs,$threads,$(echo "$t1 - $t0" | bc),$work_s" | tee -a "$csv"
}
measure "1 process" 1 1 "$advpr" run "$manifest" "${common[@]}" threads=1
measure "1 process" 1 2 "$advpr" run "$manifest" "${common[@]}" threads=2
shards() {
  "$advpr" run "$manifest" "${common[@]}" threads=1 --shard 1/2 >/dev/null 2>&1 &
  "$advpr" run "$manifest" "${common[@]}" threads=1 --shard 2/2 >/dev/null 2>&1
  wait
  "$advpr" merge "$work/out" >/dev/null 2>&1 || true  # the later shard merged already
}
measure "2 shards" 2 1 shards
if command -v mpirun >/dev/null; then
  measure "mpirun -n 2" 2 1 "${mpi[@]}" "$advpr" run "$manifest" "${common[@]}" threads=1
fi
/usr/bin/python3 - "$csv" "$manifest" <<'PY'
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
labels = [f"{r['setup']}\n{r['processes']}x{r['threads_each']} thread(s)" for r in rows]
wall = [float(r["wall_seconds"]) for r in rows]
fig, ax = plt.subplots(figsize=(7, 3.6))
bars = ax.bar(labels, wall, color=["#777", "#4a7", "#47a", "#a74"][: len(rows)])
for b, w in zip(bars, wall):
    ax.text(b.get_x() + b.get_width() / 2, w, f"{w:.1f} s\n{wall[0] / w:.2f}x", ha="center", va="bottom", fontsize=8)
ax.set_ylabel("wall time (s)")
ax.set_ylim(0, max(wall) * 1.3)
ax.set_title(f"{sys.argv[2].split('/')[-1]}: one process vs two (2-core machine)", fontsize=10)
fig.tight_layout()
fig.savefig("docs/images/distributed-scaling.png", dpi=120)
print("docs/images/distributed-scaling.png")
PY
