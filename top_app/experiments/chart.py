"""The category success rates as grouped bars, TOP against the thesis (its Figure 5.5).

The first panel is the Figure 5.5 comparison proper (all categories over experiments 1 to 5;
the thesis's repeat of 5), then one panel per experiment that ran. TOP's bars carry their 95 %
Wilson intervals: with five tries an experiment's rate is only known to a few tens of percent.
Agg backend and matplotlib's bundled DejaVu fonts: nothing is shown or downloaded.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from top_app.experiments.series import (
    Result,
    group,
    thesis_figure_totals,
    thesis_table,
    thesis_totals,
    top_thesis_totals,
)
from top_app.experiments.tally import CATEGORIES, Total
from top_app.experiments.thesis_results import EXP5_REPEAT

COLOURS = {"TOP": "#1f77b4", "TOP, randomised": "#9ecae1", "thesis": "#d62728"}


def _panels(results: Sequence[Result]) -> list[tuple[str, dict[str, Mapping[str, Total]]]]:
    """(title, {bar set: totals}) per panel."""
    groups = group(results)
    panels = []
    top = top_thesis_totals(groups)
    bars: dict[str, Mapping[str, Total]] = {}
    if any(t.maximum for t in top.values()):
        bars["TOP"] = top
    randomised = top_thesis_totals(groups, "random")
    if any(t.maximum for t in randomised.values()):
        bars["TOP, randomised"] = randomised
    bars["thesis"] = thesis_figure_totals()
    panels.append(("exp. 1-5 (thesis Figure 5.5)", bars))
    for name in dict.fromkeys(g.experiment for g in groups):
        bars = {}
        for g in groups:
            if g.experiment == name:
                bars["TOP" if g.series == "fixed" else "TOP, randomised"] = g.totals
        table = EXP5_REPEAT if name == "exp5_tilted" else thesis_table(name)
        if table is not None:
            bars["thesis"] = thesis_totals(table)
        title = name + (f" ({table.table})" if table is not None else "")
        panels.append((title, bars))
    return panels


def draw_chart(path: Path, results: Sequence[Result]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = _panels(results)
    cols = min(4, len(panels))
    rows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.3 * rows), squeeze=False)
    for ax in axes.flat[len(panels) :]:
        ax.set_visible(False)
    for ax, (title, bars) in zip(axes.flat, panels, strict=False):
        cats = [c for c in CATEGORIES if any(c in b and b[c].maximum for b in bars.values())]
        width = 0.8 / max(1, len(bars))
        for k, (label, totals) in enumerate(bars.items()):
            xs, ys, lo, hi = [], [], [], []
            for i, c in enumerate(cats):
                t = totals.get(c)
                if t is None or not t.maximum:
                    continue
                xs.append(i - 0.4 + width * (k + 0.5))
                ys.append(100 * t.rate)
                ci = t.interval() if label != "thesis" else None
                lo.append(100 * (t.rate - ci[0]) if ci else 0.0)
                hi.append(100 * (ci[1] - t.rate) if ci else 0.0)
            ax.bar(xs, ys, width, label=label, color=COLOURS[label],
                   yerr=[lo, hi] if label != "thesis" else None, capsize=2)  # fmt: skip
        ax.set_xticks(range(len(cats)), [c.capitalize() for c in cats], fontsize=8)
        ax.set_ylim(0, 105)
        ax.set_ylabel("success rate (%)", fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    legend: dict[str, object] = {}
    for ax in axes.flat[: len(panels)]:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(label, handle)
    fig.legend(legend.values(), legend.keys(), loc="upper right", ncol=3, fontsize=8)
    fig.suptitle("Relative score per category: TOP (95 % Wilson intervals) and the thesis", x=0.02,
                 ha="left")  # fmt: skip
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / (3.3 * rows)))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
