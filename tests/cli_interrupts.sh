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
grep -q "was interrupted (its results are complete)" "$work/err-report"
! grep -q "install python3-matplotlib" "$work/err-report"
test -s "$work/rep/record.json"
test ! -e "$work/rep/report/report.html"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  "$advpr" run "$src/experiments/default.yaml" "cache_dir=$work/cache" trials=2 "output=$work/rep" >/dev/null 2>"$work/log-rebuild"
  grep -q "skipping finished run" "$work/log-rebuild"
  test -s "$work/rep/report/report.html"
fi
# SIGINT/SIGTERM sent to advpr itself while the report renders (issue 28: system() ignored them, exit 0):
# passed on to the renderer, the run ends as interrupted, its results complete.
cat > "$work/slow-python" <<'SH'
#!/bin/sh
touch "$(dirname "$0")/rendering"; exec sleep 60
SH
chmod +x "$work/slow-python"
for sig in INT TERM; do
  rm -f "$work/rendering"
  ADVPR_PYTHON="$work/slow-python" "$advpr" run "$src/experiments/default.yaml" "cache_dir=$work/cache" trials=2 \
    "output=$work/slow-$sig" >/dev/null 2>"$work/err-slow" &
  pid=$!
  for _ in $(seq 200); do [ -e "$work/rendering" ] && break; sleep 0.05; done
  [ -e "$work/rendering" ] || { echo "the renderer never started"; cat "$work/err-slow"; exit 1; }
  start=$(date +%s)
  kill -"$sig" "$pid"
  set +e; wait "$pid"; status=$?; set -e
  expected=130; [ "$sig" = TERM ] && expected=143
  [ "$status" -eq "$expected" ] || { echo "SIG$sig during the report: exit $status"; cat "$work/err-slow"; exit 1; }
  [ $(( $(date +%s) - start )) -lt 10 ] || { echo "SIG$sig during the report took too long"; exit 1; }
  grep -q "its results are complete" "$work/err-slow" || { cat "$work/err-slow"; exit 1; }
  grep -q '"complete": true' "$work/slow-$sig/record.json"
done

# Temporary files of a write cut short by SIGKILL are cleaned up by the next run into the folder.
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" trials=2 "output=$work/killed" >/dev/null 2>&1
echo partial > "$work/killed/trials.csv.tmp999999999"
echo partial > "$work/killed/user-notes.tmp42"
"$advpr" run "$src/experiments/default.yaml" "${args[@]}" trials=2 "output=$work/killed" --force >/dev/null 2>&1
[ ! -e "$work/killed/trials.csv.tmp999999999" ] || { echo "a dead writer's temporary file was left"; exit 1; }
[ -e "$work/killed/user-notes.tmp42" ] || { echo "a file that is not advpr's temporary was removed"; exit 1; }
echo "cli interrupts: ok"
