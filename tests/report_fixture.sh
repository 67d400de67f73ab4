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
echo "report fixture: ok"
