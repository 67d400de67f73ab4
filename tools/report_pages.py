"""What report.py's pages share: CSV and figure I/O, the figures' axes, order
and layout, the Markdown-to-HTML helper, and the sweep page (a folder of
run000, run001, ...). report.py imports it from the folder it sits in."""
import csv
import html
import json
import os
import sys
from collections import defaultdict

import matplotlib.pyplot as plt

def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def save(fig, out, name):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=120, bbox_inches="tight")
    plt.close(fig)


def split_axis(ax, values):
    """The paper's split linear/logarithmic axis: linear near zero, log above."""
    top = max([v for v in values if v > 0] or [1.0])
    ax.set_yscale("symlog", linthresh=max(1.0, top / 100.0))
    ax.set_ylim(bottom=0)


# The paper's order of attack families (Sec. III-A), noise before patch within each.
PAPER_FAMILIES = ["flat", "random", "query", "reference"]


def in_order(values):
    """Distinct values in the order the run wrote them (the manifest's)."""
    return list(dict.fromkeys(values))


def paper_order(attacks):
    """Attacks in the paper's family order (flat, random, query, reference), others after, each as written."""
    def rank(name):
        family = name.split("-")[0]
        return PAPER_FAMILIES.index(family) if family in PAPER_FAMILIES else len(PAPER_FAMILIES)
    written = in_order(attacks)
    return sorted(written, key=lambda a: (rank(a), written.index(a)))


def panel_grid(count, width=6.0, height=4.5, columns=2):
    """One panel per item in a grid at most `columns` wide, each panel full size (fonts stay readable)."""
    cols = min(columns, count)
    rows = (count + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False)
    flat = [ax for row in axes for ax in row]
    for ax in flat[count:]:
        ax.set_visible(False)
    return fig, flat[:count]


# Boxes of one colour with the median drawn over them in black, so it shows in every box.
MEDIAN = {"color": "black", "linewidth": 2.0}


def write_page(out, parts, summary):
    """OUT/report.html from the page's parts, replaced whole (never half-written)."""
    parts.append("</body></html>")
    with open(os.path.join(out, "report.html.tmp"), "w") as f:
        f.write("\n".join(parts))
    os.replace(os.path.join(out, "report.html.tmp"), os.path.join(out, "report.html"))
    print(f"report: {os.path.join(out, 'report.html')} ({summary})", file=sys.stderr)
    return 0


def md_to_html(text):
    """Just enough Markdown for advpr's tables and headings."""
    out, in_table = [], False
    for line in text.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if all(set(c) <= set("-:") for c in cells):
                continue
            if not in_table:
                out.append("<table>")
                in_table = True
            out.append("<tr>" + "".join(f"<td>{html.escape(c).replace('**', '')}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if line.startswith("#"):
            out.append(f"<h3>{html.escape(line.lstrip('# '))}</h3>")
        elif line.strip():
            out.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        out.append("</table>")
    return "\n".join(out)


def sweep_report(results, runs):
    """A sweep folder (run000, run001, ...): Recall@1 of attacked queries vs the swept value."""
    out = os.path.join(results, "report")
    os.makedirs(out, exist_ok=True)
    points = []
    for run in runs:
        record = json.load(open(os.path.join(results, run, "record.json")))
        label = record.get("sweep_point", run)
        value = label.split("=", 1)[1] if label.count("=") == 1 else label
        points.append((run, label, value, record))
    recall = defaultdict(dict)  # descriptor -> value -> recall of attacked queries
    for run, label, value, record in points:
        path = os.path.join(results, run, "ablation_summary.csv")
        if not os.path.exists(path):
            continue
        by_desc = defaultdict(list)
        for r in read_csv(path):
            if r["metric"] == "recall_at_1" and r["attack"] != "clean":
                by_desc[r["descriptor"]].append(float(r["value"]))
        for d, vals in by_desc.items():
            recall[d][value] = 100 * sum(vals) / len(vals)
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>advpr sweep</title></head>"
             "<body style='font-family:sans-serif;max-width:1100px;margin:2em auto'>",
             f"<h1>advpr sweep: {html.escape(os.path.basename(os.path.abspath(results)))}</h1><ul>"]
    for run, label, value, record in points:
        parts.append(f"<li><a href='../{run}/report/report.html'>{html.escape(run)}</a>: {html.escape(label)}</li>")
    parts.append("</ul>")
    if recall:
        values = [p[2] for p in points]
        numeric = all(v.replace(".", "", 1).isdigit() for v in values)
        fig, ax = plt.subplots(figsize=(7, 4.5))
        md = ["| descriptor | " + " | ".join(values) + " |", "|---|" + "---:|" * len(values)]
        for d in sorted(recall):
            ys = [recall[d].get(v, float("nan")) for v in values]
            xs = [float(v) for v in values] if numeric else list(range(len(values)))
            ax.plot(xs, ys, marker="o", label=d)
            md.append(f"| {d} | " + " | ".join(f"{y:.1f}" for y in ys) + " |")
        if not numeric:
            ax.set_xticks(range(len(values)), values, rotation=30, ha="right")
        ax.set_xlabel(points[0][1].split("=", 1)[0] if points[0][1].count("=") == 1 else "sweep point")
        ax.set_ylabel("Recall@1 of attacked queries (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, out, "sweep_recall")
        with open(os.path.join(out, "sweep_recall.md"), "w") as f:
            f.write("Recall@1 (%) of attacked queries per swept value\n\n" + "\n".join(md) + "\n")
        parts.append("<h2>Recall@1 vs swept value</h2><img src='sweep_recall.png' style='max-width:100%'>")
        parts.append(md_to_html("\n".join(md)))
    parts += sweep_table2(results, points, out)
    return write_page(out, parts, f"sweep of {len(points)} runs")


SWEEP_METRICS = [("mean_error", "mean along-track error", 1.0), ("attacked_share", "attacked (%)", 100.0),
                 ("completed_share", "traverses completed (%)", 100.0)]


def sweep_table2(results, points, out):
    """Table II's metrics (mean error, attacked share, completed share) vs the swept value, one line per
    descriptor x method; a method whose own parameter is swept is labelled with that parameter."""
    key = points[0][1].split("=", 1)[0] if points[0][1].count("=") == 1 else ""
    swept_method, swept_param = "", key
    if key.startswith("methods."):
        swept_method, swept_param = key.split(".")[1], key.split(".")[-1]
    series = defaultdict(dict)  # (descriptor, method) -> value -> {metric: v}
    for run, label, value, record in points:
        path = os.path.join(results, run, "summary.csv")
        if not os.path.exists(path):
            continue
        for r in read_csv(path):
            if r["metric"] in {m for m, _, _ in SWEEP_METRICS}:
                series[(r["descriptor"], r["method"])].setdefault(value, {})[r["metric"]] = float(r["value"])
    if not series:
        return []
    values = [p[2] for p in points]
    numeric = all(v.replace(".", "", 1).replace("-", "", 1).isdigit() for v in values)
    xs = [float(v) for v in values] if numeric else list(range(len(values)))
    label_of = lambda d, m: f"{d} / {m} [{swept_param} = x]" if m == swept_method else f"{d} / {m}"  # noqa: E731
    fig, axes = plt.subplots(1, len(SWEEP_METRICS), figsize=(5 * len(SWEEP_METRICS), 4.2))
    md = []
    for ax, (metric, title, scale) in zip(axes, SWEEP_METRICS):
        md += [f"\n{title}\n", "| descriptor / method | " + " | ".join(values) + " |", "|---|" + "---:|" * len(values)]
        for (d, m), by_value in series.items():
            ys = [scale * by_value.get(v, {}).get(metric, float("nan")) for v in values]
            ax.plot(xs, ys, marker="o", lw=2.2 if m == swept_method else 1.0, label=label_of(d, m))
            md.append(f"| {label_of(d, m)} | " + " | ".join(f"{y:.2f}" for y in ys) + " |")
        if not numeric:
            ax.set_xticks(range(len(values)), values, rotation=30, ha="right")
        ax.set_xlabel(key or "sweep point")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[-1].legend(fontsize=6, loc="best")
    save(fig, out, "sweep_table2")
    with open(os.path.join(out, "sweep_table2.md"), "w") as f:
        f.write("Table II metrics per swept value\n" + "\n".join(md) + "\n")
    return ["<h2>Table II metrics vs swept value</h2><img src='sweep_table2.png' style='max-width:100%'>",
            md_to_html("\n".join(md))]
