#!/usr/bin/env bash
# Query-steps per second of the paradigm on Nordland thumbnails (one step =
# one query of one trial of one method), the batched matcher against the
# per-query reference path (ADVPR_PER_QUERY_MATCHING=1) in the same
# invocation, with their results compared byte for byte. Needs ../shared/data.
#
# Workloads:
#   issue13  one 512-d descriptor, both speeds advancing 1 frame, 7 methods x
#            10 trials = 250,320 steps (the workload of issue 13)
#   table2   experiments/table2-nordland.yaml as written (two descriptors,
#            fast = 2 frames), 10 trials, no ablation
# usage: bench/paradigm_throughput.sh [threads] [repeats]   (repository root, after a build)
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-0}
repeats=${2:-3}
if [ ! -d ../shared/data/nordland64 ]; then echo "skip: ../shared/data/nordland64 is absent"; exit 0; fi
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
manifest=experiments/table2-nordland.yaml
common=(report=false trials=10 ablation.with_paradigm=false "threads=$threads" --force)
issue13=('descriptors=[{plugin: thumbnail, name: thumbnail-32x16, params: {width: 32, height: 16, patch: 8}}]'
         'scenario.states=[{name: slow, advance: 1}, {name: fast, advance: 1}]')
# Fill the feature cache first; the measured runs reuse it.
./build/bin/advpr run "$manifest" report=false "output=$out/warm" trials=1 ablation.with_paradigm=false >/dev/null 2>&1

summary() {  # record.json -> steps, simulation seconds, steps/s, wall seconds of work
  /usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"{r['steps']} steps, simulation {r['simulation_seconds']:.3f} s = {r['steps_per_second']:,.0f} steps/s, work {r['seconds']:.2f} s\")" "$1"
}
ratio() {  # record.json, process wall seconds -> wall / simulation (issue 13: at most 1.3 with features cached)
  /usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"{float(sys.argv[2]) / r['simulation_seconds']:.2f}\")" "$1" "$2"
}
for workload in issue13 table2; do
  extra=()
  [ "$workload" = issue13 ] && extra=("${issue13[@]}")
  for run in $(seq 1 "$repeats"); do
    for path in batched per_query; do
      flag=0; [ "$path" = per_query ] && flag=1
      start=$EPOCHREALTIME
      ADVPR_PER_QUERY_MATCHING=$flag ./build/bin/advpr run "$manifest" "${common[@]}" "${extra[@]}" \
        "output=$out/$workload-$path" >/dev/null 2>&1
      wall=$(awk "BEGIN { printf \"%.2f\", $EPOCHREALTIME - $start }")
      echo "$workload run $run $path: $(summary "$out/$workload-$path/record.json"), process $wall s ($(ratio "$out/$workload-$path/record.json" "$wall")x simulation)"
    done
    for f in results.json trials.csv table2.csv summary.csv lov_curve.csv; do
      cmp -s "$out/$workload-batched/$f" "$out/$workload-per_query/$f" || { echo "FAIL: $workload $f differs between the paths"; exit 1; }
    done
  done
done
echo "results identical between the batched and the per-query path"
