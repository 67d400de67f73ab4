#!/usr/bin/env bash
# Bad command-line input, round two (issue 28): each refused with a message
# naming the field and the limit, never a crash, an overflow or "unexpected error".
set -euo pipefail
advpr=$1
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
refused() {  # PATTERN COMMAND...: fails with status 1 (not a signal) and PATTERN on stderr
  local pattern=$1; shift
  set +e; "$@" >/dev/null 2>"$work/err"; local status=$?; set -e
  [ "$status" -eq 1 ] || { echo "FAIL: '$*' exited $status"; cat "$work/err"; exit 1; }
  grep -qF -- "$pattern" "$work/err" || { echo "FAIL: '$*': stderr lacks '$pattern'"; cat "$work/err"; exit 1; }
  grep -q "unexpected error" "$work/err" && { echo "FAIL: '$*': unexpected error"; cat "$work/err"; exit 1; }
  return 0
}
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=400000000
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=99999999999999999999
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=abc
refused "needs a whole number from 0 to 1000000" "$advpr" generate-route "$work/r" frames=-5
refused "needs a whole number" "$advpr" generate-route "$work/r" seed=1x
refused "synthetic route needs >= 2 frames" "$advpr" generate-route "$work/r" frames=1
# A manifest that is a folder, a FIFO or a device is named as what it is (issue 41, finding 10: "does not exist").
mkdir -p "$work/a-folder"; mkfifo "$work/a-fifo"
refused "manifest '$work/a-folder' is a folder, not a file" "$advpr" run "$work/a-folder"
refused "manifest '$work/a-fifo' is a FIFO, not a regular file" "$advpr" validate "$work/a-fifo"
refused "manifest '/dev/zero' is a device, not a regular file" "$advpr" run /dev/zero
refused "manifest '$work/no-such.yaml' does not exist" "$advpr" run "$work/no-such.yaml"
# Output folders advpr must not own: the filesystem root and the home folder (issue 28: output=/ wrote results into /).
"$advpr" generate-route "$work/route" frames=20 >/dev/null
export ADVPR_ROUTE="$work/route"
src=$(cd "$(dirname "$0")/.." && pwd)
# An image whose header declares more pixels than dataset.max_pixels is refused before it is decoded
# (issue 41, finding 7: a 20000x20000 PNG was decoded into 1.6 GB).
cp -r "$work/route" "$work/big-route"
/usr/bin/python3 - "$work/big-route/query/frame-00003.png" <<'PY'
import struct, sys, zlib
ihdr = struct.pack(">IIBBBBB", 20000, 20000, 8, 2, 0, 0, 0)
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr)))
PY
refused "frame-00003.png' declares 20000x20000 = 400000000 pixels, over the budget of 50000000 (dataset.max_pixels)" \
  env ADVPR_ROUTE="$work/big-route" "$advpr" run "$src/experiments/default.yaml" trials=1 report=false output="$work/big" cache_dir="$work/big-cache"
refused "declares 64x48 = 3072 pixels, over the budget of 100" "$advpr" run "$src/experiments/default.yaml" trials=1 \
  report=false dataset.max_pixels=100 output="$work/small" cache_dir="$work/small-cache"
# Past a file-size limit the write that fails is named (issue 41, finding 3: SIGXFSZ killed advpr without a word).
refused "failed (File too large): the file-size limit (ulimit -f)" bash -c 'ulimit -f 8; exec "$0" run "$1" trials=1 report=false output="$2" cache_dir="$3"' \
  "$advpr" "$src/experiments/default.yaml" "$work/xfsz" "$work/xfsz-cache"
refused "that is the filesystem root" "$advpr" run "$src/experiments/default.yaml" trials=1 report=false output=/
refused "that is your home folder" env HOME="$work/home" "$advpr" run "$src/experiments/default.yaml" trials=1 \
  report=false "cache_dir=$work/cache" "output=$work/home/."
# The output folder is the run's (issue 28, findings 1 and 5): a folder holding a user's files is refused
# (and, with --force, used without touching them); a second run into a folder in use is refused naming
# the first; --force replacing another kind of run removes the old run's result files, and only those.
mkdir -p "$work/mine/parts" && echo "my notes" > "$work/mine/parts/t.txt"
refused "holds files advpr did not write (parts/)" "$advpr" run "$src/experiments/default.yaml" trials=1 report=false \
  "cache_dir=$work/cache" "output=$work/mine"
"$advpr" run "$src/experiments/default.yaml" trials=1 report=false "cache_dir=$work/cache" "output=$work/mine" --force \
  >/dev/null 2>&1 || { echo "FAIL: --force into a folder with a user's file"; exit 1; }
[ "$(cat "$work/mine/parts/t.txt")" = "my notes" ] || { echo "FAIL: the user's file was touched"; exit 1; }
"$advpr" run "$src/experiments/default.yaml" trials=400 report=false "cache_dir=$work/cache" "output=$work/busy" \
  >/dev/null 2>&1 & first=$!
for _ in $(seq 100); do [ -s "$work/busy/.advpr.lock" ] && break; sleep 0.1; done
refused "is in use by another advpr (pid $first" "$advpr" run "$src/experiments/default.yaml" trials=2 report=false \
  "cache_dir=$work/cache" "output=$work/busy"
wait "$first"
"$advpr" run "$src/experiments/detector-evaluation-default.yaml" report=false evaluation.bootstrap=20 calibration.block=2 \
  "cache_dir=$work/cache" "output=$work/kinds" >/dev/null 2>&1
echo "keep me" > "$work/kinds/notes.txt"
"$advpr" run "$src/experiments/default.yaml" trials=1 report=false "cache_dir=$work/cache" "output=$work/kinds" --force \
  >/dev/null 2>&1 || { echo "FAIL: --force over a detector evaluation"; exit 1; }
for old in roc.csv detector_evaluation.csv detector_scores.csv; do
  [ ! -e "$work/kinds/$old" ] || { echo "FAIL: --force left the old run's $old"; exit 1; }
done
[ -s "$work/kinds/trials.csv" ] && [ "$(cat "$work/kinds/notes.txt")" = "keep me" ] || { echo "FAIL: --force replaced the wrong files"; exit 1; }
# `advpr merge` owns OUT as a run does: refused while another advpr holds it (a shard, a run).
flock -x "$work/busy/.advpr.lock" sleep 30 & holder=$!
for _ in $(seq 50); do ! flock -n -x "$work/busy/.advpr.lock" true 2>/dev/null && break; sleep 0.1; done
refused "is in use by another advpr" "$advpr" merge "$work/busy"
kill "$holder"; wait "$holder" 2>/dev/null || true
# --force removes from report/ only what the report renderer listed as its own (report/.advpr-report).
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  "$advpr" run "$src/experiments/default.yaml" trials=1 "cache_dir=$work/cache" "output=$work/drawn" >/dev/null 2>&1
  grep -qx "report.html" "$work/drawn/report/.advpr-report" || { echo "FAIL: report/.advpr-report lacks report.html"; exit 1; }
  echo "my figure" > "$work/drawn/report/mine.txt"
  "$advpr" run "$src/experiments/default.yaml" trials=2 report=false "cache_dir=$work/cache" "output=$work/drawn" --force \
    >/dev/null 2>&1 || { echo "FAIL: --force over a run with a report"; exit 1; }
  [ "$(cat "$work/drawn/report/mine.txt")" = "my figure" ] || { echo "FAIL: --force removed a user's file in report/"; exit 1; }
  [ ! -e "$work/drawn/report/report.html" ] || { echo "FAIL: --force left the old run's report.html"; exit 1; }
fi

# validate -m reads what run -m reads; a nested plugin that does not exist stops the run before anything is written.
"$advpr" validate "$src/experiments/default.yaml" -m seed=1,2 >"$work/out" 2>&1 || { cat "$work/out"; echo "FAIL: validate -m"; exit 1; }
grep -q "valid (2 runs)" "$work/out" || { cat "$work/out"; echo "FAIL: validate -m did not expand seed=1,2"; exit 1; }
refused "nodefence" "$advpr" run "$src/experiments/default.yaml" trials=1 report=false "cache_dir=$work/cache" \
  "output=$work/nested" "descriptors.1.defence={plugin: nodefence}"
[ ! -e "$work/nested" ] || { ls -R "$work/nested"; echo "FAIL: a refused run left files"; exit 1; }

# Errors where they were made (issue 26, finding 7): an override's mistake names the override, a plugin
# name names the `plugin` key, a parameter its own key; a manifest's own mistake names its file and line.
refused "command-line override 'methods.aad_75.detector.params.tpp=0.5': key 'methods.4.detector.params.tpp'" \
  "$advpr" validate "$src/experiments/default.yaml" methods.aad_75.detector.params.tpp=0.5
refused "did you mean 'tp'" "$advpr" validate "$src/experiments/default.yaml" methods.aad_75.detector.params.tpp=0.5
refused "command-line override 'methods.aad_75.detector.plugin=simulated_aadd': key 'methods.4.detector.plugin'" \
  "$advpr" validate "$src/experiments/default.yaml" methods.aad_75.detector.plugin=simulated_aadd
refused "key 'methods.4.detector.params.tp' (simulated_aad 'simulated_aad'): parameter 'tp' = 1.5 is out of range" \
  "$advpr" validate "$src/experiments/default.yaml" methods.aad_75.detector.params.tp=1.5
cat > "$work/typo.yaml" <<YAML
base: [$src/experiments/default.yaml]
methods:
  - {name: typo, detector: {plugin: simulated_aad, params: {fpp: 0.25}}, navigator: {plugin: fixed, params: {state: fast}}}
YAML
refused "typo.yaml:3: key 'methods.0.detector.params.fpp'" "$advpr" validate "$work/typo.yaml"

# Deep nesting (issue 28: "YAML syntax error: bad file"): refused at once, naming the line and column.
python3 -c "print('name: x\nseed: ' + '[' * 100000 + ']' * 100000)" > "$work/deep.yaml"
refused "deep.yaml:2:71: nested more than 64 levels deep" timeout 10 "$advpr" validate "$work/deep.yaml"
python3 -c "print('name: x\nseed:\n' + ''.join('  ' * (i + 1) + 'a:\n' for i in range(200)))" > "$work/deep2.yaml"
refused "deep2.yaml:67: indented 130 spaces, more than 64 levels of nesting" timeout 10 "$advpr" validate "$work/deep2.yaml"

# A truncated cache file is computed again with a warning (it was a hard error), and the numbers are the same.
"$advpr" run "$src/experiments/default.yaml" trials=2 report=false "cache_dir=$work/cache" "output=$work/first" >/dev/null 2>&1
npy=$(ls "$work/cache"/*query*.npy | head -1)
truncate -s 100 "$npy"
"$advpr" run "$src/experiments/default.yaml" trials=2 report=false "cache_dir=$work/cache" "output=$work/second" \
  >/dev/null 2>"$work/err" || { cat "$work/err"; echo "FAIL: a truncated cache file stopped the run"; exit 1; }
grep -q "are unreadable" "$work/err" || { cat "$work/err"; echo "FAIL: no warning about the cache file"; exit 1; }
cmp "$work/first/trials.csv" "$work/second/trials.csv"
echo "bad input: all refused clearly"
# Issue 37: a calibration traverse that is the query traverse -- by its path, or a copy of its files -- is refused.
refused "dataset.calibration is the query traverse itself (the same files)" "$advpr" run \
  "$src/experiments/detector-evaluation-default.yaml" report=false "cache_dir=$work/cache" "output=$work/calq" \
  "dataset.calibration={images: $work/route/query, glob: '*.png'}"
cp -r "$work/route/query" "$work/query-copy"
refused "dataset.calibration is the query traverse itself (the same content)" "$advpr" run \
  "$src/experiments/detector-evaluation-default.yaml" report=false "cache_dir=$work/cache" "output=$work/calq" \
  "dataset.calibration={images: $work/query-copy, glob: '*.png'}"
echo "bad input: calibration traverse = query traverse refused"
# Issue 37: a named model trained under another protocol or on other data is refused, both sides shown.
"$advpr" train-detector "$src/experiments/detector-evaluation-default.yaml" calibration.block=2 \
  "cache_dir=$work/cache" "output=$work/trained" >/dev/null 2>&1 || { echo "FAIL: train-detector"; exit 1; }
model=$(ls "$work/trained/detectors"/integrity--*.yml | head -1)
grep -q "calibration_content" "$model" || { echo "FAIL: the model records no calibration content"; exit 1; }
refused "trained under another protocol or on other data than this run's" "$advpr" run \
  "$src/experiments/detector-evaluation-default.yaml" report=false "cache_dir=$work/cache" "output=$work/named" \
  "dataset.calibration={images: $work/route/reference, glob: '*.png'}" \
  "methods.integrity.detector.params.model=${model%--*}.yml"
echo "bad input: a model from another protocol refused"
# Issue 41, finding 8: protocol keys that were ignored or blamed on the wrong key.
refused "image folder '$work/no-such-night' does not exist" "$advpr" validate \
  "$src/experiments/detector-evaluation-default.yaml" "dataset.calibration={images: $work/no-such-night, glob: '*.png'}"
refused "calibration.fold 2 picks one of calibration.folds, which is 0" "$advpr" validate \
  "$src/experiments/detector-evaluation-default.yaml" calibration.fold=2
refused "calibration.folds 4 cuts the query traverse into folds, but dataset.calibration gives a held-out traverse" \
  "$advpr" validate "$src/experiments/detector-evaluation-default.yaml" calibration.folds=4 \
  "dataset.calibration={images: $work/route/reference, glob: '*.png'}"
refused "split of fold 0 of calibration.folds 500 is empty for 20 query frames" "$advpr" run \
  "$src/experiments/detector-evaluation-default.yaml" report=false "cache_dir=$work/cache" "output=$work/folds" \
  calibration.folds=500
echo "bad input: protocol keys checked"
