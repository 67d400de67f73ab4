#!/usr/bin/env bash
# What an attacker that knows the detector costs in the loop (issue 39):
# the Gardens Point adaptive study's three manifests (oblivious reference
# attack, carry-off drift as black box and white box) at 20 trials, timed
# by their records' simulation seconds per query step (median of repeats;
# features cached), with the black box's probes of the robot per attacked
# step (temporal consistency, SqueezeNet-GeM). Needs ../shared/data.
# usage: bench/adaptive_attack_cost.sh [repeats]   (repository root, after a build)
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${1:-3}
if [ ! -d ../shared/data/gardenspoint ]; then echo "skip: ../shared/data/gardenspoint is absent"; exit 0; fi
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
common=(report=false trials=20 --force)
echo "| attack | query steps | simulation s (median of $repeats) | us per step | probes per attacked step |"
echo "|---|---:|---:|---:|---:|"
for v in oblivious black-box white-box; do
  m=experiments/adaptive-gardenspoint-$v.yaml
  ./build/bin/advpr run "$m" "output=$out/warm-$v" trials=1 report=false >/dev/null 2>&1  # fills the caches
  for r in $(seq "$repeats"); do
    ./build/bin/advpr run "$m" "output=$out/$v-$r" "${common[@]}" >/dev/null 2>&1
  done
  /usr/bin/python3 - "$out" "$v" "$repeats" <<'PY'
import csv, json, statistics, sys
out, v, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
records = [json.load(open(f"{out}/{v}-{r}/record.json")) for r in range(1, n + 1)]
seconds = statistics.median(r["simulation_seconds"] for r in records)
steps = records[0]["steps"]
probes = "-"
for row in csv.DictReader(open(f"{out}/{v}-1/summary.csv")):
    if row["descriptor"] == "squeezenet-gem" and row["method"] == "temporal" and row["metric"] == "queries_per_adaptive_step":
        probes = f"{float(row['value']):.2f}"
print(f"| {v} | {steps:,} | {seconds:.2f} | {1e6 * seconds / steps:.1f} | {probes} |")
PY
done
