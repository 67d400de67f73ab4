#!/usr/bin/env bash
# The white-box image-space drift (image_drift, PGD toward a chosen place's
# descriptor, as the loop calls it against temporal consistency) and the
# detector-in-the-loss PGD (detector_pgd, 2 probe pairs a step to a stand-in
# robot that costs nothing; and as a white box, 64 central differences a step
# through a replica of that stand-in) against the oblivious PGD (fgsm, the triplet
# loss) on the same network, input and budget, one image per call:
# milliseconds per PGD step, alternating rounds, median of the per-round
# ratios (issue 39's target for the white box: within 1.5x).
# Needs ../shared/models. usage: bench/image_attack_cost.sh [rounds] [WxH]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}; size=${2:-160x120}
model=../shared/models/squeezenet1_0_features.ts.pt
if [ ! -f "$model" ]; then echo "skip: $model is absent"; exit 0; fi
steps=5
args=(seconds=8 warmup=3 "model=$model" width=320 height=240 swap_rb=false scale=1 mean_0=104 mean_1=117 mean_2=123
      pooling=gem gem_p=3 epsilon=8 "steps=$steps" alpha=3)
rate() { local name=$1; shift; ./build/bin/advpr_bench_attack "$name" "$size" "${args[@]}" "$@" | sed -E 's/.*: ([0-9.e+-]+) img\/s.*/\1/'; }
drift_ratios=(); pgd_ratios=(); white_ratios=()
echo "| round | fgsm ms / PGD step | image_drift ms / PGD step | ratio | detector_pgd ms / PGD step | ratio | detector_pgd white box ms / PGD step | ratio |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|"
for r in $(seq "$rounds"); do
  a=$(rate fgsm); b=$(rate image_drift); c=$(rate detector_pgd negative_gap=3)
  d=$(rate detector_pgd negative_gap=3 coordinates=64 replica=1)
  read -r ma mb rb mc rc md rd < <(/usr/bin/python3 -c \
    "a,b,c,d,s=$a,$b,$c,$d,$steps; print(f'{1000/(a*s):.1f} {1000/(b*s):.1f} {a/b:.3f} {1000/(c*s):.1f} {a/c:.3f} {1000/(d*s):.1f} {a/d:.3f}')")
  drift_ratios+=("$rb"); pgd_ratios+=("$rc"); white_ratios+=("$rd")
  echo "| $r | $ma | $mb | $rb | $mc | $rc | $md | $rd |"
done
median() { /usr/bin/python3 -c "import statistics,sys; r=[float(x) for x in sys.argv[2:]]; print(f'{sys.argv[1]}: median ratio {statistics.median(r):.3f} ({min(r):.3f}-{max(r):.3f})')" "$@"; }
median image_drift "${drift_ratios[@]}"
median detector_pgd "${pgd_ratios[@]}"
median "detector_pgd white box" "${white_ratios[@]}"
