"""report.md: the experiments in the thesis's table format, beside the thesis's numbers.

One table per experiment and series, one row per try (1, 0, or "-" for a category not
reached), a totals row "score / maximum" with the maxima reduced by earlier failures, and for
experiments 1 to 5 the thesis's own totals (Tables 5.1 to 5.6) with TOP's 95 % intervals, so
a difference can be read against the noise of five tries.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from top_app.experiments.bin_report import bin_section
from top_app.experiments.catalog import EXPERIMENTS, ROOT, SETTINGS_FILE, settings
from top_app.experiments.layouts import THESIS_POSITIONS
from top_app.experiments.paired import HEAD, pair_row, twins
from top_app.experiments.series import (
    Result,
    Series,
    group,
    task_outcome,
    thesis_figure_totals,
    thesis_table,
    thesis_totals,
    top_thesis_totals,
)
from top_app.experiments.tally import CATEGORIES, Total, categories_for, no_deduction, tally
from top_app.experiments.thesis_results import EXP1_POSITIONS, EXP5_REPEAT, THESIS
from top_app.experiments.throughput import HEAD as THROUGHPUT_HEAD
from top_app.experiments.throughput import throughput_rows, throughput_text
from top_app.experiments.two_stage_report import two_stage_section
from top_app.experiments.variant_report import variant_section
from top_app.experiments.wild_report import wild_section
from top_app.output_files import write_text_atomic
from top_app.planning.planner import CHECKS_PER_S
from top_app.scoring import CONTACT_N

CHART = "categories.png"


def _cell(value: int | None) -> str:
    return "-" if value is None else str(value)


def _rate(t: Total | None, ci: bool = True) -> str:
    if t is None or not t.maximum:
        return "-" if t is None else "0/0"
    text = f"{t.fraction()} ({100 * t.rate:.0f} %)"
    interval = t.interval() if ci else None
    if interval:
        text += f" [{100 * interval[0]:.0f}, {100 * interval[1]:.0f}]"
    return text


def _row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(c.replace("|", "/") for c in cells) + " |"


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    return [_row(head), _row(["---"] * len(head)), *(_row(r) for r in rows), ""]


def try_table(s: Series) -> list[str]:
    """The thesis's per-attempt format: Attempt, categories, Failure; then the task's own
    outcome (a try can score every category and still fail its task afterwards, e.g. when the
    arm cannot fold back); then the totals row."""
    cats = s.categories
    head = ["Try", "Layout", "Seed", *(c.capitalize() for c in cats), "Failure", "Task"]
    rows = [
        [str(r["index"] + 1), r["label"], str(r["seed"]),
         *(_cell(r["score"].get(c)) for c in cats), r["failure"] or "", task_outcome(r)]
        for r in s.results
    ]  # fmt: skip
    totals = s.totals
    rows.append(["**total**", "", "", *(f"**{totals[c].fraction()}**" for c in cats), "",
                 f"**{s.succeeded.fraction()} succeeded**"])  # fmt: skip
    return _table(head, rows)


def positions_table(s: Series) -> list[str]:
    """Experiment 1 as Table 5.1 gives it: x/5 per pattern position, TOP beside the thesis."""
    cats = ("found", "planned", "picked", "stable")
    rows = []
    for i, (at, yaw) in enumerate(THESIS_POSITIONS):
        mine = [r for r in s.results if (r.get("notes") or {}).get("position") == i + 1]
        top = tally((r["score"] for r in mine), cats)
        thesis = tally([dict(zip(cats, row[:4], strict=True)) for row in EXP1_POSITIONS[i]], cats)
        fails = sorted({r["failure"] for r in mine if r["failure"]})
        rows.append([f"{i + 1} ({at[0]:+.2f}, {at[1]:+.2f}) {yaw:.0f} deg",
                     *(f"{top[c].fraction()} ({thesis[c].fraction()})" for c in cats),
                     "; ".join(fails)])  # fmt: skip
    head = ["Position", *(f"{c.capitalize()} TOP (thesis)" for c in cats), "Failure (TOP)"]
    return _table(head, rows)


def comparison_table(s: Series) -> list[str]:
    """Totals with 95 % Wilson intervals; the thesis's totals below for experiments 1 to 5."""
    cats = s.categories
    rows = [["TOP" if s.series == "fixed" else "TOP, randomised",
             *(_rate(s.totals[c]) for c in cats), _rate(s.full), _rate(s.succeeded)]]  # fmt: skip
    tables = [thesis_table(s.experiment)]
    if s.experiment == "exp5_tilted":
        tables.append(EXP5_REPEAT)
    for t in filter(None, tables):
        th = thesis_totals(t)
        full = no_deduction(t.per_try(), categories_for(False, t.collision_rated))
        rows.append([f"thesis, {t.table}", *(_rate(th.get(c), ci=False) for c in cats),
                     _rate(full, ci=False), "-"])  # fmt: skip
    head = ["", *(c.capitalize() for c in cats), "No deduction", "Task succeeded"]
    return _table(head, rows)


def summary_table(groups: Sequence[Series]) -> list[str]:
    """Per experiment and series: the thesis's categories, then the task's own outcome
    (succeeded, and the tries that scored without a deduction yet failed their task)."""
    head = ["Experiment", "Series", "Tries", *(c.capitalize() for c in CATEGORIES),
            "No deduction", "Task succeeded", "Failed tasks (of them clean)"]  # fmt: skip
    rows = []
    for g in groups:
        t = g.totals
        failed = len(g.results) - g.succeeded.score
        rows.append(
            [
                g.experiment,
                g.series,
                str(len(g.results)),
                *(_rate(t.get(c), ci=False) for c in CATEGORIES),
                _rate(g.full, ci=False),
                _rate(g.succeeded, ci=False),
                f"{failed} ({g.clean_but_failed})",
            ]
        )
    top, thesis = top_thesis_totals(groups), thesis_figure_totals()
    if any(t.maximum for t in top.values()):
        fixed = [g for g in groups if g.series == "fixed" and g.experiment in THESIS]
        n = sum(len(g.results) for g in fixed)
        ok = sum(g.succeeded.score for g in fixed)
        clean = sum(g.clean_but_failed for g in fixed)
        rows.append(["**exp. 1-5**", "fixed", str(n), *(_rate(top.get(c)) for c in CATEGORIES),
                     "", _rate(Total(ok, n)), f"{n - ok} ({clean})"])  # fmt: skip
    rows.append(["**thesis, Figure 5.5**", "exp. 1-4, 5 repeated", "45",
                 *(_rate(thesis.get(c), ci=False) for c in CATEGORIES), "", "-", "-"])  # fmt: skip
    return _table(head, rows)


def twins_section(groups: Sequence[Series]) -> list[str]:
    """Twin experiments side by side (the same tries under other settings), if any ran."""
    pairs = twins(groups)
    if not pairs:
        return []
    return [
        "## Twin experiments: the same tries under other settings",
        "",
        "Each twin repeats its base experiment's layouts and seeds with other robot settings "
        "(the experiments' notes say which), so a difference is the settings' alone. Robot "
        "time compares the tries that both finished without a deduction; the cup-to-centre "
        "offset is from ground truth, for the tries whose object reached the cup.",
        "",
        *_table(HEAD, [pair_row(base, twin) for base, twin in pairs]),
    ]


def throughput_section(groups: Sequence[Series]) -> list[str]:
    """Mean picks per hour per experiment, beside the thesis's and Dex-Net 4.0's."""
    if not groups:
        return []
    return ["## Picks per hour", "", throughput_text(), "",
            *_table(THROUGHPUT_HEAD, throughput_rows(groups))]  # fmt: skip


def timing_lines(results: Sequence[Result]) -> list[str]:
    if not results:
        return ["No try finished.", ""]

    def stat(key: str) -> str:
        values = [float(r.get(key, 0.0)) for r in results]
        return f"mean {statistics.fmean(values):.2f} s, median {statistics.median(values):.2f} s"

    return [
        f"- wall time per try (in its worker, without start-up): {stat('wall_time_s')}",
        f"- robot (simulated) time per try: {stat('sim_time_s')}",
        f"- of it thinking (charged from the work done): {stat('thinking_s')}",
        f"- planning time per try (wall): {stat('planning_wall_s')}",
        f"- detection time per try (wall): {stat('detection_wall_s')}",
        "",
    ]


def render(results: Sequence[Result], meta: dict[str, Any]) -> str:
    every = results  # the variants' tries too: they have a section of their own
    results = [r for r in results if not r.get("variant")]
    groups = group(results)
    o = meta.get("options", {})
    state = "complete" if meta.get("complete") else "INTERRUPTED: only the finished tries"
    lines = [
        "# TOP experiments: the thesis's chapter 5 in simulation",
        "",
        f"Started {meta.get('started', '?')}; base seed {o.get('seed')}, {o.get('trials')} "
        f"tries per fixed layout (per pattern position in experiment 1), {o.get('random')} "
        f"randomised tries per experiment, {o.get('workers')} worker(s). "
        f"{len(results)} of {meta.get('planned_tries', '?')} tries finished ({state}); "
        f"total wall time {meta.get('wall_s', 0.0):.0f} s.",
        "",
        *timing_lines(results),
        f"Robot settings in every try (from {SETTINGS_FILE.relative_to(ROOT)}): "
        + ", ".join(f"{k} {v}" for k, v in settings().items())
        + ". The thesis planned with RRT* in 10 s and 5 attempts. Every planning budget is "
        f"counted in collision checks (1 s = {CHECKS_PER_S:,}), so a slow or loaded machine "
        "plans the same paths, only more slowly: the same tries give the same results.",
        "",
        "Scoring as in the thesis (section 5.1): Found, Planned, Picked, Stable, Collision, 1 "
        "or 0 each; after a failure the later categories are not scored (-) and their maximum "
        "shrinks. TOP rates Collision in every experiment: any contact of the robot (any "
        f"link, or the object on its cup) harder than {CONTACT_N:.0f} N with anything but its "
        "target, the top the target is taken from or put on, and the person it is handed to, "
        "and any other object moved more than 1 cm (the thesis rated it only where obstacles "
        "were in the scene, so its Collision counts fewer tries); Placed only for lay-down and "
        "handover. Rates carry 95 % Wilson "
        "intervals in brackets. TOP's tries are scored from simulator ground truth "
        "(top_app/scoring/). The categories end at Stable (or Placed): the Task columns "
        "say whether the task itself succeeded, and count the tries that scored without a "
        "deduction yet failed afterwards (the arm could not fold back, the drive was "
        "blocked).",
        "",
        f"![Category success rates, TOP against the thesis]({CHART})",
        "",
        "## Summary",
        "",
        *summary_table(groups),
        *throughput_section(groups),
        *twins_section(groups),
        *wild_section(results),
        *bin_section(results, {n: e.twin for n, e in EXPERIMENTS.items()}),
        *two_stage_section(results, {n: e.twin for n, e in EXPERIMENTS.items()}),
        *variant_section(every, meta.get("variants")),
    ]
    for name, exp in EXPERIMENTS.items():
        mine = [g for g in groups if g.experiment == name]
        if not mine:
            continue
        lines += [f"## {name}: {exp.title}", ""]
        if exp.note:
            lines += [exp.note, ""]
        for g in mine:
            lines += [f"### {'fixed layouts' if g.series == 'fixed' else 'randomised tries'}", ""]
            lines += try_table(g)
            if name == "exp1_card" and g.series == "fixed":
                lines += positions_table(g)
            lines += comparison_table(g)
    return "\n".join(lines).rstrip() + "\n"


def write_report(path: Path, results: Sequence[Result], meta: dict[str, Any]) -> None:
    write_text_atomic(path, render(results, meta))
