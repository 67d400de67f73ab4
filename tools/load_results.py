#!/usr/bin/env python3
"""Prints an advpr results folder, or a sweep's folder of runs, as one long CSV.

The reading is python/advpr/results.py (`advpr.load` in Python); this is its
command line, runnable without the compiled advpr module:

    python3 tools/load_results.py results/fig6-lov-corridor [--table trials]
"""
import argparse
import csv
import os
import signal
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from advpr.results import TABLES, load, sweep_values  # noqa: E402,F401  (sweep_values: used by older scripts)


def main(argv):
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `load_results.py F | head` ends quietly
    parser = argparse.ArgumentParser(
        prog="load_results.py", description="Print an advpr results folder (or a sweep of them) as one long CSV.",
        epilog="Columns: run, kind, seed, dataset, unit, one per swept key, descriptor, method, metric, attack, "
               "[share | trial], value.")
    parser.add_argument("folder", help="a run's output folder, or a sweep's (holding run000, run001, ...)")
    parser.add_argument("--table", choices=sorted(TABLES), default="summary",
                        help="summary.csv (default), trials.csv (per trial) or detector_evaluation.csv")
    args = parser.parse_args(argv[1:])
    try:
        rows = load(args.folder, table=args.table, as_rows=True)
    except FileNotFoundError as e:
        print(f"load_results.py: {e}", file=sys.stderr)
        return 1
    if not rows:
        print(f"{args.folder}: no finished runs with {TABLES[args.table]}", file=sys.stderr)
        return 1
    writer = csv.DictWriter(sys.stdout, fieldnames=list(rows[0].keys()))
    writer.writeheader()
    writer.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
