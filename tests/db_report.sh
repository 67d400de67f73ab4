#!/usr/bin/env bash
# The results database and its comparison page (issue 26): runs of two
# studies and a sweep go in (`advpr db add`, `advpr run --db`), adding them
# again changes nothing, queries filter by column and by swept key, a
# foreign or damaged file is a clear error, and `advpr db report` renders a
# page that headless Chromium loads without console errors or broken images
# (its screenshot is kept in $ADVPR_SCREENSHOTS when set).
# usage: db_report.sh ADVPR SOURCE_DIR
set -euo pipefail
advpr=$(realpath "$1"); src=$(realpath "$2")
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export ADVPR_PLUGIN_INDEX="$work/index" ADVPR_ROUTE="$work/route"
fail() { echo "FAIL: $*"; exit 1; }
db="$work/results.sqlite"
"$advpr" generate-route "$work/route" frames=120 > /dev/null
common=(cache_dir="$work/cache" report=false)
"$advpr" run "$src/experiments/default.yaml" output="$work/default" trials=6 "${common[@]}" --db="$db" > /dev/null 2> "$work/log" \
  || { tail "$work/log"; fail "run --db"; }
grep -q "1 run added" "$work/log" || { tail -3 "$work/log"; fail "run --db did not add its run"; }
"$advpr" run "$src/experiments/detector-evaluation-default.yaml" output="$work/evaluation" "${common[@]}" evaluation.bootstrap=50 \
  > /dev/null 2>&1 || fail "detector evaluation"
"$advpr" run "$src/experiments/default.yaml" output="$work/sweep" trials=4 "${common[@]}" -m scenario.zones=2,4 > /dev/null 2> "$work/sweep.log"
# Progress (issue 26, finding 6): every stage's line carries the whole sweep's share, and an ETA once it has one.
grep -qE "paradigm [0-9]+/4, [0-9.]+/s.*; all [0-9]+%" "$work/sweep.log" || { head "$work/sweep.log"; fail "no overall share in the progress lines"; }
grep -qE "; all [0-9]+%, ETA [0-9]+s" "$work/sweep.log" || echo "note: the sweep was too short for an overall ETA"
# A path that is no folder is named and fails the command (issue 41, finding 10: it exited 0); the rest go in.
if "$advpr" db add "$work/evaluation" "$work/sweep" "$work/nothing-here" --db "$db" 2> "$work/add.txt"; then
  fail "db add with a missing folder exited 0"
fi
grep -q "3 runs added, 0 held already" "$work/add.txt" || { cat "$work/add.txt"; fail "db add: counts"; }
grep -q "error: $work/nothing-here: no such folder" "$work/add.txt" || fail "db add does not name the missing folder"
if "$advpr" db add "$work/add.txt" --db "$db" 2> "$work/file.txt"; then fail "db add of a plain file exited 0"; fi
grep -q "a file, not a results folder" "$work/file.txt" || { cat "$work/file.txt"; fail "db add of a file: no reason"; }
count() { "$advpr" db query "$@" --db "$db" | tail -n +2 | wc -l; }
before=$(count trials)
"$advpr" db add "$work/default" "$work/evaluation" "$work/sweep" --db "$db" 2> "$work/again.txt"
grep -q "0 runs added, 4 held already" "$work/again.txt" || { cat "$work/again.txt"; fail "adding twice changed something"; }
[ "$(count trials)" = "$before" ] || fail "adding twice changed the trials table"
[ "$(count runs)" = 4 ] || fail "db list/query runs: $(count runs) runs"
"$advpr" db list --db "$db" | grep -q "detector-evaluation-default" || fail "db list"
# Eight adders at once into a new database (issue 41, finding 10: they raced on creating the schema, 6 of 60 failed).
pids=()
for i in 1 2 3 4 5 6 7 8; do
  "$advpr" db add "$work/default" "$work/evaluation" "$work/sweep" --db "$work/concurrent.sqlite" 2> "$work/add$i.txt" &
  pids+=($!)
done
for i in 1 2 3 4 5 6 7 8; do wait "${pids[$((i - 1))]}" || { cat "$work/add$i.txt"; fail "concurrent db add $i failed"; }; done
[ "$("$advpr" db query runs --db "$work/concurrent.sqlite" | tail -n +2 | wc -l)" = 4 ] || fail "concurrent adds: not 4 runs"
added=0; for i in 1 2 3 4 5 6 7 8; do n=$(grep -o "[0-9]* runs\? added" "$work/add$i.txt" | grep -o "^[0-9]*"); added=$((added + n)); done
[ "$added" = 4 ] || fail "concurrent adds added $added runs between them, not 4"

# Typed, long-form rows: per trial, per attack, per share; filters by column and by swept key.
[ "$(count trials run_id=1 method=baseline metric=mean_error)" = 12 ] || fail "6 trials x 2 descriptors of baseline"
zones4=$(count summary scenario.zones=4 metric=mean_error method=baseline)
[ "$zones4" = 2 ] || fail "the swept-key filter gave $zones4 rows, not 2 (one per descriptor)"
"$advpr" db query summary metric=detector_tpr attack=flat-noise method=aad_75 --db "$db" > "$work/q.csv"
[ "$(tail -n +2 "$work/q.csv" | wc -l)" = 6 ] || { cat "$work/q.csv"; fail "the attack column (3 paradigm runs x 2 descriptors)"; }
"$advpr" db query evaluation metric=auc share=0.3 --db "$db" > "$work/e.csv"
[ "$(tail -n +2 "$work/e.csv" | wc -l)" -gt 0 ] || fail "evaluation by share"
if "$advpr" db query summary colour=red --db "$db" > "$work/bad.txt" 2>&1; then fail "an unknown filter column ran"; fi
grep -q "'colour' is not a column of summary" "$work/bad.txt" || { cat "$work/bad.txt"; fail "unknown column message"; }
if "$advpr" db query summary --db "$work/none.sqlite" > "$work/bad.txt" 2>&1; then fail "a missing database was queried"; fi
grep -q "does not exist; \`advpr db add" "$work/bad.txt" || fail "missing database message"

# Foreign and damaged files.
echo "not a database" > "$work/text.sqlite"
if "$advpr" db add "$work/default" --db "$work/text.sqlite" > "$work/bad.txt" 2>&1; then fail "a text file was used as a database"; fi
grep -q "not an SQLite database or is damaged" "$work/bad.txt" || { cat "$work/bad.txt"; fail "text file message"; }
/usr/bin/python3 -c "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); c.execute('create table t(x)'); c.commit()" "$work/other.sqlite"
if "$advpr" db add "$work/default" --db "$work/other.sqlite" > "$work/bad.txt" 2>&1; then fail "a foreign SQLite file was used"; fi
grep -q "not an advpr results database (it has no meta table" "$work/bad.txt" || { cat "$work/bad.txt"; fail "foreign file message"; }

# A damaged trial index is refused by column (issue 41, finding 6: "x" was stored as 0, "1e30" as 1).
for bad in x 1e30; do
  rm -rf "$work/damaged" "$work/damaged.sqlite"; cp -r "$work/default" "$work/damaged"
  /usr/bin/python3 - "$work/damaged/trials.csv" "$bad" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
cells = lines[1].split(","); cells[2] = sys.argv[2]; lines[1] = ",".join(cells)
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
PY
  if "$advpr" db add "$work/damaged" --db "$work/damaged.sqlite" > "$work/bad.txt" 2>&1; then fail "trial index '$bad' was stored"; fi
  grep -qF "column 'trial' holds '$bad', not a whole number" "$work/bad.txt" || { cat "$work/bad.txt"; fail "trial index '$bad': no reason"; }
done

# A record.json nested 200,000 deep is refused by name (issue 41, finding 3: the recursive parser overflowed the stack, exit 139).
rm -rf "$work/deep" "$work/deep.sqlite"; cp -r "$work/default" "$work/deep"
/usr/bin/python3 -c "import sys; open(sys.argv[1], 'w').write('[' * 200000 + ']' * 200000)" "$work/deep/record.json"
set +e; "$advpr" db add "$work/deep" --db "$work/deep.sqlite" > "$work/bad.txt" 2>&1; status=$?; set -e
[ "$status" -eq 1 ] || { cat "$work/bad.txt"; fail "a deeply nested record.json exited $status, not 1"; }
grep -q "deep/record.json: JSON nested more than 64 levels deep" "$work/bad.txt" || { cat "$work/bad.txt"; fail "deep record: no reason"; }

# A finished run whose summary.csv is gone is refused by name, not added without its rows (issue 41, finding 7),
# so the repaired folder is not "held already" for good.
rm -rf "$work/gutted" "$work/gutted.sqlite"; cp -r "$work/default" "$work/gutted"; rm "$work/gutted/summary.csv"
if "$advpr" db add "$work/gutted" --db "$work/gutted.sqlite" > "$work/bad.txt" 2>&1; then fail "a run without summary.csv was added"; fi
grep -q "gutted: record.json says the run finished, but its summary.csv is missing" "$work/bad.txt" || { cat "$work/bad.txt"; fail "missing summary.csv: no reason"; }
cp "$work/default/summary.csv" "$work/gutted/"
"$advpr" db add "$work/gutted" --db "$work/gutted.sqlite" > "$work/bad.txt" 2>&1 || { cat "$work/bad.txt"; fail "the repaired run was refused"; }
grep -q "1 run added" "$work/bad.txt" || { cat "$work/bad.txt"; fail "the repaired run was not added"; }

# A real detector against an oblivious and a detector-aware attacker: the page ranks it by its worst case (issue 39).
for attack in copy drift; do
  entry="{plugin: reference, name: copy}"
  [ "$attack" = drift ] && entry="{plugin: odometry_drift, name: drift, threat_model: black_box, query_budget: 4}"
  cat > "$work/adaptive-$attack.yaml" <<EOF
name: adaptive-$attack
base: [$src/experiments/default.yaml]
trials: 4
ablation: {with_paradigm: false}
attacks: {list: [$entry]}
methods: [{name: temporal, detector: {plugin: temporal_consistency}, navigator: {plugin: fixed, params: {state: fast}}}]
EOF
  "$advpr" run "$work/adaptive-$attack.yaml" output="$work/adaptive-$attack" "${common[@]}" --db="$db" > /dev/null 2>&1 \
    || fail "adaptive run ($attack)"
done
# A sweep whose points are as long as real ones (the comparison page must still fit 1400 px).
"$advpr" run "$work/adaptive-copy.yaml" output="$work/adaptive-sweep" "${common[@]}" --db="$db" \
  -m methods.temporal.detector.params.drift_allowance=0.1,0.15 methods.temporal.detector.params.tolerance=3,5 \
  > /dev/null 2>&1 || fail "adaptive sweep"

# The page never replaces the database or a file it did not write (issue 41, item 1); it replaces its own.
size=$(stat -c %s "$db")
if "$advpr" db report "$db" --db "$db" > "$work/bad.txt" 2>&1; then fail "db report wrote over the database"; fi
grep -q "is the results database itself" "$work/bad.txt" || { cat "$work/bad.txt"; fail "db report onto the database: message"; }
[ "$(stat -c %s "$db")" = "$size" ] || fail "db report changed the database"
echo "my notes" > "$work/notes.txt"
if "$advpr" db report "$work/notes.txt" --db "$db" > "$work/bad.txt" 2>&1; then fail "db report wrote over a user's file"; fi
grep -q "my notes" "$work/notes.txt" || fail "db report changed a user's file"

# The comparison page, in headless Chromium.
"$advpr" db report "$work/page/comparison.html" --db "$db" > /dev/null || fail "db report"
"$advpr" db report "$work/page/comparison.html" --db "$db" > /dev/null || fail "db report over its own page"
for text in "Detectors outside the loop" "Methods in the loop" "Table II of each paradigm run" "detector-evaluation-default" \
            "against their strongest attacker" "drift (black_box)" "copy (oblivious)"; do
  grep -q "$text" "$work/page/comparison.html" || fail "the page has no '$text'"
done
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then echo "chromium is absent: the page is not loaded in a browser (apt-get install chromium)"; exit 77; fi
flags=(--headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1400,1800)
timeout 120 "$browser" "${flags[@]}" --enable-logging=stderr --dump-dom "file://$work/page/comparison.html" > "$work/dom.html" 2> "$work/console.txt"
check=$(grep -o 'selfcheck: [^<]*' "$work/dom.html" | tail -1)
[[ "$check" == "selfcheck: errors=0 images=0 broken=0 wide=0 rows="* ]] || { echo "$check"; fail "the page reports errors, broken images or a table wider than 1400 px"; }
# The loop table keeps each run's and each sweep point's rows together (issue 42, finding 4).
python3 - "$work/dom.html" <<'PY' || fail "the loop table mixes runs and sweep points"
import re, sys
dom = open(sys.argv[1]).read()
body = dom[dom.index('id="loop"'):]
body = body[:body.index("</table>")]
keys = [(m.group(1), m.group(2)) for m in re.finditer(r'<tr[^>]*data-run="([^"]*)"[^>]*data-point="([^"]*)"', body)]
blocks = [k for i, k in enumerate(keys) if i == 0 or keys[i - 1] != k]
assert len(keys) > 10 and len(blocks) == len(set(blocks)), blocks
assert any("drift_allowance=0.15,methods.temporal" in p for _, p in keys), "the long sweep point is on the page"
PY
rows=${check##*rows=}; [ "${rows%% *}" -gt 20 ] || fail "the page shows only $rows rows"
if grep -E "CONSOLE.*(Uncaught|Error)" "$work/console.txt"; then fail "console errors"; fi
timeout 120 "$browser" "${flags[@]}" --screenshot="$work/comparison.png" "file://$work/page/comparison.html" > /dev/null 2>&1
[ -s "$work/comparison.png" ] || fail "no screenshot"
if [ -n "${ADVPR_SCREENSHOTS:-}" ]; then mkdir -p "$ADVPR_SCREENSHOTS"; cp "$work/comparison.png" "$ADVPR_SCREENSHOTS/"; fi
echo "results database and comparison page: ok ($check)"
