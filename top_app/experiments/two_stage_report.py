"""The two-stage experiments in report.md, beside seed 000's rates.

Seed 000 scores two rates: the number estimation (the parts of each region on the table,
counted right) and the picking task (exactly the number asked in the returnable box). TOP's
two-stage tries are scored from ground truth by ``top_app/scoring/two_stage.py``: a scan's
total and each scanned region's count against the parts truly there, and the box's content at
the end. Parts per hour count the parts in the box per hour of robot time, thinking included.
How crowded the parts land (the release height's question) is the true parts per region and
the share of the released parts lying alone in theirs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from top_app.experiments.bin_report import pairs, per_experiment, table
from top_app.experiments.bin_report import percent as _pct
from top_app.experiments.tally import Total

Result = dict[str, Any]
PREFIX = "two_stage"
SEED_000 = (
    "Seed 000 (its section V): number estimation 25/25 for the simple nut (object 1), 13/20 "
    "for the nut with several projected shapes (object 2, not built here), 25/25 for the "
    "black bolt (object 5, not shiny); picking task, exactly four into the box, 8/10 (object "
    "1) and 6/10 (object 2). Seed 002 (M5 bolts): 2 to 5 bolts a blind grab; of the bolts "
    "on the table 70 % grasped and 60 % placed in its fixture (the issue's target: 95 % placed)."
)


def is_two_stage(result: Result) -> bool:
    return str(result.get("experiment", "")).startswith(PREFIX)


def _score(r: Result) -> dict[str, Any]:
    return r.get("score") or {}


def _pairs(results: Sequence[Result], key: str) -> list[tuple[int, int]]:
    return [(int(e), int(t)) for r in results for e, t in _score(r).get(key) or []]


def experiment_row(name: str, results: Sequence[Result]) -> list[str]:
    exact = sum(int(_score(r).get("exact") or 0) for r in results)
    scans, regions = _pairs(results, "counts"), _pairs(results, "regions")
    in_box = sum(int(_score(r).get("in_box") or 0) for r in results)
    hours = sum(float(r.get("sim_time_s", 0.0)) for r in results) / 3600.0
    truly = [t for _, t in regions]
    parts = sum(truly)
    alone = sum(1 for t in truly if t == 1)
    collisions = sum(1 for r in results if _score(r).get("collision") == 0)
    return [
        name,
        str(len(results)),
        _pct(Total(exact, len(results))),
        _pct(Total(sum(int(e == t) for e, t in scans), len(scans))),
        _pct(Total(sum(int(e == t) for e, t in regions), len(regions))),
        f"{parts / len(truly):.2f}" if truly else "-",
        _pct(Total(alone, parts)),
        str(sum(int(_score(r).get("unseen") or 0) for r in results)),
        f"{in_box / hours:.0f}" if hours > 0 else "-",
        str(collisions),
    ]


HEAD = [
    "experiment", "tries", "exactly the number in the box (picking task)",
    "scans counted right", "regions counted right (number estimation)",
    "parts per region", "parts lying alone", "parts in no region", "parts per robot hour",
    "tries with a collision",
]  # fmt: skip


FIXTURE_HEAD = [
    "experiment", "tries", "holes filled (truth)", "fixtures full", "single-bolt picks",
    "grasped (by weight; seed 002: 70 %)", "placed of the picks (seed 002: 60 %)",
    "bolts per robot hour",
]  # fmt: skip


def fixture_row(name: str, results: Sequence[Result]) -> list[str]:
    """Seed 002's rates over a fixture experiment's tries: of the single-bolt picks, those
    that came up with one and those that ended in a hole (ground truth)."""
    s = [_score(r) for r in results]
    filled, wanted = (
        sum(int(x.get("in_box") or 0) for x in s),
        sum(int(x.get("wanted") or 0) for x in s),
    )
    picks, grasped = (
        sum(int(x.get("picks") or 0) for x in s),
        sum(int(x.get("grasped") or 0) for x in s),
    )
    hours = sum(float(r.get("sim_time_s", 0.0)) for r in results) / 3600.0
    return [
        name, str(len(results)), _pct(Total(filled, wanted)),
        str(sum(int(x.get("exact") or 0) for x in s)), str(picks),
        _pct(Total(grasped, picks)), _pct(Total(filled, picks)),
        f"{filled / hours:.0f}" if hours > 0 else "-",
    ]  # fmt: skip


def paired_lines(results: Sequence[Result], base: str, twin: str) -> list[str]:
    """Pile by pile: the twin's picking success and regions counted right against the base's."""
    both = pairs(results, base, twin)
    if not both:
        return []
    made = [(bool(_score(b).get("exact")), bool(_score(t).get("exact"))) for b, t in both]
    won = sum(1 for base_made, twin_made in made if twin_made and not base_made)
    lost = sum(1 for base_made, twin_made in made if base_made and not twin_made)
    return [
        f"- {twin} against {base} on the same {len(both)} piles: the exact number in the box "
        f"on {won} piles where {base} missed it, missed on {lost} where {base} made it."
    ]


def two_stage_section(results: Sequence[Result], twins: dict[str, str]) -> list[str]:
    """The two-stage experiments' table, seed 000's figures and the twins' comparison."""
    mine = [r for r in results if is_two_stage(r)]
    if not mine:
        return []
    fixtures = [r for r in mine if _score(r).get("fixture")]
    boxes = [r for r in mine if not _score(r).get("fixture")]
    title = "## Two-stage picking of piled shiny parts (seeds 000 and 002)"
    lines = [title, "", SEED_000, ""]
    names: list[str] = []
    if boxes:
        names, rows = per_experiment(boxes, experiment_row)
        lines += table(HEAD, rows)
    if fixtures:
        _, rows = per_experiment(fixtures, fixture_row)
        lines += ["", "Seed 002's fixture (its 16 holes to fill):", "", *table(FIXTURE_HEAD, rows)]
    for n in names:
        if twins.get(n):
            lines += paired_lines(mine, twins[n], n)
    failures = [(r["key"], r.get("failure"), _score(r)) for r in mine if not _score(r).get("exact")]
    if failures:
        lines += ["", "Tries that did not end with exactly the number asked in the box:", ""]
        lines += [f"- {key}: {s.get('in_box', '?')} in the box; {why or 'the task succeeded'}"
                  for key, why, s in failures]  # fmt: skip
    return [*lines, ""]
