"""What report.py's pages share: CSV and figure I/O, the figures' axes, order
and layout, the Markdown-to-HTML helper, and the sweep page (a folder of
run000, run001, ...). report.py imports it from the folder it sits in."""
import csv
import html
import json
import os
import re
import sys
import time
from collections import defaultdict

import matplotlib.pyplot as plt

STARTED = time.time()  # this render's start: the files written since are its own
MADE_LIST = ".advpr-report"  # the report folder's files advpr made, one name a line


def list_made(out):
    """OUT/.advpr-report: the files this render wrote (modified since it
    started) and those an earlier render listed that are still there -- what
    advpr may remove from the folder (--force); a user's own files there are
    never listed."""
    listed = set()
    try:
        listed = {n for n in open(os.path.join(out, MADE_LIST)).read().split("\n") if n}
    except OSError:
        pass
    made = {n for n in os.listdir(out) if n != MADE_LIST and os.path.isfile(os.path.join(out, n))
            and (n in listed or os.path.getmtime(os.path.join(out, n)) >= STARTED - 1)}
    with open(os.path.join(out, MADE_LIST + ".tmp"), "w") as f:
        f.write("".join(n + "\n" for n in sorted(made)))
    os.replace(os.path.join(out, MADE_LIST + ".tmp"), os.path.join(out, MADE_LIST))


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
    list_made(out)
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


_NEXT_KEY = re.compile(r",(?=[A-Za-z_][\w.\-]*=)")  # a value may hold commas (a list), a key never does


def sweep_values(label):
    """{'scenario.zones': '4', 'methods.aad.detector.params.tp': '0.9'} from a run's sweep_point."""
    out = {}
    for part in _NEXT_KEY.split(label or ""):
        key, sep, value = part.partition("=")
        if sep:
            out[key] = value
    return out


def _number(value):
    try:
        return float(value)
    except ValueError:
        return None


def short(key):
    return key.split(".")[-1] if key else key


class SweepLayout:
    """Which swept key goes where: x (the key with the most values, numeric first: a numeric axis), colour
    (the next), facet rows (a third); more keys join the colour. Labels are the keys' last parts."""

    def __init__(self, points):
        self.keys = list(dict.fromkeys(k for p in points for k in p["values"]))
        distinct = {k: list(dict.fromkeys(p["values"].get(k, "") for p in points)) for k in self.keys}
        numeric = {k: all(_number(v) is not None for v in distinct[k]) for k in self.keys}
        order = sorted(self.keys, key=lambda k: (-len(distinct[k]), not numeric[k], self.keys.index(k)))
        self.x = order[0] if order else ""
        self.facet = order[2] if len(order) > 2 and len(distinct[order[2]]) > 1 else ""
        self.colour = [k for k in order[1:] if k != self.facet]
        self.numeric = bool(self.x) and numeric[self.x]
        values = distinct.get(self.x, [""])
        self.x_values = sorted(values, key=_number) if self.numeric else values
        self.facet_values = distinct[self.facet] if self.facet else [""]

    def x_of(self, point):
        v = point["values"].get(self.x, "")
        return _number(v) if self.numeric else self.x_values.index(v)

    def colour_of(self, point):
        return ", ".join(f"{short(k)}={point['values'].get(k, '')}" for k in self.colour)

    def columns(self, xs):
        return [f"{x:g}" if self.numeric else str(self.x_values[int(x)]) for x in xs]

    def axis(self, ax):
        if not self.numeric:
            ax.set_xticks(range(len(self.x_values)), self.x_values, rotation=30, ha="right")
        ax.set_xlabel(self.x or "sweep point")


# Distinct styles for many lines: 20 colours (tab10, then tab20's light tones) x 4 markers x 2 dash patterns
# before any repeats; up to 10 lines keep tab10's strong colours.
def line_style(i):
    colour = plt.get_cmap("tab10")(i) if i < 10 else plt.get_cmap("tab20")(2 * ((i - 10) % 10) + 1)
    return dict(color=colour, marker="osD^"[(i // 20) % 4], linestyle=["-", "--"][(i // 80) % 2])


def sweep_report(results, runs):
    """A sweep folder (run000, run001, ...): Recall@1 of attacked queries and Table II's metrics against the
    swept keys, the points listed with links to their runs."""
    out = os.path.join(results, "report")
    os.makedirs(out, exist_ok=True)
    points = []
    for run in runs:
        record = json.load(open(os.path.join(results, run, "record.json")))
        label = record.get("sweep_point", run)
        points.append({"run": run, "label": label, "values": sweep_values(label), "record": record})
    layout = SweepLayout(points)
    unit = (points[0]["record"].get("dataset") or {}).get("unit", "") if points else ""
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>advpr sweep</title>"
             "<style>.scroll{overflow-x:auto;max-width:100%} table{border-collapse:collapse;font-size:0.85em}"
             "th,td{border:1px solid #ccc;padding:2px 6px;white-space:nowrap}</style></head>"
             "<body style='font-family:sans-serif;max-width:1200px;margin:2em auto'>",
             f"<h1>advpr sweep: {html.escape(os.path.basename(os.path.abspath(results)))}</h1>",
             f"<p>{len(points)} points; x: <code>{html.escape(layout.x)}</code>"
             + (f", colour: <code>{html.escape(', '.join(layout.colour))}</code>" if layout.colour else "")
             + (f", rows: <code>{html.escape(layout.facet)}</code>" if layout.facet else "") + ".</p><ul>"]
    for p in points:
        page = os.path.join(results, p["run"], "report", "report.html")
        link = f"../{p['run']}/report/report.html" if os.path.exists(page) else f"../{p['run']}/"
        note = "" if os.path.exists(page) else \
            f" (its own report: <code>advpr report {html.escape(os.path.join(results, p['run']))}</code>)"
        parts.append(f"<li><a href='{link}'>{html.escape(p['run'])}</a>: {html.escape(p['label'])}{note}</li>")
    parts.append("</ul>")
    parts += sweep_recall(results, points, layout, out)
    parts += sweep_table2(results, points, layout, out, unit)
    return write_page(out, parts, f"sweep of {len(points)} runs")


def _table(title, columns, rows):
    md = [f"\n{title}\n", "| line | " + " | ".join(columns) + " |", "|---|" + "---:|" * len(columns)]
    md += [f"| {name} | " + " | ".join("–" if v != v else f"{v:.2f}" for v in values) + " |" for name, values in rows]
    return md


def _constant(values):
    values = list(values)
    return all(v == values[0] or (v != v and values[0] != values[0]) for v in values)


def sweep_recall(results, points, layout, out):
    series = defaultdict(dict)  # line label -> x -> recall (%)
    for p in points:
        path = os.path.join(results, p["run"], "ablation_summary.csv")
        if not os.path.exists(path):
            continue
        by_desc = defaultdict(list)
        for r in read_csv(path):
            if r["metric"] == "recall_at_1" and r["attack"] != "clean":
                by_desc[r["descriptor"]].append(float(r["value"]))
        for d, vals in by_desc.items():
            name = d + (f" [{layout.colour_of(p)}]" if layout.colour else "")
            series[name][layout.x_of(p)] = 100 * sum(vals) / len(vals)
    if not series:
        return []
    xs = sorted({x for line in series.values() for x in line})
    if all(_constant(line.values()) for line in series.values()):  # computed once per sweep (a shared study)
        md = ["\n| descriptor | Recall@1 (%) of attacked queries |", "|---|---:|"]
        md += [f"| {name} | {next(iter(line.values())):.2f} |" for name, line in series.items()]
        with open(os.path.join(out, "sweep_recall.md"), "w") as f:
            f.write("\n".join(md) + "\n")
        return ["<h2>Recall@1 of attacked queries</h2><p>The attack ablation is the same at every point: no swept "
                "key changes it, so the sweep computed it once.</p>",
                "<div class='scroll'>" + md_to_html("\n".join(md)) + "</div>"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, (name, line) in enumerate(series.items()):
        ax.plot(xs, [line.get(x, float("nan")) for x in xs], label=name, **line_style(i))
    layout.axis(ax)
    ax.set_ylabel("Recall@1 of attacked queries (%)")
    ax.set_ylim(0, 100)  # the whole range: a small change is not drawn as a cliff
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    save(fig, out, "sweep_recall")
    md = _table("Recall@1 (%) of attacked queries", layout.columns(xs),
                [(name, [line.get(x, float("nan")) for x in xs]) for name, line in series.items()])
    with open(os.path.join(out, "sweep_recall.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    return ["<h2>Recall@1 vs swept value</h2><img src='sweep_recall.png' style='max-width:100%'>",
            "<div class='scroll'>" + md_to_html("\n".join(md)) + "</div>"]


SWEEP_METRICS = [("mean_error", "mean along-track error", 1.0), ("attacked_share", "attacked (%)", 100.0),
                 ("completed_share", "traverses completed (%)", 100.0)]


def sweep_table2(results, points, layout, out, unit):
    """Table II's metrics (mean error, attacked share, completed share) against x, one line per descriptor x
    method (x colour key), one row of panels per facet value; a method whose own parameter is x is labelled
    with it and drawn thicker."""
    swept_method, swept_param = "", short(layout.x)
    if layout.x.startswith("methods."):
        swept_method = layout.x.split(".")[1]
    label_of = lambda d, m: f"{d} / {m} [{swept_param} = x]" if m == swept_method else f"{d} / {m}"  # noqa: E731
    series = defaultdict(lambda: defaultdict(dict))  # facet -> line -> x -> {metric: value}
    for p in points:
        path = os.path.join(results, p["run"], "summary.csv")
        if not os.path.exists(path):
            continue
        facet = p["values"].get(layout.facet, "") if layout.facet else ""
        for r in read_csv(path):
            if r["metric"] in {m for m, _, _ in SWEEP_METRICS}:
                name = label_of(r["descriptor"], r["method"]) + (f" [{layout.colour_of(p)}]" if layout.colour else "")
                series[facet][name].setdefault(layout.x_of(p), {})[r["metric"]] = float(r["value"])
    if not series:
        return []
    # Only what varies is drawn: a line the same at every x (a method no swept key touches) is listed instead.
    flat = sorted({n for f in series for n, line in series[f].items()
                   if all(_constant(v.get(m, float("nan")) for v in line.values()) for m, _, _ in SWEEP_METRICS)})
    for f in series:
        for n in flat:
            series[f].pop(n, None)
    series = {f: lines for f, lines in series.items() if lines}
    if not series:
        return [f"<h2>Table II metrics</h2><p>No method's Table II metrics change across the sweep "
                f"({html.escape(', '.join(flat))}).</p>"]
    facets = [f for f in layout.facet_values if f in series]
    fig, axes = plt.subplots(len(facets), len(SWEEP_METRICS), figsize=(5 * len(SWEEP_METRICS), 3.8 * len(facets)),
                             squeeze=False)
    names = list(dict.fromkeys(n for f in facets for n in series[f]))
    md = []
    for row, facet in enumerate(facets):
        xs = sorted({x for line in series[facet].values() for x in line})
        for ax, (metric, title, scale) in zip(axes[row], SWEEP_METRICS):
            rows = []
            for name, line in series[facet].items():
                ys = [scale * line.get(x, {}).get(metric, float("nan")) for x in xs]
                ax.plot(xs, ys, lw=2.2 if f"[{swept_param} = x]" in name else 1.1, label=name,
                        **line_style(names.index(name)))
                rows.append((name, ys))
            layout.axis(ax)
            ax.set_ylabel(f"{title} ({unit})" if metric == "mean_error" and unit else title)
            if metric != "mean_error":
                ax.set_ylim(0, 100)
            ax.set_title(title + (f" -- {short(layout.facet)} = {facet}" if layout.facet else ""), fontsize=10)
            ax.grid(alpha=0.3)
            md += _table(title + (f", {layout.facet} = {facet}" if layout.facet else ""), layout.columns(xs), rows)
    handles, labels = axes[0][-1].get_legend_handles_labels()
    fig.tight_layout()
    fig.legend(handles, labels, fontsize=9, loc="upper left", bbox_to_anchor=(1.0, 0.98), borderaxespad=0)
    save(fig, out, "sweep_table2")
    with open(os.path.join(out, "sweep_table2.md"), "w") as f:
        f.write("Table II metrics per swept value\n" + "\n".join(md) + "\n")
    unchanged = (f"<p>The same at every point, so not drawn: {html.escape(', '.join(flat))}.</p>" if flat else "")
    return ["<h2>Table II metrics vs swept value</h2><img src='sweep_table2.png' style='max-width:100%'>" + unchanged,
            "<div class='scroll'>" + md_to_html("\n".join(md)) + "</div>"]
