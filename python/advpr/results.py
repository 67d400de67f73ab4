"""An advpr results folder, or a sweep's folder of runs, as one long table.

    import advpr
    summary = advpr.load("results/fig6-lov-corridor")                # pandas.DataFrame (Debian: python3-pandas)
    trials = advpr.load("results/fig6-lov-corridor", table="trials")  # one row per trial x metric
    rows = advpr.load("results/table2-corridor", as_rows=True)        # plain list of dicts, no pandas needed

Tables: `summary` (summary.csv: per descriptor x method x metric), `trials`
(trials.csv: the same per trial) and `evaluation` (detector_evaluation.csv:
per descriptor x detector x attack x share x metric).
Every row carries its run's folder, kind, seed, data set and unit, and one
column per swept key (`scenario.zones`, ...: integers or floats where every
value is one), so the points of a sweep line up side by side. A metric named
per attack (`detector_tpr:flat-noise`) is split into `metric` and `attack`;
`attack` is "all" where a value pools every attack, in every table. In
`evaluation` the detector's column is `detector` (as in `advpr db`) and
`share` is a number, NaN where every share is pooled. With pandas every
label column (run, kind, dataset, unit, descriptor, method or detector,
attack, metric) is an ordered categorical in the order the run wrote it (the
manifest's: a pivot keeps the paper's column order, not the alphabet's), and
`wide(frame)` gives one column per metric:

    advpr.wide(advpr.load("results/table2-corridor"))[["descriptor", "method", "mean_error", "attacked_share"]]
"""
from __future__ import annotations

import csv
from typing import TYPE_CHECKING, Any, Dict, List, Sequence
import json
import os
import re

if TYPE_CHECKING:  # for annotations only: pandas stays optional
    import pandas

TABLES = {"summary": "summary.csv", "trials": "trials.csv", "evaluation": "detector_evaluation.csv"}
# A sweep point is written "key=value,key2=value2"; a value may hold commas (a list), a key never does.
_NEXT_KEY = re.compile(r",(?=[A-Za-z_][\w.\-]*=)")


def sweep_values(label: str) -> Dict[str, str]:
    """{'scenario.zones': '4', 'methods.aad.detector.params.tp': '0.9'} from a run's sweep_point."""
    if not label:
        return {}
    out = {}
    for part in _NEXT_KEY.split(label):
        key, _, value = part.partition("=")
        out[key] = value
    return out


def _runs(folder):
    if os.path.exists(os.path.join(folder, "record.json")):
        return [folder]
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"{folder}: no such folder")
    runs = sorted(os.path.join(folder, d) for d in os.listdir(folder)
                  if os.path.exists(os.path.join(folder, d, "record.json")))
    if not runs:
        raise FileNotFoundError(f"{folder}: no record.json here or in its subfolders: not an advpr results folder")
    return runs


def _split_metric(row):
    metric, _, attack = row["metric"].partition(":")
    return metric, attack


def _rows_of(run, table):
    with open(os.path.join(run, "record.json")) as f:
        record = json.load(f)
    if not record.get("complete"):
        return []
    common = {"run": os.path.basename(os.path.normpath(run)), "kind": record.get("kind", ""),
              "seed": record.get("seed"), "dataset": record.get("dataset", {}).get("name", ""),
              "unit": record.get("dataset", {}).get("unit", "")}
    common.update(sweep_values(record.get("sweep_point", "")))
    path = os.path.join(run, TABLES[table])
    if not os.path.exists(path):
        return []
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if table == "evaluation":
                share = float("nan") if r["fraction"] == "all" else float(r["fraction"])
                rows.append(dict(common, descriptor=r["descriptor"], detector=r["detector"], attack=r["attack"],
                                 share=share, metric=r["metric"], value=float(r["value"])))
                continue
            metric, attack = _split_metric(r)
            row = dict(common, descriptor=r["descriptor"], method=r["method"], metric=metric, attack=attack or "all")
            if table == "trials":
                row["trial"] = int(r["trial"])
            row["value"] = float(r["value"])
            rows.append(row)
    return rows


def _numeric(values):
    try:
        return [float(v) for v in values]
    except (TypeError, ValueError):
        return None


LABELS = ("run", "kind", "dataset", "unit", "descriptor", "method", "detector", "attack", "metric")


def _frame(rows, sweep_keys):
    import pandas
    frame = pandas.DataFrame(rows)
    for key in sweep_keys:  # numbers where every value is one; whole numbers as integers (zones 4, not 4.0)
        numbers = _numeric(frame[key].tolist())
        if numbers is not None:
            whole = all(float(n).is_integer() for n in numbers)
            frame[key] = pandas.Series([int(n) for n in numbers] if whole else numbers, index=frame.index)
    for column in LABELS:
        if column in frame:  # first appearance = the order the run wrote them = the manifest's
            order = list(dict.fromkeys(frame[column].tolist()))
            frame[column] = pandas.Categorical(frame[column], categories=order, ordered=True)
    return frame


def wide(frame: "pandas.DataFrame") -> "pandas.DataFrame":
    """A long table from load() as one row per everything-but-the-metric and one column per metric
    (rows keep their order; a pooled share, NaN, stays a row of its own)."""
    index = [c for c in frame.columns if c not in ("metric", "value")]
    grouped = frame.groupby(index + ["metric"], observed=True, dropna=False, sort=False)["value"].first()
    out = grouped.unstack("metric").reset_index()
    out.columns.name = None
    return out


def load(folder: "str | os.PathLike[str]", table: str = "summary",
         as_rows: bool = False) -> "pandas.DataFrame | List[Dict[str, Any]]":
    """The runs under `folder` as one long table (see the module's help)."""
    return load_runs(_runs(folder), table, as_rows)


def load_runs(runs: Sequence["str | os.PathLike[str]"], table: str = "summary",
              as_rows: bool = False) -> "pandas.DataFrame | List[Dict[str, Any]]":
    """The given run folders (each holding record.json) as one long table."""
    if table not in TABLES:
        raise ValueError(f"table must be one of {', '.join(TABLES)}, not {table!r}")
    rows = [row for run in runs for row in _rows_of(run, table)]
    sweep_keys = list(dict.fromkeys(k for run in runs for k in sweep_values(_sweep_point(run))))
    for row in rows:  # every row has every swept key (a run may not sweep all)
        for key in sweep_keys:
            row.setdefault(key, "")
    if as_rows:
        return rows
    try:
        import pandas  # noqa: F401
    except ImportError:
        return rows
    return _frame(rows, sweep_keys)


def _sweep_point(run):
    with open(os.path.join(run, "record.json")) as f:
        return json.load(f).get("sweep_point", "")
