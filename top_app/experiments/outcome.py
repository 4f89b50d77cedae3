"""One try's result: the mission report cut down to what the experiment tables need.

The Failure column of the thesis's tables names what went wrong in a try, including what the
robot never noticed (a touched spam can, the wrong object found). The robot's own failure
reason covers what it noticed; ground truth (``truth`` in the report) covers the rest.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from top_app.experiments.catalog import Try
from top_app.experiments.tally import categories_for


def _names(d: dict[str, Any] | None) -> str:
    return ", ".join(sorted(d or {}))


def touches_text(touches: Sequence[dict[str, Any]]) -> str:
    """Rated contacts as a reader wants them: the hardest first, each with its pair, peak
    force, state and robot time."""
    parts = []
    for t in sorted(touches, key=lambda t: -t["peak_n"]):
        part = f"{t['robot']} (held)" if t.get("held") else t["robot"]
        parts.append(
            f"{t['other']} by {part} at {t['peak_n']:.0f} N "
            f"({t.get('state') or '?'}, {t['time_s']:.1f} s)"
        )
    return "; ".join(parts)


def failure_reason(task: dict[str, Any], categories: Sequence[str]) -> str | None:
    """Why a try failed: for the first rated category that scored 0, the robot's reason or,
    where the robot saw nothing wrong, what the truth says; None for a try without a 0."""
    score, truth = task.get("score") or {}, task.get("truth") or {}
    robot = task.get("failure")
    for c in categories:
        if score.get(c) != 0:
            continue
        if c == "found":
            err = truth.get("estimate_error_m")
            if err is not None:
                # over 3 cm off: something else was found (or the target, badly located)
                where = f"located {100 * err:.1f} cm off the target"
                return f"{where}; {robot}" if robot else where
            return robot or "not found"
        if c == "collision":
            parts = []
            if truth.get("touched"):
                parts.append(f"touched {touches_text(truth['touched'])}")
            if truth.get("moved"):
                parts.append(f"moved {_names(truth['moved'])}")
            return "; ".join(parts) or "collision"
        if c == "stable":
            return robot or f"dropped (ended {truth.get('final_location') or 'off the cup'})"
        if c == "placed":
            return robot or f"not placed (ended {truth.get('final_location') or '?'})"
        return robot or f"not {c}"
    if task.get("outcome") != "succeeded":
        return robot or "failed"
    return None


def task_results(report: dict[str, Any] | None, collision_rated: bool) -> list[dict[str, Any]]:
    """Every task of a try's mission, each scored on its own categories (Placed only where
    it lays down or hands over) with its failure named."""
    out = []
    for task in (report or {}).get("tasks") or []:
        then = (task.get("task") or {}).get("then", "hold")
        cats = categories_for(then != "hold", collision_rated)
        out.append(
            {
                "then": then,
                "outcome": task.get("outcome", "failed"),
                "score": task.get("score"),
                "failure": failure_reason(task, cats),
                "robot_failure": task.get("failure"),
                "truth": task.get("truth"),
            }
        )
    return out


def result_of(
    t: Try, report: dict[str, Any] | None, categories: Sequence[str], wall_s: float, error=None
) -> dict[str, Any]:
    """The results.json entry of one try: the first task's scores (the thesis's tries have
    one task), and every task in ``tasks``."""
    task = (report or {}).get("tasks", [{}])[0] if report and report.get("tasks") else {}
    error = error or (report or {}).get("error")
    if isinstance(error, BaseException):  # a crashed try: its message, as JSON holds it
        error = f"{type(error).__name__}: {error}"
    score = task.get("score") or dict.fromkeys(("found", "planned", "picked", "stable",
                                                "collision", "placed"))  # fmt: skip
    reason = f"error: {error}" if error else failure_reason(task, categories)
    return {
        "id": t.id,
        "key": t.key,
        "experiment": t.experiment,
        "series": t.series,
        "variant": t.variant,
        "index": t.index,
        "label": t.label,
        "seed": t.seed,
        "score": score,
        "failure": reason,
        "robot_failure": task.get("failure"),
        "outcome": task.get("outcome", "failed"),
        "truth": task.get("truth"),
        "estimate": task.get("estimate"),
        "close_look": (task.get("pick") or {}).get("close_look"),
        "sim_time_s": float((report or {}).get("sim_time_s", 0.0)),
        **robot_time(report),
        "wall_time_s": wall_s,
        "planning_wall_s": float(task.get("planning_wall_s", 0.0)),
        "detection_wall_s": float(task.get("detection_wall_s", 0.0)),
        "error": error,
        "tasks": task_results(report, "collision" in categories),
        "notes": t.notes,
        "mission": t.mission,
    }


def robot_time(report: dict[str, Any] | None) -> dict[str, Any]:
    """The try's robot time as thinking and motion, the picks it made (every task's), and the
    time its pick states took: what picks per hour are counted from."""
    time = (report or {}).get("time") or {}
    tasks = (report or {}).get("tasks") or []
    picks = sum(1 for t in tasks if (t.get("score") or {}).get("picked") == 1)
    pick = [((t.get("time") or {}).get("by_state") or {}).get("PICK_OBJECT") for t in tasks]
    pick = [p for p in pick if p]
    return {
        "thinking_s": float(time.get("thinking_s", 0.0)),
        "motion_s": float(time.get("motion_s", 0.0)),
        "picks": picks,
        "pick_state_s": sum(float(p["total_s"]) for p in pick),
        "pick_state_thinking_s": sum(float(p["thinking_s"]) for p in pick),
    }
