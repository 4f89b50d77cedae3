"""The report's comparison of twin experiments: the same tries (seeds) run under two set-ups,
so a difference in success or robot time is the set-up's alone, try by try.

Twins are experiments whose layouts, not only settings, differ from their base's (the
two-stage release from 20 cm) or whose report is their own (the bin twins); a difference in
settings alone is a variant (the close look: ``Experiment.variants``). Five or twenty tries are
too few for rates to differ significantly, so the table also counts the tries whose outcome
changed, in each direction, and gives the per-try time difference, whose spread is far
smaller than the spread of times over layouts.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence

from top_app.experiments.catalog import EXPERIMENTS
from top_app.experiments.series import Result, Series
from top_app.experiments.tally import no_deduction
from top_app.experiments.variant_report import cup_mm


def twins(groups: Sequence[Series]) -> list[tuple[Series, Series]]:
    """(base, twin) series pairs that both have finished tries."""
    by = {(g.experiment, g.series): g for g in groups}
    out = []
    for g in groups:
        base = EXPERIMENTS[g.experiment].twin
        if base and (base, g.series) in by:
            out.append((by[base, g.series], g))
    return out


def _ok(r: Result, categories: Sequence[str]) -> bool:
    return no_deduction([r["score"]], categories).score == 1


def pair_row(base: Series, twin: Series) -> list[str]:
    """Success and robot time of the tries both series finished, matched by index."""
    mine = {r["index"]: r for r in twin.results}
    pairs = [(b, mine[b["index"]]) for b in base.results if b["index"] in mine]
    cats = base.categories
    ok_base = sum(_ok(b, cats) for b, _ in pairs)
    ok_twin = sum(_ok(t, cats) for _, t in pairs)
    lost = sum(_ok(b, cats) and not _ok(t, cats) for b, t in pairs)
    won = sum(_ok(t, cats) and not _ok(b, cats) for b, t in pairs)
    both = [(b, t) for b, t in pairs if _ok(b, cats) and _ok(t, cats)]
    times = [(b["sim_time_s"], t["sim_time_s"]) for b, t in both]
    if times:
        mean_b = statistics.fmean(b for b, _ in times)
        mean_t = statistics.fmean(t for _, t in times)
        diff = statistics.median(t - b for b, t in times)
        time = f"{mean_b:.1f} / {mean_t:.1f} s ({100 * (mean_t / mean_b - 1):+.1f} %)"
        change = f"{diff:+.2f} s"
    else:
        time, change = "-", "-"
    return [
        f"{base.experiment} / {twin.experiment}",
        base.series,
        str(len(pairs)),
        f"{ok_base} / {ok_twin}",
        f"{lost} / {won}",
        time,
        change,
        f"{cup_mm([b for b, _ in pairs])} / {cup_mm([t for _, t in pairs])}",
    ]


HEAD = (
    "Experiments (base / twin)",
    "Series",
    "Tries",
    "No deduction",
    "Lost / won by the twin",
    "Robot time, tries both finished whole (mean)",
    "Per-try change (median)",
    "Cup to centre, median mm",
)
