#!/usr/bin/env python3
"""tools/load_results.py on a 2-point sweep (cli_end_to_end.sh makes it):
a column per swept key (numeric), attack split from the metric, per-trial
rows, manifest order as ordered categoricals, --help that works.
usage: load_results_check.py SRC SWEEP_FOLDER MANIFEST_METHOD_ORDER(comma-separated)"""
import os
import subprocess
import sys

src, folder, methods = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
sys.path.insert(0, os.path.join(src, "tools"))
import load_results  # noqa: E402

key = "methods.aad_75.detector.params.tp"
helped = subprocess.run([sys.executable, os.path.join(src, "tools", "load_results.py"), "--help"],
                        capture_output=True, text=True)
assert helped.returncode == 0 and "--table" in helped.stdout, helped.stderr
try:
    import pandas  # noqa: F401
except ImportError:
    rows = load_results.load(folder, as_rows=True)
    assert {r[key] for r in rows} == {"0.6", "0.9"}, "one column per swept key"
    print("load_results: rows ok (pandas absent: apt-get install python3-pandas for the DataFrame checks)")
    sys.exit(0)
summary = load_results.load(folder)
assert key in summary.columns and sorted(summary[key].unique()) == [0.6, 0.9], summary.columns
assert summary[key].dtype.kind == "f", summary[key].dtype
assert set(summary["run"]) == {"run000", "run001"}
assert list(summary["method"].cat.categories) == methods, list(summary["method"].cat.categories)
assert summary["method"].cat.ordered
per_attack = summary[summary["metric"] == "attacked_steps"]
assert set(per_attack["attack"]) - {"all"}, "attack split out of attacked_steps:<attack>"
assert set(summary[summary["metric"] == "mean_error"]["attack"]) == {"all"}, "'all': the metric over every attack"
assert summary["metric"].dtype.name == "category" and summary["run"].dtype.name == "category"
import advpr.results  # noqa: E402  (beside load_results: python/ is on the path it set)
wide = advpr.results.wide(summary)
assert {"mean_error", "attacked_share"} <= set(wide.columns) and "metric" not in wide.columns, list(wide.columns)[:12]
overall = wide[wide["attack"] == "all"]  # per-attack metrics make rows of their own
assert len(overall) == len(summary[summary["metric"] == "mean_error"]), (len(overall), "one row per run x descriptor x method")
assert not summary["metric"].str.contains(":").any(), "no attack left in a metric name"
pivot = summary[summary["metric"] == "mean_error"].pivot_table(index=key, columns="method", values="value",
                                                               observed=True)
assert list(pivot.columns) == [m for m in methods if m in pivot.columns], list(pivot.columns)
trials = load_results.load(folder, table="trials")
assert sorted(trials["trial"].unique()) == [0, 1], sorted(trials["trial"].unique())
assert len(trials) > len(summary), (len(trials), len(summary))
runs, descriptors = summary["run"].nunique(), summary["descriptor"].nunique()
print(f"load_results: {len(summary)} summary rows, {len(trials)} trial rows, {runs} runs x {descriptors} descriptors "
      f"x {len(methods)} methods; {key} numeric; methods in manifest order")
