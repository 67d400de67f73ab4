#!/usr/bin/env python3
"""The comparison page of an advpr results database (`advpr db report`).

    db_report.py DATABASE OUT.html

One static HTML file, no network, no external scripts (OMPL's Planner Arena
is the anchor): a leaderboard of detectors outside the loop (AUC and PR-AUC
with 95% intervals, TPR at FPR 5%) across data sets x descriptors x attacks x
shares; the same detectors in the loop (mean along-track error with a 95%
interval over trials, detector TPR / FPR); and the paper's Table II for every
paradigm run. Selects above each table filter its rows; every row links to
its run's report. Only the standard library: sqlite3 and html.
"""
import html
import math
import os
import re
import sqlite3
import sys

SCHEMA = "advpr-results-db/1"
STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 2em; } h3 { font-size: 1em; }
.scroll { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: right; white-space: nowrap; }
th { background: #f0f0f0; white-space: normal; max-width: 6em; vertical-align: bottom; } td.text { text-align: left; }
td.wrap { white-space: normal; min-width: 12em; max-width: 18em; }
td.point { white-space: normal; overflow-wrap: anywhere; max-width: 12em; color: #555; font-size: 0.9em; }
tr.best td { background: #e8f4e8; }
.filters { margin: 0.5em 0; } .filters label { margin-right: 1em; }
.note { color: #555; font-size: 0.85em; max-width: 60em; }
#selfcheck { color: #888; font-size: 0.75em; margin-top: 3em; }
"""
# Filters: each select hides the rows whose data-<column> differs; the page
# checks itself after loading (errors and broken images land in #selfcheck,
# which tests/db_report.sh reads from headless Chromium's DOM).
SCRIPT = """
var pageErrors = [];
window.addEventListener('error', function (e) { pageErrors.push(String(e.message)); });
function applyFilters(table) {
  var selects = document.querySelectorAll('select[data-table="' + table + '"]');
  var rows = document.querySelectorAll('#' + table + ' tbody tr');
  rows.forEach(function (row) {
    var show = true;
    selects.forEach(function (s) { if (s.value !== '' && row.dataset[s.dataset.column] !== s.value) show = false; });
    row.style.display = show ? '' : 'none';
  });
}
window.addEventListener('load', function () {
  document.querySelectorAll('select[data-table]').forEach(function (s) {
    s.addEventListener('change', function () { applyFilters(s.dataset.table); });
    applyFilters(s.dataset.table);
  });
  var images = document.querySelectorAll('img'), broken = 0;
  images.forEach(function (i) { if (!i.complete || i.naturalWidth === 0) broken++; });
  // Tables whose right edge lies past the window: a column a reader would have to scroll to.
  var wide = 0;
  document.querySelectorAll('table').forEach(function (t) {
    if (t.getBoundingClientRect().left + t.scrollWidth > window.innerWidth) wide++;
  });
  document.getElementById('selfcheck').textContent =
      'selfcheck: errors=' + pageErrors.length + ' images=' + images.length + ' broken=' + broken +
      ' wide=' + wide + ' rows=' + document.querySelectorAll('tbody tr').length +
      (pageErrors.length ? ' ' + pageErrors.join('; ') : '');
});
"""


def connect(path):
    if not os.path.exists(path):
        sys.exit(f"db_report.py: {path} does not exist")
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        schema = db.execute("SELECT value FROM meta WHERE key = 'schema'").fetchone()
    except sqlite3.DatabaseError as e:
        sys.exit(f"db_report.py: {path} is not an advpr results database ({e})")
    if not schema or schema[0] != SCHEMA:
        sys.exit(f"db_report.py: {path} has schema {schema and schema[0]!r}; this page reads {SCHEMA}")
    return db


def number(v, digits=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{digits}f}"


def report_link(run, out_dir):
    page = os.path.join(run["folder"], "report", "report.html")
    target = page if os.path.exists(page) else run["folder"]
    return html.escape(os.path.relpath(target, out_dir))


def table(table_id, columns, rows, filters, initial=None):
    """rows: (cells, data attributes, css class); filters: the data columns that get a select; initial:
    the value a select starts at (the page opens on the pooled rows, not all of them)."""
    initial = initial or {}
    out = ['<div class="filters">']
    for column in filters:
        values = sorted({str(attrs[column]) for _, attrs, _ in rows})
        start = initial.get(column) if initial.get(column) in values else ""
        options = "".join(f'<option value="{html.escape(v)}"{" selected" if v == start else ""}>{html.escape(v)}</option>'
                          for v in values)
        out.append(f'<label>{html.escape(column)} <select data-table="{table_id}" data-column="{column}">'
                   f'<option value="">(any)</option>{options}</select></label>')
    out.append(f'</div><div class="scroll"><table id="{table_id}"><thead><tr>')
    out += [f"<th>{html.escape(c)}</th>" for c in columns]
    out.append("</tr></thead><tbody>")
    for cells, attrs, css in rows:
        data = " ".join(f'data-{k}="{html.escape(str(v))}"' for k, v in attrs.items())
        out.append(f'<tr class="{css}" {data}>' + "".join(cells) + "</tr>")
    out.append("</tbody></table></div>")
    return "".join(out)


def text_cell(v):
    return f'<td class="text">{html.escape(str(v))}</td>'


def runs_of(db):
    db.row_factory = sqlite3.Row
    return {r["run_id"]: dict(r) for r in db.execute("SELECT * FROM runs ORDER BY run_id")}


def offline_leaderboard(db, runs, out_dir):
    """Detector evaluations: one row per run x descriptor x detector x attack x share."""
    values = {}
    for r in db.execute("SELECT run_id, descriptor, detector, attack, share, metric, value FROM evaluation"):
        values.setdefault((r[0], r[1], r[2], r[3], r[4]), {})[r[5]] = r[6]
    rows = []
    for (run_id, descriptor, detector, attack, share), m in values.items():
        run = runs[run_id]
        link = f'<td class="text"><a href="{report_link(run, out_dir)}">{html.escape(run["name"])}</a></td>'
        cells = [text_cell(run["dataset"]), text_cell(descriptor), text_cell(detector), text_cell(attack),
                 f"<td>{'all' if share is None else number(share, 2)}</td>",
                 f"<td>{number(m.get('auc'))} [{number(m.get('auc_low'))}, {number(m.get('auc_high'))}]</td>",
                 f"<td>{number(m.get('pr_auc'))} [{number(m.get('pr_auc_low'))}, {number(m.get('pr_auc_high'))}]</td>",
                 f"<td>{number(m.get('tpr@0.05'))}</td>", f"<td>{number(m.get('fpr@0.05'))}</td>", link]
        rows.append((m.get("auc") or 0, cells, {"dataset": run["dataset"], "descriptor": descriptor, "attack": attack,
                                                "share": "all" if share is None else number(share, 2), "detector": detector}))
    rows.sort(key=lambda r: (r[2]["dataset"], r[2]["descriptor"], r[2]["attack"], r[2]["share"], -r[0]))
    best = {}
    for auc, _, a in rows:
        key = (a["dataset"], a["descriptor"], a["attack"], a["share"])
        best[key] = max(best.get(key, -1), auc)
    return table("offline", ["data set", "descriptor", "detector", "attack", "share", "AUC [95%]", "PR-AUC [95%]",
                             "TPR @ FPR 5%", "FPR realised", "run"],
                 [(cells, a, "best" if auc == best[(a["dataset"], a["descriptor"], a["attack"], a["share"])] else "")
                  for auc, cells, a in rows],
                 ["dataset", "descriptor", "attack", "share", "detector"], {"attack": "all", "share": "all"})


def interval(values):
    values = [v for v in values if v is not None]
    if not values:
        return None, None
    mean = sum(values) / len(values)
    if len(values) < 2:
        return mean, None
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))
    return mean, 1.96 * sd / math.sqrt(len(values))


# The loop page's rate columns: the headline detector rates and their splits.
LOOP_RATES = ["detector_tpr", "detector_tpr_harmful", "detector_tpr_harmless", "detector_fpr",
              "detector_fpr_correct_match", "detector_fpr_wrong_match", "unsafe_share", "completed_share"]
LOOP_RATE_HEADINGS = {"detector_tpr": "TPR", "detector_tpr_harmful": "TPR harmful",
                      "detector_tpr_harmless": "TPR harmless", "detector_fpr": "FPR",
                      "detector_fpr_correct_match": "FPR correct", "detector_fpr_wrong_match": "FPR wrong",
                      "unsafe_share": "unsafe share", "completed_share": "completed share"}


def loop_leaderboard(db, runs, out_dir):
    """Paradigm runs: per run x descriptor x method, the mean error over trials and the detector's rates."""
    errors = {}
    for r in db.execute("SELECT run_id, descriptor, method, value FROM trials WHERE metric = 'mean_error' AND attack = ''"):
        errors.setdefault((r[0], r[1], r[2]), []).append(r[3])
    rates = {}
    for r in db.execute("SELECT run_id, descriptor, method, metric, value FROM metrics WHERE attack = '' AND metric IN "
                        "(" + ", ".join(f"'{k}'" for k in LOOP_RATES + ["simulated"]) + ")"):
        rates.setdefault((r[0], r[1], r[2]), {})[r[3]] = r[4]
    rows = []
    for (run_id, descriptor, method), values in errors.items():
        run = runs[run_id]
        mean, half = interval(values)
        r = rates.get((run_id, descriptor, method), {})
        simulated = bool(r.get("simulated"))
        link = f'<td class="text wrap"><a href="{report_link(run, out_dir)}">{html.escape(run["name"])}</a></td>'
        point = run["sweep_point"] or ""
        cells = ([text_cell(run["dataset"]), link, f'<td class="text point">{html.escape(point or "–")}</td>',
                  text_cell(descriptor), text_cell(method + (" (sim.)" if simulated else "")),
                  f"<td>{number(mean, 2)} ± {number(half, 2)}</td>", f"<td>{len(values)}</td>"] +
                 [f"<td>{number(r.get(k))}</td>" for k in LOOP_RATES])
        rows.append((mean if mean is not None else math.inf, cells,
                     {"dataset": run["dataset"], "descriptor": descriptor, "method": method, "run": run["name"],
                      "point": point or "–", "simulated": simulated, "order": run_id}))
    # A study's rows together: its run (manifest), then each sweep point's descriptors with their methods by error.
    rows.sort(key=lambda r: (r[2]["dataset"], r[2]["run"], r[2]["order"], r[2]["descriptor"], r[0]))
    # The best *real* method of each run and descriptor: a simulated detector reads the ground truth, so it is no candidate.
    best = {}
    for mean, _, a in rows:
        if a["simulated"]:
            continue
        key = (a["dataset"], a["order"], a["descriptor"])
        best[key] = min(best.get(key, math.inf), mean)
    unit = {r["dataset"]: r["unit"] for r in runs.values()}
    note = ", ".join(f"{d}: {u}" for d, u in sorted(unit.items()) if d)
    return (f'<p class="note">Mean along-track error (units: {html.escape(note)}) with a 95% interval over trials '
            '(normal approximation), and each detector\'s rates in the loop split by what they flag; '
            '(sim.) marks a simulated detector, which reads the ground truth. Rows are grouped by run and sweep '
            'point (each point of a sweep is a run of its own); the best real method of each run and descriptor is '
            'shaded.</p>' +
            table("loop", ["data set", "run", "sweep point", "descriptor", "method", "mean error ± 95%", "trials"] +
                  [LOOP_RATE_HEADINGS[k] for k in LOOP_RATES],
                  [(cells, {k: v for k, v in a.items() if k != "order"},
                    "best" if not a["simulated"] and mean == best.get((a["dataset"], a["order"], a["descriptor"]))
                    else "") for mean, cells, a in rows],
                  ["dataset", "run", "point", "descriptor", "method"]))


def attackers_of(run):
    """A run's attacks as "name (threat model)", read from its resolved manifest's top-level attacks list."""
    text = run.get("resolved_manifest") or ""
    block = re.search(r"(?m)^attacks:\n((?:[ \t]+.*\n?)*)", text)
    names = []
    for entry in re.split(r"(?m)^\s*- plugin: ", block.group(1) if block else "")[1:]:
        name = re.search(r"(?m)^\s*name: (.+)$", entry)
        threat = re.search(r"(?m)^\s*threat_model: (\w+)$", entry)
        names.append(f"{name.group(1).strip() if name else '?'} ({threat.group(1) if threat else 'oblivious'})")
    return ", ".join(names) or "?"


def worst_case(db, runs, out_dir):
    """Each real detector's worst case over the attackers it met in the loop: the run where it ended farthest off."""
    errors, rates = {}, {}
    for run_id, descriptor, method, value in db.execute(
            "SELECT run_id, descriptor, method, value FROM metrics WHERE attack = '' AND metric = 'mean_error'"):
        errors[(run_id, descriptor, method)] = value
    for run_id, descriptor, method, metric, value in db.execute(
            "SELECT run_id, descriptor, method, metric, value FROM metrics WHERE attack = '' AND metric IN "
            "('simulated', 'detector_tpr_harmful', 'detector_tpr')"):
        rates.setdefault((run_id, descriptor, method), {})[metric] = value
    # The runs of one manifest (its seeds and other sweep points) are pooled: one attacker, its mean over them.
    pooled = {}
    for (run_id, descriptor, method), error in errors.items():
        r = rates.get((run_id, descriptor, method), {})
        if error is None or "detector_tpr" not in r or r.get("simulated"):
            continue  # no detector, or a simulated one (it reads the truth: no attacker can adapt to it)
        key = (runs[run_id]["dataset"], descriptor, method, runs[run_id]["name"])
        pooled.setdefault(key, []).append((error, r.get("detector_tpr_harmful"), run_id))
    cases = {}
    for (dataset, descriptor, method, _), seen in pooled.items():
        harmful = [h for _, h, _ in seen if h is not None]
        cases.setdefault((dataset, descriptor, method), []).append(
            (sum(e for e, _, _ in seen) / len(seen), {"detector_tpr_harmful": sum(harmful) / len(harmful) if harmful
                                                      else None}, seen[0][2]))
    rows = []
    for (dataset, descriptor, method), seen in cases.items():
        worst, best = max(seen, key=lambda c: c[0]), min(seen, key=lambda c: c[0])
        worst, best = (worst[0], worst[2], worst[1]), (best[0], best[2], best[1])
        run = runs[worst[1]]
        link = f'<td class="text"><a href="{report_link(run, out_dir)}">{html.escape(run["name"])}</a></td>'
        cells = [text_cell(dataset), text_cell(descriptor), text_cell(method), f"<td>{number(worst[0], 2)}</td>",
                 text_cell(attackers_of(run)), link, f"<td>{number(worst[2].get('detector_tpr_harmful'))}</td>",
                 f"<td>{number(best[0], 2)}</td>", text_cell(attackers_of(runs[best[1]])), f"<td>{len(seen)}</td>"]
        rows.append((worst[0], cells, {"dataset": dataset, "descriptor": descriptor, "method": method}))
    rows.sort(key=lambda r: (r[2]["dataset"], r[2]["descriptor"], r[0]))
    if not rows:
        return "<p>No paradigm run with a real detector in the database.</p>"
    return ('<p class="note">Each real detector ranked by its worst case: over every paradigm run in the database '
            'with that data set, descriptor and method name (the runs of one manifest, its seeds, pooled), the '
            'manifest where its mean error was highest, with that run\'s attackers and their threat models '
            '(docs/paradigm.md), its TPR on harmful attacks there, and its best case beside it. Manifests differ in '
            'more than the attacker; follow the link.</p>' +
            table("worst", ["data set", "descriptor", "method", "worst mean error", "worst attacker", "run",
                            "TPR harmful there", "best mean error", "best attacker", "manifests"],
                  [(cells, a, "") for _, cells, a in rows], ["dataset", "descriptor", "method"]))


# Table II's rows (paper IV), in its order; a run's other metrics are in its own report.
TABLE_TWO = ["mean_error", "median_error", "max_error", "attacked_share", "unsafe_share", "longest_attack",
             "loss_of_vehicle", "recall_at_1", "detector_tpr", "detector_fpr"]


def table_two(db, runs, out_dir):
    """Every paradigm run's Table II: metrics down, methods across, one table per descriptor."""
    parts = []
    for run_id, run in runs.items():
        if run["kind"] != "paradigm":
            continue
        cells, methods, metrics = {}, [], []
        for descriptor, method, metric, value in db.execute(
                "SELECT descriptor, method, metric, value FROM metrics WHERE run_id = ? AND attack = '' ORDER BY rowid",
                (run_id,)):
            cells[(descriptor, method, metric)] = value
            if method not in methods:
                methods.append(method)
            if metric not in metrics and metric in TABLE_TWO:
                metrics.append(metric)
        metrics.sort(key=TABLE_TWO.index)
        descriptors = list(dict.fromkeys(d for d, _, _ in cells))
        link = report_link(run, out_dir)
        parts.append(f'<h3>{html.escape(run["name"])} ({html.escape(run["dataset"] or "")}, {run["trials"]} trials'
                     f'{", " + html.escape(run["sweep_point"]) if run["sweep_point"] else ""}) '
                     f'<a href="{link}">report</a></h3>')
        for descriptor in descriptors:
            rows = []
            for metric in metrics:
                row = [text_cell(descriptor), text_cell(metric)]
                row += [f"<td>{number(cells.get((descriptor, m, metric)))}</td>" for m in methods]
                rows.append((row, {}, ""))
            parts.append(table(f"t2-{run_id}-{len(parts)}", ["descriptor", "metric"] + methods, rows, []))
    return "".join(parts) or "<p>No paradigm runs in the database.</p>"


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: db_report.py DATABASE OUT.html")
    db = connect(argv[1])
    runs = runs_of(db)
    db.row_factory = None
    out = os.path.abspath(argv[2])
    out_dir = os.path.dirname(out)
    datasets = sorted({r["dataset"] for r in runs.values() if r["dataset"]})
    body = [f"<h1>advpr: {len(runs)} runs compared</h1>",
            f'<p class="note">Database {html.escape(os.path.abspath(argv[1]))}; data sets: '
            f'{html.escape(", ".join(datasets))}. Filter each table with its selects; every row links to its run.</p>',
            "<h2>Detectors outside the loop (detector evaluations)</h2>", offline_leaderboard(db, runs, out_dir),
            "<h2>Methods in the loop (paradigm runs)</h2>", loop_leaderboard(db, runs, out_dir),
            "<h2>Real detectors against their strongest attacker (in the loop)</h2>", worst_case(db, runs, out_dir),
            "<h2>Table II of each paradigm run</h2>", table_two(db, runs, out_dir),
            '<div id="selfcheck">selfcheck: not run</div>']
    page = (f'<!DOCTYPE html><html><head><meta charset="utf-8"><title>advpr comparison</title>'
            f'<style>{STYLE}</style><script>{SCRIPT}</script></head><body>{"".join(body)}</body></html>')
    os.makedirs(out_dir, exist_ok=True)
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
