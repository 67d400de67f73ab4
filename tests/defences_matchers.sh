#!/usr/bin/env bash
# Defences, matchers and the black-box attack through the CLI (issue 11).
# Generated route: a black-box Square Attack lowers the bare thumbnail's
# Recall@1; defended descriptors (an image defence and a random one) run and
# repeat bit for bit; the matcher plugins run in the paradigm, `nearest` as
# the default. Nordland (../shared, skipped when absent): SeqSLAM and the
# route filter reach a clean Recall@1 of at least 40% where single images get ~10%.
set -euo pipefail
advpr=$1; src=$2; shared=$3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$advpr" generate-route "$work/route" frames=80 >/dev/null
export ADVPR_ROUTE="$work/route"
cat >"$work/blackbox.yaml" <<YAML
name: blackbox-route
base: [$src/experiments/default.yaml]
kind: attack_ablation
cache_dir: $work/cache
report: false
descriptors:
  - {plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 0}}
  - {plugin: thumbnail, name: thumb+jpeg, params: {width: 16, height: 12, patch: 0}, defence: {plugin: jpeg, params: {quality: 30}}}
  - {plugin: thumbnail, name: thumb+resize_pad, params: {width: 16, height: 12, patch: 0}, defence: {plugin: resize_pad}}
attacks:
  space: image
  list:
    - {plugin: square, name: square, params: {epsilon: 128, queries: 40, placement: patch}}
    - {plugin: square, name: square-adaptive, params: {epsilon: 128, queries: 40, placement: patch, adaptive: true}}
ablation: {choose: each, fractions: [1.0], trials: 1}
YAML
"$advpr" run "$work/blackbox.yaml" "output=$work/bb1" >"$work/log" 2>&1 || { cat "$work/log"; exit 1; }
"$advpr" run "$work/blackbox.yaml" "output=$work/bb2" >/dev/null 2>&1
cmp "$work/bb1/ablation.csv" "$work/bb2/ablation.csv"
python3 - "$work/bb1/ablation_summary.csv" <<'PY'
import csv, sys
rows = {(r["descriptor"], r["attack"]): float(r["value"]) for r in csv.DictReader(open(sys.argv[1])) if r["metric"] == "recall_at_1"}
clean, attacked = rows[("thumb", "clean")], rows[("thumb", "square")]
print(f"thumb: clean Recall@1 {clean:.3f}, under square (40 queries) {attacked:.3f}")
assert attacked < clean - 0.2, "the black-box attack did not lower Recall@1"
for d in ("thumb+jpeg", "thumb+resize_pad"):
    assert (d, "square-adaptive") in rows, d
PY
# Matchers in the paradigm; `nearest` gives the default's numbers.
"$advpr" run "$src/experiments/default.yaml" trials=4 report=false "cache_dir=$work/cache" "output=$work/seq" \
  "descriptors=[{plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 0}, defence: {plugin: pca}}]" \
  "methods=[{name: a, navigator: {plugin: fixed}}, {name: b, navigator: {plugin: fixed}, matcher: {plugin: nearest}}, {name: c, navigator: {plugin: fixed}, matcher: {plugin: seqslam}}, {name: d, navigator: {plugin: fixed}, matcher: {plugin: route_filter}}]" \
  >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
python3 - "$work/seq/trials.csv" <<'PY'
import csv, sys
by = {}
for r in csv.DictReader(open(sys.argv[1])):
    by.setdefault(r["method"], []).append({k: v for k, v in r.items() if k != "method"})
assert by["a"] == by["b"], "the nearest matcher plugin differs from the default"
assert by["a"] != by["c"] and by["a"] != by["d"]
PY
# A method's `defence:` is the descriptor entry's `defence:` for that method
# alone: the same numbers as the defended descriptor, next to methods without it.
for space in feature image; do
  common=(trials=3 report=false "cache_dir=$work/cache" ablation.with_paradigm=false "attacks.space=$space")
  "$advpr" run "$src/experiments/default.yaml" "${common[@]}" "output=$work/on-descriptor-$space" \
    "descriptors=[{plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 0}, defence: {plugin: median, params: {size: 3}}}]" \
    "methods=[{name: m, navigator: {plugin: fixed}, detector: {plugin: simulated_aad}}]" >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
  "$advpr" run "$src/experiments/default.yaml" "${common[@]}" "output=$work/on-method-$space" \
    "descriptors=[{plugin: thumbnail, name: thumb, params: {width: 16, height: 12, patch: 0}}]" \
    "methods=[{name: bare, navigator: {plugin: fixed}}, {name: m, navigator: {plugin: fixed}, detector: {plugin: simulated_aad}, defence: {plugin: median, params: {size: 3}}}]" \
    >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
  python3 - "$work/on-descriptor-$space/trials.csv" "$work/on-method-$space/trials.csv" <<'PY'
import csv, sys
a = [r for r in csv.DictReader(open(sys.argv[1]))]
b = [r for r in csv.DictReader(open(sys.argv[2])) if r["method"] == "m"]
assert a == b, "a method's defence differs from the same defence on the descriptor"
bare = [r for r in csv.DictReader(open(sys.argv[2])) if r["method"] == "bare"]
assert [r["value"] for r in bare] != [r["value"] for r in b]
PY
done
# A matcher of the wrong kind is named in the error.
if "$advpr" validate "$src/experiments/default.yaml" "methods.baseline.matcher={plugin: no_such_matcher}" 2>"$work/err"; then exit 1; fi
grep -q "no_such_matcher" "$work/err"
# So is a descriptor's defence with a parameter out of range.
if "$advpr" validate "$src/experiments/default.yaml" "descriptors.0.defence={plugin: jpeg, params: {quality: 500}}" 2>"$work/err"; then exit 1; fi
grep -q "parameter 'quality' = 500 is out of range" "$work/err"
if [ ! -d "$shared/data/nordland64" ]; then
  echo "../shared/data/nordland64 is absent: skipping the Nordland sequence-matching check"
  exit 0
fi
"$advpr" run "$src/experiments/sequence-matching-nordland.yaml" trials=2 report=false "output=$work/nordland" \
  "scenario.attack_probability={safe: 0, unsafe: 0}" >/dev/null 2>&1
python3 - "$work/nordland/summary.csv" <<'PY'
import csv, sys
recall = {r["method"]: float(r["value"]) for r in csv.DictReader(open(sys.argv[1])) if r["metric"] == "recall_at_1"}
print("Nordland clean Recall@1:", recall)
assert recall["baseline"] < 0.2
assert recall["baseline_seqslam"] >= 0.4 and recall["baseline_route_filter"] >= 0.4, recall
PY
