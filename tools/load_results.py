#!/usr/bin/env python3
"""Reads an advpr results folder, or a sweep's folder of runs, into one table.

    from load_results import load
    table = load("results/table2-corridor")           # pandas.DataFrame if pandas is installed
    rows = load("results/fig6-lov-corridor", as_rows=True)  # plain list of dicts

One row per descriptor x method x metric of every run's summary.csv (and of
detector_evaluation.csv for detector evaluations), with the run's folder, its
sweep point, seed and dataset from record.json, so sweeps line up side by
side. Run as a script it prints the table as CSV:

    python3 tools/load_results.py results/fig6-lov-corridor > all.csv
"""
import csv
import json
import os
import sys


def _runs(folder):
    if os.path.exists(os.path.join(folder, "record.json")):
        return [folder]
    runs = sorted(os.path.join(folder, d) for d in os.listdir(folder)
                  if os.path.exists(os.path.join(folder, d, "record.json")))
    if not runs:
        raise FileNotFoundError(f"{folder}: no record.json here or in its subfolders: not an advpr results folder")
    return runs


def _rows_of(run):
    with open(os.path.join(run, "record.json")) as f:
        record = json.load(f)
    if not record.get("complete"):
        return []
    common = {"run": os.path.basename(os.path.normpath(run)), "sweep_point": record.get("sweep_point", ""),
              "kind": record.get("kind", ""), "seed": record.get("seed"),
              "dataset": record.get("dataset", {}).get("name", ""), "unit": record.get("dataset", {}).get("unit", "")}
    rows = []
    summary = os.path.join(run, "summary.csv")
    if os.path.exists(summary):
        with open(summary, newline="") as f:
            for r in csv.DictReader(f):
                rows.append(dict(common, descriptor=r["descriptor"], method=r["method"], metric=r["metric"],
                                 value=float(r["value"])))
    evaluation = os.path.join(run, "detector_evaluation.csv")
    if os.path.exists(evaluation):
        with open(evaluation, newline="") as f:
            for r in csv.DictReader(f):
                rows.append(dict(common, descriptor=r["descriptor"], method=r["detector"],
                                 metric=f"{r['metric']}[{r['attack']},{r['fraction']}]", value=float(r["value"])))
    return rows


def load(folder, as_rows=False):
    rows = [row for run in _runs(folder) for row in _rows_of(run)]
    if as_rows:
        return rows
    try:
        import pandas
    except ImportError:
        return rows
    return pandas.DataFrame(rows)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    rows = load(argv[1], as_rows=True)
    if not rows:
        print(f"{argv[1]}: no finished runs", file=sys.stderr)
        return 1
    writer = csv.DictWriter(sys.stdout, fieldnames=list(rows[0].keys()))
    writer.writeheader()
    writer.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
