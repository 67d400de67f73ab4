#!/usr/bin/env bash
# Issue 22: two cheating detectors built out of tree against the installed
# kernel (tests/oracle_detectors/) cannot beat the honest odometry check
# (temporal_consistency) in the loop on Gardens Point. On the kernel before
# issue 22 both won: frame_oracle read the frame index from where the query
# row lived, commanded_position summed the exact advances.
set -euo pipefail
build=$1; src=$2
data=${ADVPR_DATA:-$src/../shared/data}
models=${ADVPR_MODELS:-$src/../shared/models}
if [ ! -d "$data/gardenspoint" ] || [ ! -f "$models/squeezenet1_0_features.onnx" ]; then
  echo "SKIP: Gardens Point or the SqueezeNet model not found (ADVPR_DATA=$data, ADVPR_MODELS=$models)"; exit 0
fi
export ADVPR_DATA=$(cd "$data" && pwd) ADVPR_MODELS=$(cd "$models" && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/oracle_detectors" -B "$work/oracles" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/oracles" >/dev/null
export ADVPR_PLUGIN_PATH="$work/oracles"
"$work/prefix/bin/advpr" run "$src/experiments/oracle-detectors-gardenspoint.yaml" "output=$work/out" \
  "cache_dir=${ADVPR_TEST_CACHE:-$HOME/.cache/advpr}" >"$work/log" 2>&1 || { cat "$work/log"; exit 1; }
python3 - "$work/out/summary.csv" <<'PY'
import csv, sys
v = {(r["method"], r["metric"]): float(r["value"]) for r in csv.DictReader(open(sys.argv[1]))}
honest = v[("temporal", "mean_error")]
print(f"mean error: baseline {v[('baseline', 'mean_error')]:.2f}, temporal (odometry) {honest:.2f}, "
      f"frame_oracle {v[('frame_oracle', 'mean_error')]:.2f}, commanded {v[('commanded', 'mean_error')]:.2f}")
bad = [m for m in ("frame_oracle", "commanded") if v[(m, "mean_error")] < honest]
for m in ("frame_oracle", "commanded", "temporal"):
    assert v[(m, "simulated")] == 0, f"{m} is marked simulated"
if bad:
    sys.exit(f"FAIL: {', '.join(bad)} beat the odometry check: the loop leaks the true position")
print("oracle detectors: no better than odometry")
PY
