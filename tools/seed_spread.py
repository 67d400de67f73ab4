#!/usr/bin/env python3
"""The spread of a paradigm study across seeds: one Markdown table per metric,
mean +- standard deviation over the runs of a seed sweep (min-max beside it).

    advpr run experiments/table2-detectors-gardenspoint.yaml -m seed=1,2,3,4,5 output=results/gp-seeds
    python3 tools/seed_spread.py results/gp-seeds [--descriptor squeezenet-gem] [--metrics mean_error,...]

Reads every run's summary.csv through load_results.load (so it takes the same
folders); a metric a method lacks (a detector rate of the baseline) is '-'.
"""
import argparse
import math
import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from load_results import load  # noqa: E402

DEFAULT_METRICS = ["mean_error", "median_error", "max_error", "completed_share", "detector_tpr_harmful",
                   "detector_tpr_harmless", "detector_fpr_correct_match", "detector_fpr_wrong_match",
                   "detection_delay"]
PERCENT_PREFIXES = ("detector_flag_rate@", "detector_tpr:")
PERCENT = {"completed_share", "detector_tpr_harmful", "detector_tpr_harmless", "detector_fpr_correct_match",
           "detector_fpr_wrong_match", "recall_at_1", "attacked_share", "detector_tpr", "detector_fpr"}


def spread(values):
    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0
    return mean, sd, min(values), max(values)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder")
    ap.add_argument("--descriptor", action="append", help="only these descriptors (repeatable)")
    ap.add_argument("--metrics", default=",".join(DEFAULT_METRICS))
    args = ap.parse_args()
    rows = [r for r in load(args.folder, as_rows=True) if r.get("descriptor") and r.get("method")]
    seeds = sorted({r["seed"] for r in rows})
    if len(seeds) < 2:
        sys.exit(f"{args.folder}: {len(seeds)} seed(s); a spread needs a sweep over seed (-m seed=1,2,3,4,5)")
    values = defaultdict(list)  # (descriptor, method, metric) -> one value per seed
    descriptors, methods = [], []
    for r in rows:
        if args.descriptor and r["descriptor"] not in args.descriptor:
            continue
        if r["descriptor"] not in descriptors:
            descriptors.append(r["descriptor"])
        if r["method"] not in methods:
            methods.append(r["method"])
        # A metric named per attack comes split (metric, attack): "detector_tpr:flat-noise" is its own row;
        # "all" is the metric over every attack.
        metric = r["metric"] + (":" + r["attack"] if r.get("attack") not in (None, "", "all") else "")
        v = float(r["value"])
        if math.isfinite(v):
            values[(r["descriptor"], r["method"], metric)].append(v)
    simulated = {m for (d, m, k), v in values.items() if k == "simulated" and v and max(v) > 0}
    label = lambda m: f"{m} (sim.)" if m in simulated else m  # noqa: E731
    print(f"{len(seeds)} seeds ({', '.join(str(s) for s in seeds)}): mean +- sd across seeds [min, max]\n")
    for metric in args.metrics.split(","):
        scale = 100 if metric in PERCENT or metric.startswith(PERCENT_PREFIXES) else 1
        print(f"### {metric}{' (%)' if scale == 100 else ''}\n")
        print("| descriptor | " + " | ".join(label(m) for m in methods) + " |")
        print("|---|" + "---:|" * len(methods))
        for d in descriptors:
            cells = []
            for m in methods:
                v = values.get((d, m, metric), [])
                if len(v) < len(seeds):
                    cells.append("-")
                    continue
                mean, sd, lo, hi = spread([scale * x for x in v])
                cells.append(f"{mean:.2f} +- {sd:.2f} [{lo:.2f}, {hi:.2f}]")
            print(f"| {d} | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main()
