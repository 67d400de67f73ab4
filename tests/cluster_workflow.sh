#!/usr/bin/env bash
# The cluster workflow around the numbers (issue 24), on the default experiment:
#  1. shards in three folders, from three working directories, with three
#     cache folders and three thread counts, merge to one process's bytes; a
#     shard resumed with other threads from another directory computes nothing;
#  2. plan.json is written once, not by every shard;
#  3. a damaged, truncated, foreign or mislabelled part is named as such, set
#     aside, never merged, and a good copy in a folder given to merge replaces it;
#  4. merge names the missing shards and prints the command that computes
#     them; that command, run as printed, completes the run;
#  5. SIGKILL mid-shard keeps every finished unit's part; SIGTERM says how
#     many were kept; the rerun computes only the rest.
# Usage: cluster_workflow.sh ADVPR SRC
set -euo pipefail
advpr=$(realpath "$1"); src=$(cd "$2" && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
compare() { python3 "$src/tests/distributed_compare.py" --across-setups "$1" "$2"; }
fail() { echo "FAIL: $*"; exit 1; }
"$advpr" generate-route "$work/route" frames=120 >/dev/null
export ADVPR_ROUTE="$work/route"
manifest="$src/experiments/default.yaml"
common=(trials=24 report=false)
"$advpr" run "$manifest" "${common[@]}" "cache_dir=$work/cache0" "output=$work/single" >/dev/null 2>&1

# 1. Three folders, directories, caches and thread counts.
for k in 1 2 3; do
  mkdir -p "$work/node$k"
  (cd "$work/node$k" && "$advpr" run "$manifest" "${common[@]}" threads=$k "cache_dir=$work/cache$k" \
     "output=$work/s$k" --shard "$k/3" >/dev/null 2>"$work/log$k")
done
"$advpr" merge "$work/out" "$work/s1" "$work/s2" "$work/s3" >/dev/null 2>"$work/log_merge" \
  || { cat "$work/log_merge"; fail "merging shards from three folders"; }
compare "$work/single" "$work/out"
(cd "$work" && "$advpr" run "$manifest" "${common[@]}" threads=2 "cache_dir=$work/cacheX" "output=$work/s2" \
   --shard 2/3 >/dev/null 2>"$work/log_resume")
grep -q "work units have parts; nothing to compute" "$work/log_resume" \
  || { cat "$work/log_resume"; fail "resume with other threads recomputed"; }
echo "ok: shards from other folders, caches and thread counts merge; a resume reuses every part"

# 2. plan.json written once.
rm -rf "$work/one"
"$advpr" run "$manifest" "${common[@]}" "cache_dir=$work/cache0" "output=$work/one" --shard 1/3 >/dev/null 2>&1
before=$(stat -c %i "$work/one/plan.json")
"$advpr" run "$manifest" "${common[@]}" "cache_dir=$work/cache0" "output=$work/one" --shard 2/3 >/dev/null 2>&1
[ "$(stat -c %i "$work/one/plan.json")" = "$before" ] || fail "the second shard rewrote plan.json"
echo "ok: plan.json written once"

# 3. Unusable parts. s1..s3 still hold every part (merge copies, it does not move).
bad_merge() {  # EXPECTED_WORD: merge of bad/ alone fails naming it; with s1..s3 it succeeds and equals one process
  rm -rf "$work/bad/record.json" "$work/bad/"*.csv
  if "$advpr" merge "$work/bad" 2>"$work/err" >/dev/null; then fail "merged with a $1 part"; fi
  grep -q "$1" "$work/err" || { cat "$work/err"; fail "no '$1' in the merge error"; }
  "$advpr" merge "$work/bad" "$work/s1" "$work/s2" "$work/s3" >/dev/null 2>"$work/err" \
    || { cat "$work/err"; fail "a good copy did not replace the $1 part"; }
  compgen -G "$work/bad/parts/rejected/*.part" >/dev/null || fail "the $1 part was not set aside"
  rm -rf "$work/bad/parts"  # what stays after the merge: the set-aside part, for a look
  compare "$work/single" "$work/bad"
  mkdir -p "$work/bad/parts"
}
mkdir -p "$work/bad/parts"
cp "$work/s1/plan.json" "$work/bad/"
part=$(ls "$work/s1/parts" | head -1)
cp "$work/s1/parts/$part" "$work/bad/parts/"
python3 - "$work/bad/parts/$part" <<'PY'
import sys
p = sys.argv[1]; b = bytearray(open(p, "rb").read()); b[len(b) // 2] ^= 0x01; open(p, "wb").write(bytes(b))
PY
bad_merge damaged
cp "$work/s1/parts/$part" "$work/bad/parts/"; truncate -s 100 "$work/bad/parts/$part"
bad_merge truncated
other=$(ls "$work/s1/parts" | sed -n 2p)
cp "$work/s1/parts/$other" "$work/bad/parts/$part"
bad_merge mislabelled
rm -rf "$work/foreign"
"$advpr" run "$manifest" trials=20 report=false "cache_dir=$work/cache0" "output=$work/foreign" --shard 1/3 >/dev/null 2>&1
cp "$work/foreign/parts/$part" "$work/bad/parts/$part" 2>/dev/null || cp "$(ls "$work"/foreign/parts/*.part | head -1)" "$work/bad/parts/$part"
bad_merge foreign
echo "ok: damaged, truncated, mislabelled and foreign parts named, set aside, replaced by good copies"

# 4. Missing shards named with the command that computes them.
rm -rf "$work/miss"
for k in 1 3; do
  "$advpr" run "$manifest" "${common[@]}" "cache_dir=$work/cache0" "output=$work/miss" --shard "$k/3" >/dev/null 2>&1
done
if "$advpr" merge "$work/miss" 2>"$work/err" >/dev/null; then fail "merged without shard 2"; fi
grep -q "^missing shards: 2 (of 3)" "$work/err" || { cat "$work/err"; fail "the missing shard is not named"; }
grep -q "(shard 2/3): absent" "$work/err" || fail "the missing units' shard is not named"
command=$(grep -A1 "compute them again with:" "$work/err" | tail -1 | sed 's/^  advpr /"$advpr" /')
eval "$command" >/dev/null 2>&1 || fail "the printed command failed: $command"
compare "$work/single" "$work/miss"
echo "ok: merge names shard 2/3 and its command completes the run"

# 5. Signals mid-shard.
big=(trials=400 report=false threads=1 "cache_dir=$work/cache0" "output=$work/big")
"$advpr" run "$manifest" "${big[@]}" --shard 1/2 >/dev/null 2>"$work/log_kill" &
pid=$!
for _ in $(seq 1 1200); do
  [ "$(ls "$work/big/parts" 2>/dev/null | grep -c '\.part$')" -ge 2 ] && break
  sleep 0.05
done
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
kept=$(ls "$work/big/parts" | grep -c '\.part$')
[ "$kept" -ge 2 ] || fail "SIGKILL kept $kept parts"
"$advpr" run "$manifest" "${big[@]}" --shard 1/2 >/dev/null 2>"$work/log_resume" &
pid=$!
for _ in $(seq 1 1200); do
  [ "$(ls "$work/big/parts" | grep -c '\.part$')" -gt "$kept" ] && break
  sleep 0.05
done
kill -TERM "$pid"; wait "$pid" 2>/dev/null || true
grep -q "finished and were kept in" "$work/log_resume" || { cat "$work/log_resume"; fail "SIGTERM did not say what was kept"; }
grep -q "nothing of this one was written" "$work/log_resume" && fail "SIGTERM claims nothing was written"
echo "ok: SIGKILL kept $kept parts; SIGTERM says what was kept"
