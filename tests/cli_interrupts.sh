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
# A plugin that never returns, and that set SIGTERM aside for itself, cannot keep advpr alive (issue 41,
# finding 4): advpr's handler is put back, and the first SIGTERM ends the run once it has waited the
# grace period for a safe point -- no second signal needed.
if ls "$(dirname "$advpr")/../lib/advpr/plugins/"*_py.so >/dev/null 2>&1; then
  mkdir -p "$work/stuck"
  cat > "$work/stuck/stuck.py" <<PY
import ctypes, time
import advpr
ctypes.CDLL(None).signal(15, ctypes.c_void_p(1))  # SIGTERM -> SIG_IGN: a plugin that keeps it for itself
@advpr.detector("py_stuck", summary="sleeps in detect")
class Stuck:
    needs_distances = False
    def detect(self, step):
        open("$work/stuck/in-detect", "w").close()
        time.sleep(3600)
        return False, 0.0
PY
  cat > "$work/stuck.yaml" <<YAML
name: stuck
base: [$src/experiments/default.yaml]
trials: 2
ablation: {with_paradigm: false}
plugin_path: [stuck]
methods: [{name: stuck, detector: {plugin: py_stuck}, navigator: {plugin: probing}}]
YAML
  ADVPR_STOP_GRACE_S=2 "$advpr" run "$work/stuck.yaml" "${args[@]}" "output=$work/run-stuck" >/dev/null 2>"$work/err-stuck" &
  pid=$!
  for _ in $(seq 1 600); do [ -e "$work/stuck/in-detect" ] && break; sleep 0.1; done
  [ -e "$work/stuck/in-detect" ] || { cat "$work/err-stuck"; echo "the stuck detector was never called"; exit 1; }
  sleep 0.5
  kill -TERM "$pid"
  start=$(date +%s)
  (sleep 30; kill -KILL "$pid") >/dev/null 2>&1 & killer=$!  # a failure here is a process that never stops
  set +e; wait "$pid"; status=$?; set -e
  kill "$killer" 2>/dev/null || true
  took=$(( $(date +%s) - start ))
  [ "$status" -eq 143 ] || { echo "stuck plugin: exit $status, expected 143"; cat "$work/err-stuck"; exit 1; }
  [ "$took" -le 6 ] || { echo "stuck plugin: advpr took $took s to stop after SIGTERM (grace 2 s)"; exit 1; }
  grep -q "a plugin replaced advpr's SIGINT/SIGTERM handler" "$work/err-stuck"
  grep -q "did not reach a safe point within the grace period" "$work/err-stuck"
else
  echo "note: advpr built without Python plugins: the stuck-plugin check is skipped"
fi

# advpr stream blocked opening a FIFO no one writes: the first SIGTERM ends it after the grace period.
mkfifo "$work/camera.fifo"
ADVPR_STOP_GRACE_S=1 "$advpr" stream "$src/experiments/default.yaml" --input "$work/camera.fifo" "cache_dir=$work/cache" \
  >/dev/null 2>"$work/err-fifo" &
pid=$!
sleep 3
kill -TERM "$pid"
(sleep 30; kill -KILL "$pid") >/dev/null 2>&1 & killer=$!
set +e; wait "$pid"; status=$?; set -e
kill "$killer" 2>/dev/null || true
[ "$status" -eq 143 ] || { echo "stream on a FIFO: exit $status, expected 143"; cat "$work/err-fifo"; exit 1; }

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
