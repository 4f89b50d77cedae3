"""report.md's section on the wild layouts: tasks done, collisions, every failure by its cause.

A wild try has one to three tasks, each its own success or failure; a task is done when its
object ended where the task wanted it, from ground truth: in the box (lay_down), in the
person's hand (handover), still on the cup (hold), and the robot's task succeeded. A failure
is put in the class of the first thing that went wrong, in the order a pick goes (find, plan,
pick, hold, place, the rest), with the robot's or the truth's words for it; collisions are
counted on their own, since a task can succeed and still touch something on the way.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

from top_app.experiments.feasibility import Rejection
from top_app.robot.types import AfterPick

Result = dict[str, Any]
CAUSES = {
    "found": "finding (not found, or located off)",
    "planned": "reach and planning (no plan)",
    "picked": "picking (no seal, stopped, displaced)",
    "stable": "holding (dropped on the way)",
    "placed": "placing (box not found, not released, not taken)",
    "after": "after the pick (fold, drive)",
    "error": "software error",
}
TARGET_RATE = 0.95


def task_done(task: dict[str, Any]) -> bool:
    """The object ended where the task wanted it (ground truth), and the robot ended the task
    as it should: a hold whose fold failed has the object on the cup, with the arm still out
    over the table, and is not done."""
    score = task.get("score") or {}
    key = "stable" if task.get("then") == AfterPick.HOLD else "placed"
    return score.get(key) == 1 and task.get("outcome") == "succeeded"


def cause_of(task: dict[str, Any], error: str | None = None) -> str:
    """The class (a key of ``CAUSES``) of a failed task's first failure."""
    if error:
        return "error"
    score = task.get("score") or {}
    for category in ("found", "planned", "picked", "stable", "placed"):
        if score.get(category) == 0:
            return category
    return "after"


#: the words for each rejection code (``feasibility.Rejection``)
REJECTIONS = {
    Rejection.NO_ROOM: "no room for a part",
    Rejection.INVALID: "an invalid mission (a generator bug)",
    Rejection.BOX_UNREACHABLE: "the box out of reach from the drop point",
    Rejection.UNSEEN: "an object no viewpoint sees",
    Rejection.UNREACHABLE: "an object out of reach",
}


def _rejections(tries: Sequence[Result]) -> Counter:
    out: Counter = Counter()
    for r in tries:
        for rejected in (r.get("notes") or {}).get("feasibility", {}).get("rejected", []):
            out[REJECTIONS[Rejection(rejected["code"])]] += 1
    return out


def wild_section(results: Sequence[Result]) -> list[str]:
    tries = [r for r in results if r["experiment"] == "wild"]
    if not tries:
        return []
    tasks = [(r, k, task) for r in tries for k, task in enumerate(r.get("tasks") or [])]
    done = sum(task_done(t) for _, _, t in tasks)
    touched = [(r, k) for r, k, t in tasks if (t.get("score") or {}).get("collision") == 0]
    failed: dict[str, list[str]] = {}
    for r, k, t in tasks:
        if not task_done(t):
            cause = cause_of(t, r.get("error"))
            failed.setdefault(cause, []).append(f"{r['key']} task {k + 1}: {t['failure']}")
    rate = done / len(tasks) if tasks else 0.0
    verdict = "meets" if rate >= TARGET_RATE else "MISSES"
    lines = [
        "## wild: the tasks, and every failure by its cause",
        "",
        f"{len(tries)} tries, {len(tasks)} tasks (every one feasible by the check); "
        f"{done}/{len(tasks)} done ({100 * rate:.0f} %; target {100 * TARGET_RATE:.0f} %: "
        f"{verdict}); {len(touched)} with a collision (something other than the target "
        "touched or moved).",
        "",
        "| cause | tasks | which, and why |",
        "|---|---:|---|",
    ]
    for cause, label in CAUSES.items():
        if cause in failed:
            which = "; ".join(failed[cause]).replace("|", "/")
            lines.append(f"| {label} | {len(failed[cause])} | {which} |")
    rejected = _rejections(tries)
    lines += [
        "",
        "Draws the feasibility check threw away before these tries (an object out of every "
        "configuration's reach, or seen from no viewpoint, is not the robot's failure): "
        + (", ".join(f"{n} x {why}" for why, n in rejected.most_common()) or "none")
        + ".",
        "",
    ]
    return lines
