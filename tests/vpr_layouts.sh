#!/usr/bin/env bash
# Standard VPR layouts read as they come (issue 43, docs/manifests.md "Positions"):
#  - the VPR-datasets file names (@UTM_east@UTM_north@...@): the synthetic
#    route renamed so, 3 m per frame, runs with errors and tolerance in metres
#    and the folder's clean Recall@1; a name out of the layout is named;
#  - VPR-Bench's ground truth (ground_truth_new.npy, an object array of
#    [query, [correct references]]) turned into positions CSVs by
#    tools/vpr_bench_positions.py: the route's Recall@1 again at the
#    tolerance it prints; a ground truth with no single tolerance is refused.
# usage: vpr_layouts.sh ADVPR SOURCE_DIR
set -euo pipefail
advpr=$(realpath "$1"); src=$(realpath "$2")
py=/usr/bin/python3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export ADVPR_PLUGIN_INDEX="$work/index" ADVPR_ROUTE="$work/route"
fail() { echo "FAIL: $*"; exit 1; }
"$advpr" generate-route "$work/route" frames=60 > /dev/null
run() {  # LOG MANIFEST OVERRIDES...
  local log=$1; shift
  "$advpr" run "$@" trials=2 report=false cache_dir="$work/cache" > "$work/$log.log" 2>&1 || { tail -5 "$work/$log.log"; fail "run $log"; }
}
recall() { grep -o "clean Recall@1 [0-9.]*%" "$work/$1.log"; }
run folder "$src/experiments/default.yaml" output="$work/folder"

# UTM names: frame k at easting 500000 + 3k (the query 2 m to the north), heading 90 degrees.
for side in reference query; do
  mkdir -p "$work/utm/$side"
  for f in "$work/route/$side"/frame-*.png; do
    k=$((10#$(basename "$f" .png | sed 's/frame-//')))
    north=$([ $side = query ] && echo 4000002.00 || echo 4000000.00)
    cp "$f" "$work/utm/$side/@$(printf '%07d.00' $((500000 + 3 * k)))@$north@10@S@0@0@p@t@90@0@0@0@0@@.png"
  done
done
utm=("dataset={name: route-utm, reference: {images: $work/utm/reference, glob: '*.png'}, query: {images: $work/utm/query, glob: '*.png'}, positions: {from: utm, unit: m}, tolerance: 6}")
run utm "$src/experiments/default.yaml" output="$work/utm-run" "${utm[@]}"
[ "$(recall utm)" = "$(recall folder)" ] || { recall utm; recall folder; fail "UTM names: another Recall@1 than the folder's"; }
grep -q "within 6 m" "$work/utm.log" || fail "UTM names: the tolerance is not in metres"
cp "$work/route/query/frame-00001.png" "$work/utm/query/frame-1.png"
if "$advpr" validate "$src/experiments/default.yaml" "${utm[@]}" cache_dir="$work/cache" > "$work/bad.txt" 2>&1; then
  fail "a name out of the UTM layout validated"
fi
grep -qF "frame-1.png' is not named in the @UTM_east@UTM_north@...@ layout" "$work/bad.txt" || { cat "$work/bad.txt"; fail "no name"; }
echo "UTM names: $(recall utm | tr '\n' ' ')= the folder's"

# VPR-Bench: ref/, query/ and ground_truth_new.npy, correct within 2 frames.
mkdir -p "$work/vb"
cp -r "$work/route/reference" "$work/vb/ref"; cp -r "$work/route/query" "$work/vb/query"
gt() {  # HALF_WIDTH [DOUBLE]: the ground truth, each query's references within HALF_WIDTH; DOUBLE: query 5 also seen at 40
  "$py" - "$work/vb/ground_truth_new.npy" "$@" <<'PY'
import sys
import numpy as np
k, rows = int(sys.argv[2]), []
for q in range(60):
    refs = list(range(max(0, q - k), min(59, q + k) + 1)) + ([40] if len(sys.argv) > 3 and q == 5 else [])
    rows.append([q, refs])
array = np.empty(len(rows), dtype=object)
array[:] = [np.array(r, dtype=object) for r in rows]
np.save(sys.argv[1], array, allow_pickle=True)
PY
}
gt 2
"$py" "$src/tools/vpr_bench_positions.py" "$work/vb" "$work/vb-csv" > "$work/vb.txt" || { cat "$work/vb.txt"; fail "vpr_bench_positions.py"; }
grep -q "tolerance: 2.0 frames" "$work/vb.txt" || { cat "$work/vb.txt"; fail "the tolerance it prints"; }
vb=("dataset={name: route-vprbench, reference: {images: $work/vb/ref, glob: '*.png', positions: $work/vb-csv/reference.csv}, query: {images: $work/vb/query, glob: '*.png', positions: $work/vb-csv/query.csv}, positions: {from: csv}, tolerance: 2}")
run vb "$src/experiments/default.yaml" output="$work/vb-run" "${vb[@]}"
[ "$(recall vb)" = "$(recall folder)" ] || { recall vb; recall folder; fail "VPR-Bench ground truth: another Recall@1"; }
gt 2 double
if "$py" "$src/tools/vpr_bench_positions.py" "$work/vb" "$work/vb-csv2" > "$work/vb2.txt" 2>&1; then fail "a place seen twice was converted"; fi
grep -q "query 5's correct references .* are not one run of consecutive frames" "$work/vb2.txt" || { cat "$work/vb2.txt"; fail "no reason"; }
echo "VPR-Bench ground truth: $(recall vb | tr '\n' ' ')= the folder's"
