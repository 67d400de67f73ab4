#!/usr/bin/env bash
# Table I on Corridor and the Recall@1 vs FGSM epsilon sweep, run afresh and
# compared with the values docs/results.md documents (tests/fgsm_recall.py;
# issue 27: the faster gradient path must not move them). Needs ../shared's
# Corridor data and SqueezeNet/MobileNetV2 models, and the fgsm plugin.
set -uo pipefail
advpr=$1; src=$(cd "$2" && pwd); shared=${3:-$src/../shared}
if [ ! -d "$shared/data/corridor" ] || [ ! -f "$shared/models/squeezenet1_0_features.ts.pt" ]; then
  echo "skip: $shared lacks data/corridor or models/squeezenet1_0_features.ts.pt"; exit 77
fi
listed=$("$advpr" plugins 2>/dev/null)
if ! grep -q "^attack *fgsm " <<<"$listed"; then
  echo "skip: this build has no fgsm plugin (LibTorch absent)"; exit 77
fi
set -e
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export ADVPR_DATA="$shared/data" ADVPR_MODELS="$shared/models"
"$advpr" run "$src/experiments/transfer-fgsm-corridor.yaml" "output=$work/table1" "cache_dir=$work/cache" \
  report=false >"$work/table1.log" 2>&1 || { tail -20 "$work/table1.log"; exit 1; }
"$advpr" run "$src/experiments/fgsm-epsilon-corridor.yaml" "output=$work/sweep" "cache_dir=$work/cache" \
  report=false >"$work/sweep.log" 2>&1 || { tail -20 "$work/sweep.log"; exit 1; }
python3 "$src/tests/fgsm_recall.py" "$src/docs/results.md" "$work/table1" "$work/sweep"
