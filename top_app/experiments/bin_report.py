"""The bin experiments in report.md, beside seed 001's Table 3.

Seed 001 scores per object: detection accuracy, the pose within 5 and within 15 degrees,
and pick-and-place success. TOP's bin tries are scored from ground truth by
``top_app/scoring/bins.py``: success is an object lying on the table within 3 cm of its cell;
the pose is its long side against the grid's columns, over the objects placed; detection,
whether the detector named the region an object was picked from with its own class. Picks per hour
count placed objects per hour of robot time, thinking included. Twins (the same piles and
seeds under other settings) are compared pile by pile.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from top_app.experiments.tally import Total
from top_app.scoring.bins import PLACED_WITHIN_M

Result = dict[str, Any]
#: seed 001's Table 3, pick-and-place success (the experiment the bin tries stand for)
SEED_TABLE_3 = {
    "bin_a": "A (three sauce packets, orientation free): detection 97.1 / 85.7 / 100 %, "
    "pick-and-place 97.1 / 84.3 / 100 %",
    "bin_b": "B (pushpins, orientation free, a small-nozzle tool): detection 100 %, "
    "pick-and-place 90.5 %",
    "bin_c": "C (three cracker boxes, orientation required): detection 96.6 / 100 / 100 %, "
    "pose 96.6 / 96.3 / 93.3 %, pick-and-place 93.3 / 96.3 / 93.3 %; the issue's target 95 %",
    "bin_d": "D (metal workpieces, orientation required): detection 100 %, pose within 5 "
    "degrees 87.5 %, pick-and-place 89.5 %; the issue's target 95 %",
}
SEED_TABLE_3_ALL = (
    "Seed 001's Table 3 (per experiment below). Its detection accuracy is here the share of "
    "placed objects whose region the detector named with the object's own class; its pose "
    "columns the placed objects' long sides within 5 and 15 degrees of the grid's columns; "
    "its success an object on the table within 3 cm of its cell."
)


def is_bin(result: Result) -> bool:
    return (result.get("score") or {}).get("left_in_bin") is not None or result.get(
        "experiment", ""
    ).startswith("bin_")


def _sum(results: Sequence[Result], key: str) -> int:
    return sum(int((r.get("score") or {}).get(key) or 0) for r in results)


def _objects(r: Result) -> int:
    return int((r.get("score") or {}).get("objects") or 0)


def percent(t: Total) -> str:
    if not t.maximum:
        return "-"
    lo, hi = t.interval() or (t.rate, t.rate)
    return f"{t.fraction()} ({100 * t.rate:.1f} %) [{100 * lo:.0f}, {100 * hi:.0f}]"


def experiment_row(name: str, results: Sequence[Result]) -> list[str]:
    objects = sum(_objects(r) for r in results)
    placed = _sum(results, "placed")
    hours = sum(float(r.get("sim_time_s", 0.0)) for r in results) / 3600.0
    collisions = sum(1 for r in results if (r.get("score") or {}).get("collision") == 0)
    return [
        name,
        str(len(results)),
        str(objects),
        percent(Total(_sum(results, "picked"), objects)),
        percent(Total(_sum(results, "classified"), placed)),
        percent(Total(placed, objects)),
        percent(Total(_sum(results, "within_5_deg"), placed)),
        percent(Total(_sum(results, "within_15_deg"), placed)),
        percent(Total(_sum(results, "face_up"), placed)),
        str(collisions),
        f"{placed / hours:.0f}" if hours > 0 else "-",
    ]


HEAD = [
    "experiment", "tries", "objects", "picked", "class right (detection)", "placed (success)",
    "within 5 deg",
    "within 15 deg", "face up", "tries with a collision", "placed per robot hour",
]  # fmt: skip


def _types(r: Result) -> dict[str, int]:
    """The try's objects per type, from its mission's fills."""
    out: dict[str, int] = {}
    for b in (r.get("mission") or {}).get("world", {}).get("bins", []):
        for f in b.get("fill", []):
            out[f["type"]] = out.get(f["type"], 0) + int(f.get("count", 1))
    return out


def type_lines(name: str, results: Sequence[Result]) -> list[str]:
    """Per object type (seed 001 counts each sauce and each box apart): placed, and named
    right by the detector, where the experiment's piles mix several types."""
    objects: dict[str, int] = {}
    placed: dict[str, int] = {}
    right: dict[str, int] = {}
    for r in results:
        for t, n in _types(r).items():
            objects[t] = objects.get(t, 0) + n
        for task in r.get("tasks") or []:
            for p in (task.get("truth") or {}).get("placements", []):
                t = p.get("type")
                on_cell = p.get("where") == "on_table" and p.get("error_m", 1.0) <= PLACED_WITHIN_M
                if t is None or not on_cell:
                    continue
                placed[t] = placed.get(t, 0) + 1
                right[t] = right.get(t, 0) + int(p.get("class") == t)
    if len(objects) < 2:
        return []
    parts = [f"{t} placed {percent(Total(placed.get(t, 0), n))}, class right "
             f"{percent(Total(right.get(t, 0), placed.get(t, 0)))}"
             for t, n in sorted(objects.items())]  # fmt: skip
    return [f"- {name} per type: " + "; ".join(parts) + "."]


def paired_lines(results: Sequence[Result], base: str, twin: str) -> list[str]:
    """Pile by pile: objects placed by ``twin`` against ``base`` on the same piles."""
    both = pairs(results, base, twin)
    if not both:
        return []
    more = sum(1 for b, t in both if _sum([t], "placed") > _sum([b], "placed"))
    fewer = sum(1 for b, t in both if _sum([t], "placed") < _sum([b], "placed"))
    return [
        f"- {twin} against {base} on the same {len(both)} piles: more objects placed on "
        f"{more}, fewer on {fewer}, as many on {len(both) - more - fewer}."
    ]


def bin_section(results: Sequence[Result], twins: dict[str, str]) -> list[str]:
    """The bin experiments' table and their twins' comparisons; nothing without bin tries."""
    mine = [r for r in results if is_bin(r)]
    if not mine:
        return []
    names, rows = per_experiment(mine, experiment_row)
    lines = ["## Bin picking (seeds 001 and 003)", "", SEED_TABLE_3_ALL, "", *table(HEAD, rows)]
    for n in names:
        lines += type_lines(n, [r for r in mine if r["experiment"] == n])
        if n in SEED_TABLE_3:
            lines.append(f"- Seed 001, {SEED_TABLE_3[n]}.")
    for n in names:
        if twins.get(n):
            lines += paired_lines(mine, twins[n], n)
    failures = [(r["key"], r.get("failure")) for r in mine if r.get("failure")]
    if failures:
        lines += ["", "Tries that did not place every object, by cause:", ""]
        lines += [f"- {key}: {why}" for key, why in failures]
    return [*lines, ""]


def row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(c.replace("|", "/") for c in cells) + " |"


def table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A markdown table's lines, a blank line after it."""
    return [row(head), row(["---"] * len(head)), *(row(r) for r in rows), ""]


def per_experiment(results: Sequence[Result], row_of) -> tuple[list[str], list[list[str]]]:
    """The experiments of ``results`` in their order, and each one's row (``row_of``)."""
    names = list(dict.fromkeys(r["experiment"] for r in results))
    return names, [row_of(n, [r for r in results if r["experiment"] == n]) for n in names]


def pairs(results: Sequence[Result], base: str, twin: str) -> list[tuple[Result, Result]]:
    """The tries of ``base`` and of its ``twin`` on the same piles (the same index), paired."""
    mine = {r["index"]: r for r in results if r["experiment"] == base}
    theirs = {r["index"]: r for r in results if r["experiment"] == twin}
    return [(mine[i], theirs[i]) for i in sorted(set(mine) & set(theirs))]
