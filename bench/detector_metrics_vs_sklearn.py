#!/usr/bin/env python3
"""ROC-AUC + average precision with a 1,000-resample bootstrap, advpr against
scikit-learn (roc_auc_score + average_precision_score on each resample, the
way a Python user would compute the same intervals), at 200 and 2,000 scores
per class with ties. advpr's side is build/bin/advpr_bench_roc.

Run under Debian's Python (scikit-learn lives there):
    /usr/bin/python3 bench/detector_metrics_vs_sklearn.py [build/bin/advpr_bench_roc]
"""
import json
import subprocess
import sys
import time

import numpy as np
from sklearn.metrics import average_precision_score, roc_auc_score


def sklearn_ms(n, resamples=1000, repeats=3):
    rng = np.random.default_rng(1)
    clean = np.round(100 * rng.random(n)) / 100
    attacked = np.round(100 * (0.3 + 0.7 * rng.random(n))) / 100
    labels = np.r_[np.zeros(n), np.ones(n)]
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        scores = np.r_[clean, attacked]
        roc_auc_score(labels, scores), average_precision_score(labels, scores)
        aucs, aps = [], []
        for _ in range(resamples):
            s = np.r_[clean[rng.integers(0, n, n)], attacked[rng.integers(0, n, n)]]
            aucs.append(roc_auc_score(labels, s))
            aps.append(average_precision_score(labels, s))
        np.percentile(aucs, [2.5, 97.5]), np.percentile(aps, [2.5, 97.5])
        best = min(best, (time.perf_counter() - start) * 1e3)
    return best


def advpr_ms(binary):
    out = subprocess.run([binary, "--benchmark_filter=BM_BootstrapAucAndAveragePrecision",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True).stdout
    return {int(b["name"].split("/")[1]): b["real_time"] for b in json.loads(out)["benchmarks"]}


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "build/bin/advpr_bench_roc"
    ours = advpr_ms(binary)
    print("scores per class | advpr (ms) | scikit-learn (ms) | scikit-learn / advpr")
    for n in (200, 2000):
        theirs = sklearn_ms(n)
        print(f"{n:16d} | {ours[n]:10.2f} | {theirs:17.1f} | {theirs / ours[n]:8.0f}x")


if __name__ == "__main__":
    main()
