#!/usr/bin/env bash
# Renders the report of a small results fixture and checks every file exists
# and report.html references them; then a partial folder reports what is missing.
set -euo pipefail
build=$1; src=$2
advpr="$build/bin/advpr"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$advpr" generate-route "$work/route" frames=80 >/dev/null
ADVPR_ROUTE="$work/route" "$advpr" run "$src/experiments/default.yaml" trials=4 report=false \
  "output=$work/results" "cache_dir=$work/cache" 'ablation.fractions=[0.2, 0.4]' 2>/dev/null >/dev/null
"$advpr" report "$work/results" 2>/dev/null
report="$work/results/report"
for fig in fig3_attack_types fig4_attack_fraction fig5_attack_metrics fig6_lov; do
  for ext in png svg; do test -s "$report/$fig.$ext" || { echo "missing $fig.$ext"; exit 1; }; done
  grep -q "src='$fig.png'" "$report/report.html" || { echo "report.html does not show $fig"; exit 1; }
done
for t in table1.md table1.csv table2.md table2.csv; do test -s "$report/$t" || { echo "missing $t"; exit 1; }; done
grep -q "Resolved manifest" "$report/report.html"
grep -q "Run record" "$report/report.html"
grep -q "baseline" "$report/report.html"
# A partial folder: a report of what exists, the rest listed as missing, exit 0.
mkdir "$work/partial"
cp "$work/results/trials.csv" "$work/partial/"
"$advpr" report "$work/partial" 2>/dev/null
test -s "$work/partial/report/fig5_attack_metrics.png"
grep -q "needs ablation.csv" "$work/partial/report/report.html"
grep -q "needs lov_curve.csv" "$work/partial/report/report.html"
# Figures the manifest turns off are said once, quietly, not listed as missing (issue 42, finding 7).
ADVPR_ROUTE="$work/route" "$advpr" run "$src/experiments/default.yaml" trials=3 ablation.with_paradigm=false \
  "output=$work/off" "cache_dir=$work/cache" 2>/dev/null >/dev/null
grep -q "Turned off in the manifest: Fig. 3 .* (ablation.with_paradigm: false)" "$work/off/report/report.html" \
  || { echo "the turned-off figures are not named as turned off"; exit 1; }
if grep -q "<h2>Missing</h2>" "$work/off/report/report.html"; then echo "turned-off figures listed as missing"; exit 1; fi
# Fig. 6's panels in the manifest's descriptor order (they were sorted by name: hog before thumbnail).
/usr/bin/python3 - "$src/tools" "$work/results/lov_curve.csv" "$work" <<'PY'
import sys
sys.path.insert(0, sys.argv[1])
import report, report_pages
rows = report_pages.read_csv(sys.argv[2])
seen = []
report.plt.subplots, real = None, report.plt.subplots
def spy(*a, **k):
    fig, axes = real(*a, **k)
    for ax in axes[0]:
        title = ax.set_title
        ax.set_title = lambda t, *x, _t=title, **y: (seen.append(t), _t(t, *x, **y))[1]
    return fig, axes
report.plt.subplots = spy
report.fig6(rows, sys.argv[3])
order = list(dict.fromkeys(r["descriptor"] for r in rows))
assert seen == order, (seen, order)
PY
# A sweep: Table II's metrics against the swept value, the swept method marked; only what varies is drawn
# (issue 42, finding 3): the ablation, computed once, is one table, and the methods tp does not touch are named.
ADVPR_ROUTE="$work/route" "$advpr" run "$src/experiments/default.yaml" trials=3 report=false \
  "output=$work/sweep" "cache_dir=$work/cache" -m 'methods.aad_75.detector.params.tp=0.6,0.9' 2>/dev/null >/dev/null
"$advpr" report "$work/sweep" 2>/dev/null
test -s "$work/sweep/report/sweep_table2.png"
grep -q "aad_75 \[tp = x\]" "$work/sweep/report/sweep_table2.md"
! grep -q "baseline" "$work/sweep/report/sweep_table2.md" || { echo "a line no swept key changes is drawn"; exit 1; }
grep -q "so not drawn: .*thumbnail-32x24 / baseline" "$work/sweep/report/report.html"
grep -q "the sweep computed it once" "$work/sweep/report/report.html"
test ! -e "$work/sweep/report/sweep_recall.png" || { echo "the shared ablation is plotted as flat lines"; exit 1; }
# A sweep renders its overview once (not a report per point), unless report: all (issue 26, finding 4);
# the overview links a point without a report to its folder and says how to render it.
ADVPR_ROUTE="$work/route" "$advpr" run "$src/experiments/default.yaml" trials=2 ablation.with_paradigm=false \
  "output=$work/overview" "cache_dir=$work/cache" -m scenario.zones=2,4 2>/dev/null >/dev/null
test -s "$work/overview/report/report.html" || { echo "no sweep overview"; exit 1; }
[ ! -e "$work/overview/run000/report" ] || { echo "a sweep point rendered its own report by default"; exit 1; }
grep -q "advpr report $work/overview/run000" "$work/overview/report/report.html" || { echo "no hint to render a point"; exit 1; }
ADVPR_ROUTE="$work/route" "$advpr" run "$src/experiments/default.yaml" trials=2 ablation.with_paradigm=false report=all \
  "output=$work/every" "cache_dir=$work/cache" -m scenario.zones=2,4 2>/dev/null >/dev/null
for run in run000 run001; do test -s "$work/every/$run/report/report.html" || { echo "report: all did not render $run"; exit 1; }; done
grep -q "^report: all" "$work/every/run000/manifest.resolved.yaml" || { echo "report: all is not in the resolved manifest"; exit 1; }
# A detector evaluation: ROC curves and the AUC-by-attack map.
ADVPR_ROUTE="$work/route" "$advpr" run "$src/experiments/detector-evaluation-default.yaml" report=false \
  'evaluation.fractions=[0.3]' evaluation.bootstrap=50 "output=$work/eval" "cache_dir=$work/cache" 2>/dev/null >/dev/null
"$advpr" report "$work/eval" 2>/dev/null
for fig in roc_curves auc_by_attack; do test -s "$work/eval/report/$fig.png" || { echo "missing $fig.png"; exit 1; }; done
grep -q "AUC \[95% CI\]" "$work/eval/report/report.html"
echo "report fixture: ok"
