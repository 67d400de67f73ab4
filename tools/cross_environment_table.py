#!/usr/bin/env python3
"""The trained-elsewhere table (docs/results.md, "Trained elsewhere"): for
each judged environment and monitor, the attack-detection AUC (all attacks
and shares pooled) and the TPR / realised FPR at one target FPR, in three
columns -- trained and thresholded in the environment, trained elsewhere with
thresholds from elsewhere, trained elsewhere with thresholds from the first
20 clean queries of the judged environment.

  tools/cross_environment_table.py RESULTS [--fpr 0.05] [--descriptor mobilenetv2-gem]

RESULTS holds, per environment E (gardenspoint, corridor, nordland), the
folders environment-E (experiments/environments/E.yaml),
cross-environment-E (experiments/cross-environment-E.yaml) and
cross-environment-E-20-clean (the same with evaluation.thresholds=tuning
evaluation.threshold_queries=20). Standard library only.
"""
import argparse
import csv
import os
import sys

ENVIRONMENTS = ["gardenspoint", "corridor", "nordland"]
COLUMNS = [("environment-{}", "in the environment"), ("cross-environment-{}", "elsewhere, thresholds from elsewhere"),
           ("cross-environment-{}-20-clean", "elsewhere, thresholds from 20 clean queries here")]


def pooled(folder, descriptor, fpr):
    """detector -> {auc, auc_low, auc_high, tpr, fpr} of the all/all group."""
    path = os.path.join(folder, "detector_evaluation.csv")
    if not os.path.exists(path):
        sys.exit(f"{path}: missing; run the study first (docs/results.md, 'Trained elsewhere')")
    out = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["descriptor"] != descriptor or row["attack"] != "all" or row["fraction"] != "all":
                continue
            metric = row["metric"]
            names = {"auc": "auc", "auc_low": "auc_low", "auc_high": "auc_high", f"tpr@{fpr:g}": "tpr",
                     f"fpr@{fpr:g}": "fpr"}
            if metric in names:
                out.setdefault(row["detector"], {})[names[metric]] = float(row["value"])
    return out


def cell(v):
    if not v or "auc" not in v:
        return "-"
    return (f"{v['auc']:.3f} [{v['auc_low']:.3f}, {v['auc_high']:.3f}]; "
            f"{100 * v.get('tpr', float('nan')):.1f} / {100 * v.get('fpr', float('nan')):.1f}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("results")
    p.add_argument("--fpr", type=float, default=0.05)
    p.add_argument("--descriptor", default="mobilenetv2-gem")
    a = p.parse_args()
    print(f"| judged on | monitor | " + " | ".join(title for _, title in COLUMNS) + " |")
    print("|---|---|" + "---:|" * len(COLUMNS))
    for env in ENVIRONMENTS:
        runs = [pooled(os.path.join(a.results, pattern.format(env)), a.descriptor, a.fpr) for pattern, _ in COLUMNS]
        for detector in sorted(runs[0]):
            print(f"| {env} | {detector} | " + " | ".join(cell(r.get(detector)) for r in runs) + " |")


if __name__ == "__main__":
    main()
