#!/usr/bin/env bash
# A restructuring must not change a result (issue 23): runs the default
# experiment, the same as 3 shards, Table II on Corridor and Nordland and the
# Corridor detector evaluation, and compares every output file's digest with
# the digests recorded before the change (tests/recorded/). Paths end up in
# records, so the runs always use the same folder.
#   tests/results_unchanged.sh build/bin/advpr            check
#   tests/results_unchanged.sh build/bin/advpr --record   record (before a change)
# Not in ctest: it takes ~5 minutes, and the digests belong to this machine's
# floating point (OpenCV's kernels differ across instruction sets).
set -euo pipefail
advpr=$(realpath "$1"); mode=${2:-check}
src=$(cd "$(dirname "$0")/.." && pwd)
work=/tmp/advpr-results-unchanged
recorded="$src/tests/recorded"
rm -rf "$work"; mkdir -p "$work" "$recorded"
status=0
compare() {  # NAME FOLDER
  if [ "$mode" = "--record" ]; then python3 "$src/tests/results_digest.py" write "$2" "$recorded/$1.json"
  else python3 "$src/tests/results_digest.py" check "$2" "$recorded/$1.json" || status=1; fi
}
run() {  # NAME MANIFEST [ARGS...]
  local name=$1 manifest=$2; shift 2
  echo "== $name" >&2
  "$advpr" run "$src/experiments/$manifest" "output=$work/$name" "cache_dir=$work/cache-$name" "$@" \
    >/dev/null 2>"$work/$name.log" || { tail -5 "$work/$name.log"; exit 1; }
  compare "$name" "$work/$name"
}
"$advpr" generate-route "$work/route" >/dev/null
export ADVPR_ROUTE="$work/route"
run default default.yaml
for k in 1 2 3; do
  "$advpr" run "$src/experiments/default.yaml" "output=$work/sharded" "cache_dir=$work/cache-sharded" \
    --shard "$k/3" >/dev/null 2>"$work/sharded$k.log"
done
compare sharded "$work/sharded"
if [ ! -d "$src/../shared/data" ]; then
  echo "SKIP Corridor and Nordland: ../shared/data is absent" >&2
  exit $status
fi
run table2-corridor table2-corridor.yaml
run table2-nordland table2-nordland.yaml report=false
run detector-evaluation-corridor detector-evaluation-corridor.yaml report=false
exit $status
