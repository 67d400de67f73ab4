"""The detector evaluation's figures (report.py draws them for a kind:
detector_evaluation results folder): ROC curves per descriptor x detector
and the AUC per attack type."""
from collections import defaultdict

import matplotlib.pyplot as plt

from report_pages import save


def roc_curves(rows, out):
    """One panel per descriptor x detector: ROC per share attacked, all attacks pooled."""
    curves = defaultdict(list)
    for r in rows:
        if r["attack"] == "all":
            curves[(r["descriptor"], r["detector"], r["fraction"])].append((float(r["fpr"]), float(r["tpr"])))
    if not curves:
        return "roc.csv has no pooled ('all') curves"
    descriptors = sorted({k[0] for k in curves}, key=lambda d: [r["descriptor"] for r in rows].index(d))
    detectors = sorted({k[1] for k in curves}, key=lambda d: [r["detector"] for r in rows].index(d))
    fig, axes = plt.subplots(len(descriptors), len(detectors), figsize=(2.6 * len(detectors), 2.6 * len(descriptors)),
                             squeeze=False, sharex=True, sharey=True)
    for i, d in enumerate(descriptors):
        for j, det in enumerate(detectors):
            ax = axes[i][j]
            ax.plot([0, 1], [0, 1], color="#bbb", lw=0.8, ls="--")
            fractions = sorted({k[2] for k in curves if k[0] == d and k[1] == det and k[2] != "all"}, key=float)
            for f in fractions:
                pts = sorted(curves[(d, det, f)])
                ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=1.2, label=f"{100 * float(f):.0f}%")
            if (d, det, "all") in curves:
                pts = sorted(curves[(d, det, "all")])
                ax.plot([p[0] for p in pts], [p[1] for p in pts], color="k", lw=1.8, label="pooled")
            if i == 0:
                ax.set_title(det, fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{d}\nTPR", fontsize=8)
            if i == len(descriptors) - 1:
                ax.set_xlabel("FPR", fontsize=8)
    axes[0][-1].legend(fontsize=6, title="attacked", title_fontsize=6, loc="lower right")
    fig.suptitle("ROC on the evaluation split (clean vs attacked queries)")
    save(fig, out, "roc_curves")
    return None


def auc_by_attack(rows, out):
    """Heat map: rows descriptor / detector, columns attack type, AUC pooled over shares."""
    cells = {}
    for r in rows:
        if r["fraction"] == "all" and r["metric"] == "auc":
            cells[(r["descriptor"], r["detector"], r["attack"])] = float(r["value"])
    if not cells:
        return "detector_evaluation.csv has no pooled AUC rows"
    keys = list(dict.fromkeys((k[0], k[1]) for k in cells))
    attacks = list(dict.fromkeys(k[2] for k in cells))
    grid = [[cells.get((d, det, a), float("nan")) for a in attacks] for d, det in keys]
    fig, ax = plt.subplots(figsize=(1.0 + 0.8 * len(attacks), 0.8 + 0.28 * len(keys)))
    im = ax.imshow(grid, vmin=0.0, vmax=1.0, cmap="RdYlGn", aspect="auto")
    ax.set_xticks(range(len(attacks)), attacks, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(keys)), [f"{d} / {det}" for d, det in keys], fontsize=7)
    for i, row in enumerate(grid):
        for j, v in enumerate(row):
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=6)
    fig.colorbar(im, ax=ax, label="AUC")
    save(fig, out, "auc_by_attack")
    return None
