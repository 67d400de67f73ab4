#!/usr/bin/env bash
# Query-steps per second of the Table II manifest on Nordland thumbnails
# (one step = one query of one trial of one method). Needs ../shared/data.
# usage: bench/paradigm_throughput.sh [threads]   (from the repository root, after a build)
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-0}
if [ ! -d ../shared/data/nordland64 ]; then echo "skip: ../shared/data/nordland64 is absent"; exit 0; fi
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
# First run fills the feature cache; the measured runs reuse it.
./build/bin/advpr run experiments/table2-nordland.yaml report=false "output=$out/warm" trials=2 >/dev/null 2>&1
for run in 1 2 3; do
  ./build/bin/advpr run experiments/table2-nordland.yaml report=false "output=$out/r$run" "threads=$threads" >/dev/null 2>&1
  /usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"run $run: {r['steps']} steps in {r['simulation_seconds']:.2f} s = {r['steps_per_second']:.0f} steps/s ({r['threads']} threads requested, {r['hardware_threads']} cores)\")" "$out/r$run/record.json"
done
