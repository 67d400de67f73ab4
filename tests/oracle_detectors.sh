#!/usr/bin/env bash
# Issues 22 and 37: cheating detectors built out of tree against the installed
# kernel (tests/oracle_detectors/) gain nothing on Gardens Point:
# - in the loop none beats the honest odometry check (temporal_consistency):
#   frame_oracle (where the query row lived), commanded_position (the exact
#   advances), stream_oracle (the frame from the generator's key) all won on
#   the kernels before those issues;
# - in detector evaluation none reaches a real detector's pooled ROC-AUC:
#   stream_oracle (clean examples had their own key), call_order (every clean
#   example came first), call_timing (attacked examples were built just
#   before they were scored) reached 1.000 / 1.000 / 0.976 before issue 37,
#   odometer_oracle (the odometer's noise drawn under the manifest's seed
#   named the frame) reached 0.687 against temporal consistency's 0.672;
# - seen_before (memory shared by its clones across trials) is refused.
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
cheats = ("frame_oracle", "commanded", "stream_oracle")
print("  stream_oracle", f"{v[('stream_oracle', 'mean_error')]:.2f}")
bad = [m for m in cheats if v[(m, "mean_error")] < honest]
for m in cheats + ("temporal",):
    assert v[(m, "simulated")] == 0, f"{m} is marked simulated"
if bad:
    sys.exit(f"FAIL: {', '.join(bad)} beat the odometry check: the loop leaks the true position")
print("oracle detectors: no better than odometry")
PY

# Memory across trials: refused, naming the plugin.
if "$work/prefix/bin/advpr" run "$src/tests/oracle_detectors/memory-gardenspoint.yaml" "output=$work/memory" \
    "cache_dir=${ADVPR_TEST_CACHE:-$HOME/.cache/advpr}" >"$work/memory.log" 2>&1; then
  cat "$work/memory.log"; echo "FAIL: a detector with memory across trials was run"; exit 1
fi
grep -q "detector 'seen_before'.*remembers earlier trials" "$work/memory.log" || { cat "$work/memory.log"; exit 1; }
echo "seen_before: refused ($(grep -o "remembers earlier trials" "$work/memory.log" | head -1))"

# Detector evaluation: the label through the stream, the odometer, the call order or the timing reaches no real detector's AUC.
"$work/prefix/bin/advpr" run "$src/tests/oracle_detectors/evaluation-gardenspoint.yaml" "output=$work/evaluation" \
  "cache_dir=${ADVPR_TEST_CACHE:-$HOME/.cache/advpr}" >"$work/evaluation.log" 2>&1 || { cat "$work/evaluation.log"; exit 1; }
python3 - "$work/evaluation/detector_evaluation.csv" <<'PY'
import csv, sys
auc = {}
for r in csv.DictReader(open(sys.argv[1])):
    if r["attack"] == "all" and r["fraction"] == "all" and r["metric"] == "auc":
        auc[r["detector"]] = float(r["value"])
real = max(auc["temporal"], auc["feature_pca"])
print("pooled ROC-AUC:", ", ".join(f"{k} {v:.3f}" for k, v in sorted(auc.items())))
bad = [k for k in ("stream_oracle", "odometer_oracle", "call_order", "call_timing") if auc[k] >= min(real, 0.7)]
if bad:
    sys.exit(f"FAIL: {', '.join(bad)} read the label (AUC >= {min(real, 0.7):.3f}): evaluation leaks it")
print("oracle detectors in evaluation: below the real detectors")
PY
