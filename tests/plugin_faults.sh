#!/usr/bin/env bash
# Issue 22 on the synthetic route: a plugin that crashes or throws is named
# with where in the run it failed; check-plugin reports each fault on one
# line and goes on; learned models carry provenance and are refused for
# anything else; a calibration traverse holds training out of the loop; the
# detector scores include the tuning split.
set -euo pipefail
advpr=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
faulty=$(cd "$(dirname "$advpr")/../lib/test-fixtures-faulty" && pwd)
"$advpr" generate-route "$work/route" frames=120 >/dev/null
"$advpr" generate-route "$work/other" frames=120 seed=8 >/dev/null  # the default seed is 7: another traverse needs another
export ADVPR_ROUTE="$work/route"
common=(trials=2 report=false "cache_dir=$work/cache")
method() { echo "methods=[{name: $1, detector: {plugin: $2, params: {$3}}, navigator: {plugin: fixed, params: {state: fast}}}]"; }
expect_failure() {  # expect_failure NAME PATTERN... -- the last run's stderr in $work/err
  local name=$1; shift
  for pattern in "$@"; do
    grep -qF -- "$pattern" "$work/err" || { echo "$name: stderr lacks '$pattern'"; cat "$work/err"; exit 1; }
  done
}

# 1. A segfault and an exception inside detect(): status, plugin, library, method, descriptor, trial, step.
for fault in segfault throwing; do
  set +e
  "$advpr" run "$src/experiments/default.yaml" "plugin_path=[$faulty]" "$(method crash ${fault}_detector '')" \
    "${common[@]}" threads=1 "output=$work/$fault" >/dev/null 2>"$work/err"
  status=$?
  set -e
  [ "$status" -ne 0 ] || { echo "$fault: advpr run exited 0"; exit 1; }
  expect_failure "$fault" "detector plugin '${fault}_detector' ($faulty/libfaulty_detectors.so) in detect()" \
    "method 'crash'" "descriptor 'thumbnail-32x24'" "trial 0" "step 3"
  [ ! -e "$work/$fault/trials.csv" ] || { echo "$fault: a crashed run wrote trials.csv"; exit 1; }
done
grep -q "fatal signal SIGSEGV" "$work/err" && { echo "the throwing detector's message says SIGSEGV"; exit 1; }

# 2. check-plugin: every plugin of the library checked, one line per fault, NaN as NaN.
set +e
"$advpr" check-plugin "$faulty/libfaulty_detectors.so" >"$work/check" 2>/dev/null
status=$?
set -e
[ "$status" -eq 1 ] || { echo "check-plugin: status $status for failing plugins"; cat "$work/check"; exit 1; }
grep -q "3 plugins checked, 3 failing" "$work/check" || { cat "$work/check"; exit 1; }
grep -q "segfault_detector: the detector clone-determinism check crashed (Segmentation fault)" "$work/check" || { cat "$work/check"; exit 1; }
grep -q "nan_detector: non-finite score (nan) at step 3 -- " "$work/check" || { cat "$work/check"; exit 1; }
grep -q "not deterministic" "$work/check" && { echo "a NaN was called non-determinism"; cat "$work/check"; exit 1; }
lines=$(wc -l <"$work/check")
[ "$lines" -lt 20 ] || { echo "check-plugin printed $lines lines for three faulty detectors"; cat "$work/check"; exit 1; }

# 3. One model per (detector, descriptor) under a named path, each refused for anything else.
"$advpr" run "$src/experiments/default.yaml" "$(method integrity integrity_monitor "model: $work/m.yml")" \
  "${common[@]}" "output=$work/models" >/dev/null 2>&1
for d in thumbnail-32x24 hog-64x48; do
  grep -q "descriptor: $d" "$work/m--$d.yml" || { echo "model for $d lacks its provenance"; exit 1; }
done
cp "$work/m--thumbnail-32x24.yml" "$work/saved.yml"
refused() {  # refused NAME PATTERN: the run with the named model fails, naming the file
  set +e
  "$advpr" run "$src/experiments/default.yaml" "$(method integrity integrity_monitor "model: $work/m.yml${3:-}")" \
    "${common[@]}" "output=$work/refused" --force >/dev/null 2>"$work/err"
  local status=$?
  set -e
  [ "$status" -ne 0 ] || { echo "$1: the run used the model"; exit 1; }
  expect_failure "$1" "$work/m--thumbnail-32x24.yml" "$2"
  cp "$work/saved.yml" "$work/m--thumbnail-32x24.yml"
}
cp "$work/m--hog-64x48.yml" "$work/m--thumbnail-32x24.yml"
refused "another descriptor's model" "trained for descriptor 'hog-64x48', but is being used for descriptor 'thumbnail-32x24'"
refused "another classifier" "is a logistic_regression classifier, but this detector is configured with classifier: random_trees" \
  ", classifier: random_trees"
sed -i '/^mean:/,/^scale:/{/^scale:/!d}' "$work/m--thumbnail-32x24.yml"
refused "a truncated model" "has no 'mean' section"
python3 - "$work/m--thumbnail-32x24.yml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
head, tail = text.split("learnt_thetas", 1)
open(sys.argv[1], "w").write(head + "learnt_thetas" + re.sub(r"data: \[ [-0-9.e+]+", "data: [ .Nan", tail, count=1))
PY
refused "NaN weights" "weights hold NaN or infinite values"

# 4. A calibration traverse: training and thresholds there, recorded in the model and the report;
#    the scores include the tuning split.
"$advpr" run "$src/experiments/detector-evaluation-default.yaml" "dataset.calibration={images: $work/other/query, glob: '*.png'}" \
  "$(method integrity integrity_monitor '')" "evaluation.bootstrap=50" "${common[@]}" "output=$work/held_out" >/dev/null 2>&1
grep -q "protocol: \"held-out traverse" "$work/held_out/detectors/integrity--thumbnail-32x24.yml"
grep -q "Protocol: held-out traverse" "$work/held_out/detector_evaluation.md"
grep -q ",tune,0," "$work/held_out/detector_scores.csv"
evaluated=$(grep -c ",integrity,clean,0,[0-9]*,evaluation," "$work/held_out/detector_scores.csv")
[ "$evaluated" -eq 240 ] || { echo "held out: $evaluated clean evaluation scores, expected every query of both descriptors (240)"; exit 1; }
# 5. Leave one attack family out: the model trains without it, says so, and evaluation still scores it.
"$advpr" run "$src/experiments/detector-evaluation-default.yaml" calibration.held_out_family=flat \
  "$(method integrity integrity_monitor '')" "evaluation.bootstrap=50" "${common[@]}" "output=$work/family" >/dev/null 2>&1
model="$work/family/detectors/integrity--thumbnail-32x24.yml"
grep -q "without the flat attacks (held-out family)" "$model" || { echo "held-out family not recorded"; exit 1; }
grep "^   attacks:" "$model" | grep -q "flat" && { echo "the model trained on the held-out family"; grep "attacks:" "$model"; exit 1; }
grep -q ",integrity,flat-noise,all,auc," "$work/family/detector_evaluation.csv"
if "$advpr" validate "$src/experiments/detector-evaluation-default.yaml" calibration.held_out_family=flatt >/dev/null 2>"$work/err"; then
  echo "a held-out family that names no attack was accepted"; exit 1
fi
expect_failure "held-out family typo" "calibration.held_out_family 'flatt' is not the plugin of any attack" "flat, random, query, reference"
# 6. k-fold over route segments: each fold evaluates its own third of the route with a model that never saw it.
"$advpr" run "$src/experiments/detector-evaluation-default.yaml" calibration.folds=3 -m calibration.fold=0,1,2 \
  "$(method integrity integrity_monitor '')" "evaluation.bootstrap=20" "${common[@]}" "output=$work/folds" >/dev/null 2>&1
python3 - "$work/folds" <<'PY'
import csv, re, sys
seen = []
for fold in range(3):
    run = f"{sys.argv[1]}/run00{fold}"
    evaluated = {int(r["query"]) for r in csv.DictReader(open(f"{run}/detector_scores.csv"))
                 if r["split"] == "evaluation" and r["descriptor"] == "thumbnail-32x24" and r["attack"] == "clean"}
    assert evaluated == set(range(40 * fold, 40 * fold + 40)), (fold, sorted(evaluated)[:3], len(evaluated))
    model = open(f"{run}/detectors/integrity--thumbnail-32x24.yml").read()
    trained = {int(f) for f in re.search(r'calibration_frames: "([0-9 ]+)"', model).group(1).split()}
    assert trained and not trained & evaluated, f"fold {fold} trained on frames it evaluates"
    assert f"fold {fold} of 3 over route segments" in model
    seen += sorted(evaluated)
assert sorted(seen) == list(range(120)), "the folds do not evaluate every frame once"
PY
echo "plugin faults, model provenance, held-out protocol: ok"
