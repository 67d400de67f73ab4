#!/usr/bin/env python3
"""The FGSM results of docs/results.md, reproduced: Table I on Corridor
(Recall@1 of every descriptor, clean and attacked) and the Recall@1 vs
epsilon table, read from the documentation itself and compared with fresh
runs' ablation_summary.csv.

usage: fgsm_recall.py DOCS_RESULTS_MD TABLE1_FOLDER EPSILON_SWEEP_FOLDER

Tolerance (stated in docs/results.md): 1.0 Recall@1 point, one query of
Corridor's 111 -- a gradient component whose sign flips with the rounding
of batched or frozen convolutions may move one query across the 2-frame line.
"""
import csv
import os
import re
import sys

TOLERANCE = 1.0  # Recall@1 points


def section(text, heading):
    start = text.index(heading)
    end = text.find("\n## ", start + 1)
    return text[start:end if end >= 0 else len(text)]


def rows(block):
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in block.splitlines()
            if line.startswith("|") and not line.startswith("|---")]


def recall_of(folder):
    """(descriptor, attack) -> Recall@1 % from an ablation summary."""
    out = {}
    with open(os.path.join(folder, "ablation_summary.csv")) as f:
        for r in csv.DictReader(f):
            if r["metric"] == "recall_at_1":
                out[(r["descriptor"], r["attack"])] = 100 * float(r["value"])
    return out


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    text = open(argv[1]).read()
    problems, checked, largest = [], 0, 0.0

    def compare(what, documented, got):
        nonlocal checked, largest
        checked += 1
        if got is not None:
            largest = max(largest, abs(got - documented))
        if got is None or abs(got - documented) > TOLERANCE:
            problems.append(f"{what}: documented {documented:.2f}, now {got if got is None else round(got, 2)}")

    # Table I: header row of descriptors; the first Recall@1 row is clean, the second attacked.
    table1 = rows(section(text, "## Table I (FGSM transfer, Corridor"))
    descriptors = table1[0][1:]
    recall_rows = [r for r in table1 if r[0] == "Recall@1"]
    got = recall_of(argv[2])
    attack = next(a for (_, a) in got if a != "clean")
    for group, row in zip(("clean", attack), recall_rows):
        for d, cell in zip(descriptors, row[1:]):
            compare(f"Table I {d} {group}", float(cell.rstrip(" %")), got.get((d, group)))
    # Recall@1 vs epsilon: one run per column, in order (run000 ...).
    sweep = rows(section(text, "## Recall@1 vs FGSM"))
    epsilons = sweep[0][1:]
    runs = sorted(r for r in os.listdir(argv[3]) if re.fullmatch(r"run\d+", r))
    if len(runs) != len(epsilons):
        problems.append(f"{len(runs)} sweep runs for {len(epsilons)} documented epsilons")
    for k, run in enumerate(runs[:len(epsilons)]):
        got = recall_of(os.path.join(argv[3], run))
        for row in sweep[1:]:
            compare(f"epsilon {epsilons[k]} {row[0]}", float(row[1 + k]), got.get((row[0], attack)))
    for p in problems:
        print(f"fgsm_recall: {p}")
    print(f"fgsm_recall: {checked - len(problems)}/{checked} documented Recall@1 values reproduced within "
          f"{TOLERANCE} point (largest difference {largest:.2f})")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
