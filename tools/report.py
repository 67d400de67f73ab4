#!/usr/bin/env python3
"""Render an advpr results folder as the paper's figures and tables.

usage: report.py RESULTS_DIR

Reads what the run wrote (trials.csv, lov_curve.csv, table2.md, ablation.csv,
record.json, manifest.resolved.yaml) and writes RESULTS_DIR/report/:
  fig3_attack_types.{png,svg}   along-track error per attack type, noise vs patch
  fig4_attack_fraction.{png,svg} along-track error vs share of the query attacked
  fig5_attack_metrics.{png,svg} % attacked, % unsafe state, longest attack per method
  fig6_lov.{png,svg}            traverses completed vs Loss-of-Vehicle threshold
  table1.{md,csv}               original vs attacked (Table I layout)
  table2.{md,csv}               the paradigm's Table II
  report.html                   everything above, the manifest and the run record
Missing inputs are reported in the page, never fatal. Needs matplotlib
(Debian: python3-matplotlib) and runs under /usr/bin/python3.
"""
import csv
import html
import json
import os
import shutil
import signal
import sys
from collections import defaultdict


def _interrupted(signum, frame):
    # No traceback: report.html is only ever replaced whole, so nothing is half-written.
    print("report: interrupted", file=sys.stderr)
    sys.exit(128 + signum)


signal.signal(signal.SIGINT, _interrupted)
signal.signal(signal.SIGTERM, _interrupted)

try:
    import matplotlib
except ImportError:
    print("report: matplotlib is not installed for this Python", file=sys.stderr)
    sys.exit(3)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# Beside this file (the build tree and the installed share/advpr/tools alike).
from report_pages import (MEDIAN, in_order, md_to_html, panel_grid, paper_order, read_csv, save,  # noqa: E402
                          split_axis, sweep_report, write_page)
from report_detectors import auc_by_attack, roc_curves  # noqa: E402

FIGURES = {
    "fig3_attack_types": "Fig. 3 - along-track error per attack type (noise vs patch)",
    "fig4_attack_fraction": "Fig. 4 - along-track error vs share of the query attacked",
    "fig5_attack_metrics": "Fig. 5 - attack-based metrics over trials",
    "fig6_lov": "Fig. 6 - traverses completed vs Loss-of-Vehicle threshold",
    "roc_curves": "Detector ROC curves (all attacks pooled, one curve per share attacked)",
    "auc_by_attack": "Detector AUC per attack type (all shares pooled)",
    "defences": "Recall@1 per defence (rows: the bare descriptor and each defended one) and attack",
}
TITLES = dict(FIGURES, table1="Table I - original vs attacked")  # what the page calls each output


def unit_of(record):
    """The unit for axis labels, with its note (Nordland: original video frames, ten per image)."""
    dataset = (record or {}).get("dataset", {})
    unit, note = dataset.get("unit", "units"), dataset.get("unit_note", "")
    return f"{unit} ({note})" if note else unit


def fig3(rows, out, unit):
    fractions = sorted({float(r["fraction"]) for r in rows if r["attack"] != "clean"})
    if not fractions:
        return "ablation.csv has no attacked groups"
    target = min(fractions, key=lambda f: abs(f - 0.4))
    descriptors = in_order(r["descriptor"] for r in rows)
    fig, axes = panel_grid(len(descriptors))
    for ax, d in zip(axes, descriptors):
        groups = defaultdict(list)
        for r in rows:
            if r["descriptor"] == d and (r["attack"] == "clean" or abs(float(r["fraction"]) - target) < 1e-9):
                groups[r["attack"]].append(float(r["error"]))
        names = ["clean"] + paper_order(g for g in groups if g != "clean")
        data = [groups[n] for n in names]
        colours = ["#bbbbbb" if n == "clean" else ("#d95f02" if "patch" in n else "#1b9e77") for n in names]
        box = ax.boxplot(data, patch_artist=True, showfliers=True, flierprops={"markersize": 2}, medianprops=MEDIAN)
        for patch, c in zip(box["boxes"], colours):
            patch.set_facecolor(c)
        ax.set_xticks(range(1, len(names) + 1), names, rotation=45, ha="right")
        split_axis(ax, [v for g in data for v in g])
        ax.set_title(f"{d} ({100 * target:.0f}% attacked)")
        ax.set_ylabel(f"along-track error ({unit})")
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save(fig, out, "fig3_attack_types")
    return None


def fig4(rows, out, unit):
    descriptors = in_order(r["descriptor"] for r in rows)
    fig, axes = panel_grid(len(descriptors))
    for ax, d in zip(axes, descriptors):
        by_fraction = defaultdict(list)  # pooled over attack types = type drawn uniformly per query
        for r in rows:
            if r["descriptor"] == d and r["attack"] != "clean":
                by_fraction[float(r["fraction"])].append(float(r["error"]))
        fr = sorted(by_fraction)
        ax.boxplot([by_fraction[f] for f in fr], showfliers=True, flierprops={"markersize": 2}, medianprops=MEDIAN)
        ax.set_xticks(range(1, len(fr) + 1), [f"{100 * f:.0f}%" for f in fr])
        split_axis(ax, [v for f in fr for v in by_fraction[f]])
        ax.set_title(d)
        ax.set_xlabel("share of the query representation attacked")
        ax.set_ylabel(f"along-track error ({unit})")
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save(fig, out, "fig4_attack_fraction")
    return None


# Methods whose detector or navigator reads ground truth (the run's "simulated" metric): their
# labels carry "(sim.)" in every figure, as in the tables, so no simulation passes as a real detector.
SIMULATED = set()


def method_label(method):
    return f"{method} (sim.)" if method in SIMULATED else method


def note_simulated(path):
    """Reads summary.csv's 'simulated' rows into SIMULATED."""
    if os.path.exists(path):
        SIMULATED.update(r["method"] for r in read_csv(path) if r["metric"] == "simulated" and float(r["value"]) > 0)


def fig5(rows, out):
    """One row of three panels per descriptor: with real detectors in the loop their flags change the
    robot's states, so the attack metrics differ between descriptors."""
    descriptors = in_order(r["descriptor"] for r in rows)
    methods = in_order(r["method"] for r in rows)
    values = defaultdict(lambda: defaultdict(list))  # (descriptor, metric) -> method -> per-trial values
    for r in rows:
        values[(r["descriptor"], r["metric"])][r["method"]].append(float(r["value"]))
    panels = [("attacked_share", "% of queries attacked", 100), ("unsafe_share", "% of queries at the unsafe state", 100),
              ("longest_attack", "longest continuous attack (queries)", 1)]
    # Drawn at about the page's width (12 in at 100 dpi), so the fonts read at 100% (they were 10 pt on 16 in).
    fig, axes = plt.subplots(len(descriptors), 3, figsize=(12, 4.4 * len(descriptors)), squeeze=False)
    for row, d in zip(axes, descriptors):
        for ax, (key, label, scale) in zip(row, panels):
            ax.boxplot([[scale * v for v in values[(d, key)][m]] for m in methods], showfliers=True,
                       flierprops={"markersize": 2}, medianprops=MEDIAN)
            ax.set_xticks(range(1, len(methods) + 1), [method_label(m) for m in methods], rotation=45, ha="right",
                          fontsize=11)
            ax.tick_params(axis="y", labelsize=11)
            ax.set_ylabel(label, fontsize=12)
            ax.set_title(d, fontsize=13)
            ax.grid(axis="y", alpha=0.3)
    fig.suptitle("attack metrics over trials, per descriptor (a detector's flags change the states the robot is in)",
                 fontsize=13)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / fig.get_figheight()))  # room for the title
    save(fig, out, "fig5_attack_metrics")
    return None


def fig6(rows, out):
    descriptors = in_order(r["descriptor"] for r in rows)  # the manifest's order, as every other figure
    fig, axes = plt.subplots(1, len(descriptors), figsize=(6 * len(descriptors), 4.5), squeeze=False)
    for ax, d in zip(axes[0], descriptors):
        curves = defaultdict(list)
        for r in rows:
            if r["descriptor"] == d:
                curves[r["method"]].append((100 * float(r["threshold"]), 100 * float(r["completed_share"])))
        for method, pts in curves.items():
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], label=method_label(method))
        ax.set_xlabel("LoV threshold: % of the traverse attacked")
        ax.set_ylabel("% of traverses completed")
        ax.set_title(d)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, out, "fig6_lov")
    return None


def defences(rows, out, tolerance):
    """Recall@1 of each descriptor entry (bare and '+defence' variants) per attack: the cost
    of a defence is its drop in the clean column, its gain the rise in an attack's column."""
    descriptors = list(dict.fromkeys(r["descriptor"] for r in rows))
    if len(descriptors) < 2 or not any("+" in d for d in descriptors):
        return "no defended descriptor (a descriptor entry with `defence:`) in ablation.csv"
    fractions = sorted({float(r["fraction"]) for r in rows if r["attack"] != "clean"})
    target = min(fractions, key=lambda f: abs(f - 0.4)) if fractions else 0.0
    attacks = ["clean"] + sorted({r["attack"] for r in rows if r["attack"] != "clean"})
    hits, counts = defaultdict(float), defaultdict(int)
    for r in rows:
        if r["attack"] != "clean" and abs(float(r["fraction"]) - target) > 1e-9:
            continue
        key = (r["descriptor"], r["attack"])
        hits[key] += float(r["error"]) <= tolerance
        counts[key] += 1
    grid = [[100 * hits[(d, a)] / counts[(d, a)] if counts[(d, a)] else float("nan") for a in attacks] for d in descriptors]
    fig, ax = plt.subplots(figsize=(1.1 * len(attacks) + 3, 0.45 * len(descriptors) + 1.8))
    im = ax.imshow(grid, cmap="viridis", vmin=0, vmax=100, aspect="auto")
    for i, row in enumerate(grid):
        for j, v in enumerate(row):
            ax.text(j, i, f"{v:.0f}", ha="center", va="center", color="white" if v < 60 else "black", fontsize=8)
    ax.set_xticks(range(len(attacks)), attacks, rotation=45, ha="right")
    ax.set_yticks(range(len(descriptors)), descriptors)
    ax.set_title(f"Recall@1 % (within {tolerance}; attacks at {100 * target:.0f}%)")
    fig.colorbar(im, ax=ax, label="Recall@1 %")
    save(fig, out, "defences")
    return None


def median(values):
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def table1(rows, out, unit, tolerance):
    """Table I layout: original vs attacked, one column per descriptor."""
    attacked_fraction = min({float(r["fraction"]) for r in rows if r["attack"] != "clean"}, key=lambda f: abs(f - 0.4))
    descriptors = sorted({r["descriptor"] for r in rows})
    names = sorted({r["attack"] for r in rows if r["attack"] != "clean"})
    groups = {"Original": lambda r: r["attack"] == "clean",
              f"Attacked ({', '.join(names) if len(names) <= 2 else 'all attack types'}, {100 * attacked_fraction:.0f}%)":
                  lambda r: r["attack"] != "clean" and abs(float(r["fraction"]) - attacked_fraction) < 1e-9}
    md = ["| Method -> | " + " | ".join(descriptors) + " |", "|---|" + "---:|" * len(descriptors)]
    lines = [["group", "statistic"] + descriptors]
    for title, keep in groups.items():
        md.append(f"| **{title}** |" + " |" * len(descriptors))
        errs = {d: [float(r["error"]) for r in rows if r["descriptor"] == d and keep(r)] for d in descriptors}
        for stat, fn, suffix in (("Mean ATE", lambda e: sum(e) / len(e), unit), ("Median ATE", median, unit),
                                 ("Max ATE", max, unit),
                                 ("Recall@1", lambda e: 100 * sum(x <= tolerance for x in e) / len(e), "%")):
            vals = [fn(errs[d]) if errs[d] else float("nan") for d in descriptors]
            md.append(f"| {stat} | " + " | ".join(f"{v:.2f} {suffix}" for v in vals) + " |")
            lines.append([title, stat] + [f"{v}" for v in vals])
    with open(os.path.join(out, "table1.md"), "w") as f:
        f.write(f"## Table I layout (along-track error in {unit}, Recall@1 within {tolerance} {unit})\n\n")
        f.write("\n".join(md) + "\n")
    with open(os.path.join(out, "table1.csv"), "w", newline="") as f:
        csv.writer(f).writerows(lines)


def turned_off(record):
    """The figures the run's manifest turned off, with the key that did: a choice, not something missing."""
    text = (record or {}).get("resolved_manifest", "")
    try:
        import yaml
        ablation = (yaml.safe_load(text) or {}).get("ablation") or {}
        off = ablation.get("with_paradigm") is False
    except ImportError:  # no PyYAML: the resolved manifest writes the key on its own line
        off = "\n  with_paradigm: false" in text
    return {n: "ablation.with_paradigm: false" for n in ("fig3_attack_types", "fig4_attack_fraction", "table1",
                                                          "defences")} if off else {}


def make_outputs(results, out, record):
    """Every figure and table the folder's files allow: (made, missing with the reason, turned off with the key)."""
    path = lambda name: os.path.join(results, name)  # noqa: E731
    unit = unit_of(record)
    tolerance = (record or {}).get("dataset", {}).get("tolerance", 1)
    missing, made, off = [], [], []
    tables = {}  # each CSV is read once (ablation.csv feeds three outputs and can be large)
    chosen = turned_off(record)

    def attempt(name, needs, fn):
        if name in chosen and not os.path.exists(path(needs)):
            off.append(f"{TITLES.get(name, name)} ({chosen[name]})")
            return
        if not os.path.exists(path(needs)):
            missing.append(f"{TITLES.get(name, name)}: needs {needs} (run a manifest that writes it)")
            return
        if needs not in tables:
            tables[needs] = read_csv(path(needs))
        rows = tables[needs]
        problem = fn(rows) if rows else f"{needs} is empty"
        if problem:
            missing.append(f"{TITLES.get(name, name)}: {problem}")
        else:
            made.append(name)

    if (record or {}).get("kind") == "detector_evaluation":
        attempt("roc_curves", "roc.csv", lambda rows: roc_curves(rows, out))
        attempt("auc_by_attack", "detector_evaluation.csv", lambda rows: auc_by_attack(rows, out))
        if os.path.exists(path("detector_evaluation.md")):
            shutil.copyfile(path("detector_evaluation.md"), os.path.join(out, "detector_evaluation.md"))
        return made, missing, off
    note_simulated(path("summary.csv"))
    attempt("fig3_attack_types", "ablation.csv", lambda rows: fig3(rows, out, unit))
    attempt("fig4_attack_fraction", "ablation.csv", lambda rows: fig4(rows, out, unit))
    attempt("fig5_attack_metrics", "trials.csv", lambda rows: fig5(rows, out))
    attempt("fig6_lov", "lov_curve.csv", lambda rows: fig6(rows, out))
    attempt("table1", "ablation.csv", lambda rows: table1(rows, out, unit, tolerance))
    if any("defence=" in d.get("params", "") for d in (record or {}).get("descriptors", [])):
        attempt("defences", "ablation.csv", lambda rows: defences(rows, out, tolerance))
    for name in ("table2.md", "table2.csv"):
        if os.path.exists(path(name)):
            shutil.copyfile(path(name), os.path.join(out, name))
    if not os.path.exists(path("table2.md")):
        missing.append("Table II: needs table2.md (a paradigm run)")
    return made, missing, off


def page_parts(results, out, record, made, missing, off=()):
    """report.html's pieces: provenance, what is missing, the tables, the figures, the manifest and record."""
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>advpr report</title><style>",
             "body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}",
             "table{border-collapse:collapse;margin:1em 0}td{border:1px solid #ccc;padding:3px 8px;text-align:right}",
             "tr:first-child td{font-weight:bold;background:#f3f3f3}img{max-width:100%;border:1px solid #ddd}",
             "pre{background:#f7f7f7;padding:1em;overflow-x:auto;font-size:12px}.missing{color:#a00}</style></head><body>",
             f"<h1>advpr report: {html.escape((record or {}).get('sweep_point') or os.path.basename(os.path.abspath(results)))}</h1>"]
    if record:
        parts.append("<p>" + html.escape(
            f"advpr {record.get('advpr_version')} ({record.get('git_hash')}), host {record.get('host')}, "
            f"seed {record.get('seed')}, {record.get('trials')} trials, finished {record.get('finished')}, "
            f"{record.get('seconds', 0):.1f} s, {record.get('steps_per_second', 0):.0f} steps/s") + "</p>")
    if missing:
        parts.append("<h2>Missing</h2><ul>" + "".join(f"<li class='missing'>{html.escape(m)}</li>" for m in missing) + "</ul>")
    if off:  # a choice the manifest made, said once at the foot of the provenance, not as a fault
        parts.append("<p class='off'>Turned off in the manifest: " + html.escape("; ".join(off)) + ".</p>")
    for name in ("table2.md", "table1.md", "detector_evaluation.md"):
        if os.path.exists(os.path.join(out, name)):
            parts.append(md_to_html(open(os.path.join(out, name)).read()))
    for name, title in FIGURES.items():
        if name in made:
            parts.append(f"<h2>{html.escape(title)}</h2><img src='{name}.png' alt='{html.escape(title)}'>"
                         f"<p><a href='{name}.svg'>SVG</a></p>")
    resolved = os.path.join(results, "manifest.resolved.yaml")
    if os.path.exists(resolved):
        parts.append("<h2>Resolved manifest</h2><pre>" + html.escape(open(resolved).read()) + "</pre>")
    if record:
        shown = {k: v for k, v in record.items() if k != "resolved_manifest"}
        parts.append("<h2>Run record</h2><pre>" + html.escape(json.dumps(shown, indent=2)) + "</pre>")
    return parts


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    results = argv[1]
    if not os.path.isdir(results):
        print(f"report: results folder '{results}' does not exist", file=sys.stderr)
        return 1
    runs = sorted(d for d in os.listdir(results) if os.path.exists(os.path.join(results, d, "record.json")))
    if not os.path.exists(os.path.join(results, "record.json")) and runs:
        return sweep_report(results, runs)
    out = os.path.join(results, "report")
    os.makedirs(out, exist_ok=True)
    record_file = os.path.join(results, "record.json")
    record = json.load(open(record_file)) if os.path.exists(record_file) else None
    made, missing, off = make_outputs(results, out, record)
    parts = page_parts(results, out, record, made, missing, off)
    return write_page(out, parts, f"{len(made)} figures/tables, {len(missing)} missing")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
