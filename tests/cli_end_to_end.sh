#!/usr/bin/env bash
# End to end through the CLI on the synthetic route: run, resume (skip), same
# seed -> identical files, validate catches a bad override, plugins lists .so files.
set -euo pipefail
advpr=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$advpr" generate-route "$work/route" frames=120 >/dev/null
export ADVPR_ROUTE="$work/route"
args=(trials=8 report=false "cache_dir=$work/cache")
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" "output=$work/a" 2>"$work/log_a" >"$work/out_a"
# The tables on stdout, with the output folder; progress and notes on stderr.
grep -q "Table II layout" "$work/out_a"
grep -qx "$work/a" "$work/out_a"
if grep -q "Table II layout" "$work/log_a"; then echo "the tables went to stderr"; exit 1; fi
grep -q "results in $work/a" "$work/log_a"
# Progress in a log: plain lines (no carriage returns); on a terminal (a pseudo-terminal
# from util-linux's script): each stage one line redrawn in place (issue 42, finding 6).
if grep -q $'\r' "$work/log_a"; then echo "progress in a log redraws lines"; exit 1; fi
if command -v script >/dev/null; then
  script -qec "'$advpr' run '$src/experiments/default.yaml' ${args[*]} output='$work/tty' 2>&1 >/dev/null" /dev/null \
    > "$work/log_tty" < /dev/null
  grep -q $'\r\033\[K  paradigm' "$work/log_tty" || { cat -v "$work/log_tty" | head; echo "no progress line redrawn"; exit 1; }
  shown=$(tr '\r' '\n' < "$work/log_tty" | grep -c "^.*paradigm [0-9]*/8" || true)
  lines=$(grep -c "" "$work/log_tty")
  [ "$lines" -lt 30 ] || { echo "$lines lines on a terminal: progress is not redrawn in place"; exit 1; }
  [ "$shown" -ge 2 ] || { echo "the redrawn line showed no progress ($shown)"; exit 1; }
else
  echo "note: no script(1) (util-linux): the terminal's progress line is not checked"
fi
for f in trials.csv summary.csv lov_curve.csv table2.md table2.csv results.json record.json manifest.resolved.yaml; do
  test -s "$work/a/$f" || { echo "missing $f"; exit 1; }
done
grep -q '"seed": 2025' "$work/a/record.json"
grep -q '"complete": true' "$work/a/record.json"
# The run's own cache folder inside its output folder is advpr's (issue 41, finding 10: it was refused on the
# next run as "files advpr did not write").
inside=(trials=2 report=false "output=$work/inside" "cache_dir=$work/inside/cache")
"$advpr" run "$src/experiments/default.yaml" "${inside[@]}" >/dev/null 2>&1
"$advpr" run "$src/experiments/default.yaml" "${inside[@]}" >/dev/null 2>"$work/log_inside" \
  || { cat "$work/log_inside"; echo "a cache folder inside the output folder was refused"; exit 1; }
grep -q "skipping finished run" "$work/log_inside"
# Same seed, fresh folder (features from the cache): identical results.
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" "output=$work/b" 2>/dev/null >/dev/null
for f in trials.csv summary.csv table2.md lov_curve.csv; do cmp "$work/a/$f" "$work/b/$f"; done
# Two threads give the same numbers as one.
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" threads=1 "output=$work/c" 2>/dev/null >/dev/null
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" threads=2 "output=$work/d" 2>/dev/null >/dev/null
cmp "$work/c/trials.csv" "$work/d/trials.csv"
# A finished run is skipped on restart.
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" "output=$work/a" 2>"$work/log_skip" >/dev/null
grep -q "skipping finished run" "$work/log_skip"
# Bad override: clear error, non-zero exit.
if "$advpr" validate "$src/experiments/default.yaml" methods.aad_75.detector.params.tp=2 2>"$work/err"; then exit 1; fi
grep -q "parameter 'tp' = 2 is out of range" "$work/err"
# A plugin's error at run time (its library is unloaded while the error
# unwinds to main) prints and exits 1 -- it crashed before Error's vtable
# moved into libadvpr_core.
runtime_fixtures=$(cd "$(dirname "$advpr")/../lib/test-fixtures-runtime" && pwd)
set +e
"$advpr" run "$src/experiments/default.yaml" "plugin_path=[$runtime_fixtures]" "descriptors=[{plugin: failing_descriptor}]" \
  trials=1 report=false "cache_dir=$work/cache" "output=$work/failing" >/dev/null 2>"$work/err"
status=$?
set -e
[ "$status" -eq 1 ] || { echo "failing plugin: exit status $status, expected 1"; cat "$work/err"; exit 1; }
grep -q "failing_descriptor: refuses to describe the reference traverse" "$work/err"
listing=$("$advpr" plugins)
grep -q "libadvpr_attack_reference.so" <<<"$listing"
# The CLI and the core library link no plugin.
for binary in "$advpr" "$(dirname "$advpr")/../lib/libadvpr_core.so"; do
  linked=$(ldd "$binary")
  if grep -q "advpr_attack\|advpr_descriptor\|advpr_detector\|advpr_navigator" <<<"$linked"; then
    echo "$binary links a plugin"; exit 1
  fi
done
# Attacks in image space: paradigm and ablation run, and repeat identically.
for out in img1 img2; do
  "$advpr" run "$src/experiments/default.yaml" trials=3 report=false "cache_dir=$work/cache" attacks.space=image \
    'ablation.fractions=[0.4]' "output=$work/$out" 2>/dev/null >/dev/null
done
cmp "$work/img1/trials.csv" "$work/img2/trials.csv"
cmp "$work/img1/ablation.csv" "$work/img2/ablation.csv"
grep -q '"space"\|space: image' "$work/img1/manifest.resolved.yaml"
echo "cli end to end: ok"
# Real detectors: train-detector writes models that record their training;
# a detector evaluation writes ROC/AUC; matched simulations join Table II.
# 100 bootstrap resamples, not 1000: the intervals' width is not under test here, and
# the resampling is most of this run's time (4 minutes of the ASan suite).
"$advpr" train-detector "$src/experiments/detector-evaluation-default.yaml" "cache_dir=$work/cache" \
  evaluation.bootstrap=100 "output=$work/detectors" >"$work/models" 2>/dev/null
grep -q "integrity--thumbnail-32x24.yml" "$work/models"
grep -q "calibration_frames" "$work/detectors/detectors/integrity--thumbnail-32x24.yml"
"$advpr" run "$src/experiments/detector-evaluation-default.yaml" report=false "cache_dir=$work/cache" \
  evaluation.bootstrap=100 "output=$work/detectors" 2>"$work/log_eval" >/dev/null
grep -q "up to date" "$work/log_eval"  # the models just trained are reused
for f in roc.csv detector_evaluation.csv detector_evaluation.md detector_scores.csv record.json; do
  test -s "$work/detectors/$f" || { echo "missing $f"; exit 1; }
done
grep -q "integrity,all,all,auc" "$work/detectors/detector_evaluation.csv"
"$advpr" run "$src/experiments/default.yaml" trials=4 report=false "cache_dir=$work/cache" "output=$work/matched" \
  'methods=[{name: temporal, detector: {plugin: temporal_consistency}, navigator: {plugin: probing}, matched_simulation: true}]' \
  2>"$work/log_matched" >/dev/null
grep -q "temporal_sim4" "$work/matched/table2.md"
grep -q "Flag rate % by step" "$work/matched/table2.md"
grep -q "detector TPR % (measured)" "$work/matched/table2.md"
echo "cli detectors: ok"
# Issue 14: another configuration into a finished run's folder is refused;
# a finished run whose data changed is re-run, not skipped.
if "$advpr" run "$src/experiments/default.yaml" "${args[@]}" trials=9 "output=$work/a" 2>"$work/err" >/dev/null; then
  echo "a different configuration replaced finished results"; exit 1
fi
grep -q "already holds the finished results of a different configuration" "$work/err"
first=$(ls "$work/route/query" | head -1); second=$(ls "$work/route/query" | sed -n 2p)
cp "$work/route/query/$second" "$work/route/query/$first"
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" "output=$work/a" 2>"$work/log_stale" >/dev/null
grep -q "re-running .*: its data or plugin files changed" "$work/log_stale"
echo "cli resume keys: ok"
# Hydra-style multirun and plugin listing by kind.
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" trials=2 ablation.with_paradigm=false "output=$work/multi" \
  -m 'methods.aad_75.detector.params.tp=0.6,0.9' >/dev/null 2>&1
grep -q "tp: 0.6" "$work/multi/run000/manifest.resolved.yaml"
grep -q "tp: 0.9" "$work/multi/run001/manifest.resolved.yaml"
detectors=$("$advpr" plugins detector)
grep -q "integrity_monitor" <<<"$detectors"
! grep -q "^attack" <<<"$detectors"
# The Python loader reads the sweep into one table, one block of rows per run, a column per swept key.
table=$(python3 "$src/tools/load_results.py" "$work/multi")
grep -q "^run,kind,seed,dataset,unit,methods.aad_75.detector.params.tp,descriptor,method,metric,attack,value" <<<"$table"
grep -q "^run001,paradigm,.*,0.9,.*,aad_75,detector_tpr,all," <<<"$table"
# The manifest's method order (resolved manifest), which the loader must keep.
order=$(/usr/bin/python3 -c "
import sys, yaml
print(','.join(m['name'] for m in yaml.safe_load(open(sys.argv[1]))['methods']))" \
  "$work/multi/run000/manifest.resolved.yaml")
/usr/bin/python3 "$src/tests/load_results_check.py" "$src" "$work/multi" "$order"
echo "cli multirun and plugin kinds: ok"
# A finished run whose result file was deleted is re-run, not skipped as finished (issue 41, finding 7).
cp "$work/multi/run000/trials.csv" "$work/trials-before.csv"
rm "$work/multi/run000/trials.csv"
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" trials=2 ablation.with_paradigm=false "output=$work/multi" \
  -m 'methods.aad_75.detector.params.tp=0.6,0.9' >/dev/null 2>"$work/rerun.log"
grep -q "re-running $work/multi/run000: its trials.csv is missing" "$work/rerun.log" || { cat "$work/rerun.log"; exit 1; }
grep -q "skipping finished run $work/multi/run001" "$work/rerun.log" || { cat "$work/rerun.log"; exit 1; }
cmp -s "$work/trials-before.csv" "$work/multi/run000/trials.csv" || { echo "the re-run wrote other trials"; exit 1; }
echo "cli deleted result file: ok"
