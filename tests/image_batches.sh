#!/usr/bin/env bash
# Image space (issue 13): with a descriptor `batch` above 1, attacked images
# are made up front and described in batches; the numbers are those of the
# per-query reference path (ADVPR_PER_QUERY_MATCHING=1, or `batch: 1`: each
# image described alone, on first use),
# with random image and feature defences and a matcher that reads distance
# rows; the attacked images kept across descriptor units give the numbers
# of attacking them again. Corridor (../shared, skipped when absent): the SqueezeNet onnx
# descriptor (at 160x120: the batching, not the network's size, is under
# test) with batch 16 gives the matches and errors of batch 1, paradigm
# and ablation (its vectors differ by OpenCV's batch rounding, ~1e-7).
set -euo pipefail
advpr=$1; src=$2; shared=$3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$advpr" generate-route "$work/route" frames=80 >/dev/null
export ADVPR_ROUTE="$work/route"
same() {  # same FOLDER_A FOLDER_B FILE...
  local a=$1 b=$2; shift 2
  for f in "$@"; do cmp "$a/$f" "$b/$f" || { echo "FAIL: $f differs between $a and $b"; exit 1; }; done
}
common=(trials=3 report=false "cache_dir=$work/cache" attacks.space=image
  "descriptors=[{plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 0}},
                {plugin: thumbnail, name: thumb+noise, params: {width: 16, height: 12, patch: 0}, defence: {plugin: noise}},
                {plugin: hog, name: hog+clip, params: {width: 32, height: 24, cell: 8}, defence: {plugin: clip}}]"
  "methods=[{name: baseline, navigator: {plugin: fixed}},
            {name: seq, navigator: {plugin: fixed}, matcher: {plugin: seqslam}}]")
"$advpr" run "$src/experiments/default.yaml" "${common[@]}" "output=$work/batched" >/dev/null 2>"$work/shared.log" \
  || { cat "$work/shared.log"; exit 1; }
# Each descriptor is its own work unit; the images an attack made for the
# first are kept for the others (ADVPR_SHARED_IMAGES_MB, 0: none kept) and
# give the same numbers as attacking them again.
grep -q "reused from another descriptor" "$work/shared.log" \
  || { cat "$work/shared.log"; echo "FAIL: no descriptor reused the first one's attacked images"; exit 1; }
ADVPR_SHARED_IMAGES_MB=0 "$advpr" run "$src/experiments/default.yaml" "${common[@]}" "output=$work/unshared" \
  >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
! grep -q "reused from another descriptor" "$work/log" || { echo "FAIL: ADVPR_SHARED_IMAGES_MB=0 still reused images"; exit 1; }
same "$work/batched" "$work/unshared" trials.csv table2.csv summary.csv ablation.csv
echo "generated route: images kept across descriptors = attacked again"
ADVPR_PER_QUERY_MATCHING=1 "$advpr" run "$src/experiments/default.yaml" "${common[@]}" "output=$work/per-query" \
  >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
same "$work/batched" "$work/per-query" trials.csv table2.csv summary.csv ablation.csv
echo "generated route: batched = per-query (paradigm and ablation, defences, seqslam)"

corridor=$shared/data/corridor; models=$(cd "$shared/models" 2>/dev/null && pwd || echo "$shared/models")
if [ ! -d "$corridor" ] || [ ! -f "$models/squeezenet1_0_features.onnx" ]; then
  echo "skip: Corridor or the shared models are absent ($shared)"; exit 0
fi
for batch in 1 16; do
  "$advpr" run "$src/experiments/image-space-corridor.yaml" trials=2 report=false "cache_dir=$work/cache" \
    "output=$work/corridor-$batch" ablation.trials=1 "ablation.fractions=[0.4]" \
    "descriptors=[{plugin: onnx, name: squeezenet-gem, params: {model: $models/squeezenet1_0_features.onnx, width: 160,
                   height: 120, swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, batch: $batch}}]" \
    >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
done
same "$work/corridor-1" "$work/corridor-16" trials.csv table2.csv ablation.csv
echo "Corridor: SqueezeNet batch 16 = batch 1 (paradigm and ablation)"
