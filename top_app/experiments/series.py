"""Finished tries grouped the way the report shows them: per experiment, per series.

The report and the chart both need these groups and their totals; computing them in one
place keeps the tables and the bars from disagreeing.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from top_app.experiments.bin_report import is_bin
from top_app.experiments.catalog import EXPERIMENTS, SERIES
from top_app.experiments.tally import Total, categories_for, merge, no_deduction, tally
from top_app.experiments.thesis_results import THESIS, ThesisTable, figure_5_5_tables
from top_app.experiments.two_stage_report import is_two_stage

Result = dict[str, Any]


@dataclass(frozen=True)
class Series:
    experiment: str
    series: str  # fixed | random
    results: tuple[Result, ...]
    categories: tuple[str, ...]

    @property
    def totals(self) -> dict[str, Total]:
        return tally((r["score"] for r in self.results), self.categories)

    @property
    def full(self) -> Total:
        return no_deduction((r["score"] for r in self.results), self.categories)

    @property
    def succeeded(self) -> Total:
        """Tries whose task itself succeeded (the categories end at Stable or Placed; a robot
        that then could not fold its arm or drive away failed its task all the same)."""
        return Total(sum(task_succeeded(r) for r in self.results), len(self.results))

    @property
    def clean_but_failed(self) -> int:
        """Tries with no deduction in any rated category whose task failed afterwards."""
        cats = self.categories
        return sum(
            all(r["score"].get(c) == 1 for c in cats) and not task_succeeded(r)
            for r in self.results
        )


def task_succeeded(result: Result) -> bool:
    return result.get("outcome") == "succeeded"


def task_outcome(result: Result) -> str:
    """The task's own outcome: ``succeeded``, or the reason it failed."""
    if task_succeeded(result):
        return "succeeded"
    return f"failed: {result.get('robot_failure') or result.get('error') or '?'}"


def rated(experiment: str) -> tuple[str, ...]:
    return EXPERIMENTS[experiment].categories


def group(results: Iterable[Result]) -> list[Series]:
    """The series that have finished tries, in catalog order (fixed before random)."""
    by: dict[tuple[str, str], list[Result]] = {}
    for r in sorted(results, key=lambda r: r["id"]):
        if is_bin(r) or is_two_stage(r):  # scored apart, in their own sections
            continue
        by.setdefault((r["experiment"], r["series"]), []).append(r)
    return [
        Series(name, s, tuple(by[name, s]), rated(name))
        for name in EXPERIMENTS
        for s in SERIES
        if (name, s) in by
    ]


def thesis_totals(table: ThesisTable) -> dict[str, Total]:
    cats = categories_for(False, table.collision_rated)
    return tally(table.per_try(), cats)


def thesis_figure_totals() -> dict[str, Total]:
    """The thesis's Figure 5.5: all categories over experiments 1 to 4 and the repeat of 5."""
    return merge(thesis_totals(t) for t in figure_5_5_tables().values())


def top_thesis_totals(groups: Sequence[Series], series: str = "fixed") -> dict[str, Total]:
    """TOP's counterpart of Figure 5.5: the thesis experiments' tries of one series."""
    return merge(
        g.totals for g in groups if g.series == series and EXPERIMENTS[g.experiment].thesis
    )


def thesis_table(experiment: str) -> ThesisTable | None:
    return THESIS.get(experiment)
