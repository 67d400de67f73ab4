#!/usr/bin/env bash
# Issue 14: SIGINT/SIGTERM stop a run with a message and a non-zero exit,
# leave no result files of the unfinished run, and an interrupted report is
# rebuilt by the next run.
set -euo pipefail
advpr=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$advpr" generate-route "$work/route" frames=120 >/dev/null
export ADVPR_ROUTE="$work/route"
args=(report=false "cache_dir=$work/cache")
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" trials=1 "output=$work/warm" 2>/dev/null >/dev/null
for sig in INT TERM; do
  out="$work/run-$sig"
  "$advpr" run "$src/experiments/default.yaml" "${args[@]}" trials=50000 "output=$out" >/dev/null 2>"$work/err-$sig" &
  pid=$!
  sleep 1.5
  kill -"$sig" "$pid"
  set +e; wait "$pid"; status=$?; set -e
  expected=130; [ "$sig" = TERM ] && expected=143
  [ "$status" -eq "$expected" ] || { echo "SIG$sig: exit $status, expected $expected"; cat "$work/err-$sig"; exit 1; }
  grep -q "interrupted by SIG$sig" "$work/err-$sig"
  for f in record.json results.json summary.csv trials.csv table2.md; do
    [ ! -e "$out/$f" ] || { echo "SIG$sig left $f behind"; exit 1; }
  done
done
# A report interrupted (the renderer exits 130): the run's results are complete,
# the command says so and exits non-zero, and the next run rebuilds the report.
printf '#!/bin/sh\nexit 130\n' >"$work/interrupted-python"; chmod +x "$work/interrupted-python"
set +e
ADVPR_PYTHON="$work/interrupted-python" "$advpr" run "$src/experiments/default.yaml" "cache_dir=$work/cache" trials=2 \
  "output=$work/rep" >/dev/null 2>"$work/err-report"
status=$?
set -e
[ "$status" -eq 130 ] || { echo "interrupted report: exit $status"; cat "$work/err-report"; exit 1; }
grep -q "was interrupted; the next run" "$work/err-report"
! grep -q "install python3-matplotlib" "$work/err-report"
test -s "$work/rep/record.json"
test ! -e "$work/rep/report/report.html"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  "$advpr" run "$src/experiments/default.yaml" "cache_dir=$work/cache" trials=2 "output=$work/rep" >/dev/null 2>"$work/log-rebuild"
  grep -q "skipping finished run" "$work/log-rebuild"
  test -s "$work/rep/report/report.html"
fi
echo "cli interrupts: ok"
