#!/usr/bin/env bash
# The paper's four networks (AP-GeM, NetVLAD, SALAD, MixVPR), exported small
# with random weights, run through the onnx plugin from
# experiments/common/descriptors-paper.yaml on the synthetic route (and with
# table2-paper-corridor.yaml when ../shared/data/corridor is there): the run
# completes and advpr's query features equal PyTorch's to 1e-4; the same
# networks traced, through the torchscript plugin with their linear layers on
# oneDNN (the default) and on LibTorch's BLAS, equal them too.
set -uo pipefail
advpr=$1; src=$(cd "$2" && pwd)
if ! /usr/bin/python3 -c "import torch, torchvision, onnx, cv2" 2>/dev/null; then
  echo "skip: /usr/bin/python3 lacks torch/torchvision/onnx/cv2 (apt-get install python3-torch python3-torchvision python3-onnx python3-opencv)"
  exit 77
fi
set -e
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
helper=("/usr/bin/python3" "$src/tests/exported_descriptors.py")
"${helper[@]}" export "$work/exported" >"$work/overrides" 2>/dev/null
{ read -r -a sizes; read -r -a attack_sizes; } <"$work/overrides"
export ADVPR_EXPORTED="$work/exported"
"$advpr" generate-route "$work/route" frames=40 >/dev/null
export ADVPR_ROUTE="$work/route"
cat >"$work/exported.yaml" <<YAML
name: exported-descriptors
base: ["$src/experiments/default.yaml", "$src/experiments/common/descriptors-paper.yaml"]
YAML
"$advpr" run "$work/exported.yaml" "${sizes[@]}" trials=2 report=false "cache_dir=$work/cache" \
  "output=$work/route-run" >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
grep -q '"name": "salad"' "$work/route-run/record.json"
grep -q "salad" "$work/route-run/table2.md"
"${helper[@]}" check "$work/exported" "$work/route/query" onnx "$work/route-run/record.json" 2>/dev/null
# Read whole before grep: `advpr plugins | grep -q` fails under pipefail when
# grep quits at its first match (advpr gets SIGPIPE), which skipped the
# LibTorch parts below even in builds that have them.
plugins=$("$advpr" plugins)
if grep -q "libadvpr_descriptor_torchscript.so" <<<"$plugins"; then
  # linear layers on LibTorch's BLAS; on oneDNN in the frozen graph; on oneDNN in each submodule's graph
  records=()
  for variant in aten:true onednn:true onednn:false; do
    linear=${variant%:*}; freeze=${variant#*:}
    engine=()
    for arch in apgem netvlad salad mixvpr; do
      engine+=("descriptors.$arch.plugin=torchscript" "descriptors.$arch.params.model=$work/exported/$arch.ts.pt"
               "descriptors.$arch.params.linear=$linear" "descriptors.$arch.params.freeze=$freeze")
    done
    "$advpr" run "$work/exported.yaml" "${sizes[@]}" "${engine[@]}" trials=1 report=false \
      "cache_dir=$work/cache-$linear-$freeze" "output=$work/torchscript-$linear-$freeze" >/dev/null 2>"$work/log" \
      || { cat "$work/log"; exit 1; }
    echo "torchscript plugin, linear: $linear, freeze: $freeze"
    records+=("$work/torchscript-$linear-$freeze/record.json")
  done
  "${helper[@]}" check "$work/exported" "$work/route/query" torchscript "${records[@]}" 2>/dev/null
else
  echo "note: this build has no torchscript plugin (apt-get install libtorch-dev): its parity not checked"
fi
# Table I's FGSM through the traced MixVPR (common/attack-fgsm-mixvpr.yaml):
# white box for mixvpr, so its attacked Recall@1 is below its clean one.
# The fgsm plugin exists only in builds with LibTorch: skip that part without it.
if ! grep -q "libadvpr_attack_fgsm.so" <<<"$plugins"; then
  echo "exported descriptors: ok; skip: FGSM part (this build has no fgsm plugin: apt-get install libtorch-dev)"
  exit 0
fi
cat >"$work/fgsm.yaml" <<YAML
name: exported-fgsm
base: ["$src/experiments/default.yaml", "$src/experiments/common/descriptors-paper.yaml",
       "$src/experiments/common/attack-fgsm-mixvpr.yaml"]
YAML
"$advpr" run "$work/fgsm.yaml" "${sizes[@]}" "${attack_sizes[@]}" report=false "cache_dir=$work/cache" \
  "output=$work/fgsm-run" >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
"${helper[@]}" fgsm "$work/fgsm-run/ablation_summary.csv" mixvpr
# A batch larger than the graph's fixed batch of 1: an error that names the fix.
if "$advpr" run "$work/exported.yaml" "${sizes[@]}" descriptors.salad.params.batch=4 trials=1 report=false \
  "cache_dir=$work/cache-batch" "output=$work/batch-run" >/dev/null 2>"$work/err"; then
  echo "batch 4 on a batch-1 graph was accepted"; exit 1
fi
grep -q "set batch: 1" "$work/err" || { cat "$work/err"; exit 1; }
corridor="$src/../shared/data/corridor"
if [ -d "$corridor" ]; then
  "$advpr" run "$src/experiments/table2-paper-corridor.yaml" "${sizes[@]}" trials=2 report=false \
    "cache_dir=$work/cache" "output=$work/corridor-run" >/dev/null 2>"$work/log" || { cat "$work/log"; exit 1; }
  grep -q "salad" "$work/corridor-run/table2.md"
else
  echo "note: $corridor is absent, table2-paper-corridor.yaml not run"
fi
echo "exported descriptors: ok"
