"""The mission report (``--report``): a contract for outside checks, see issue 6.

Written when the run ends, however it ends: a crash or Ctrl-C still leaves a report saying
what happened up to then.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from top_app.engine.events import MachineEvent
from top_app.mission_run.timing import Split
from top_app.output_files import write_json


def transition_row(event: MachineEvent, t0: float, split: Split | None = None) -> dict[str, Any]:
    """One transition; with ``split``, the robot time the state that ended took, as motion
    and thinking."""
    row: dict[str, Any] = {
        "sim_time_s": event.time - t0,
        "state": event.state_path,
        "outcome": event.outcome,
        "to": event.target,
    }
    if split is not None:
        row |= {"motion_s": split.motion_s, "thinking_s": split.thinking_s}
    return row


def task_entry(plan, outcome: str, run, score, t0: float = 0.0) -> dict[str, Any]:
    """One task's report entry: ``plan`` a TaskPlan, ``run`` the robot's TaskRecord (or None
    if the task never started), ``score`` its TaskScore (or None); contact times count from
    ``t0`` on the robot's clock, as the transitions' do."""
    est = None
    if run is not None and run.find is not None and run.find.estimate is not None:
        x, y, z = (float(v) for v in run.find.estimate.position)
        est = {"x": x, "y": y, "z": z}
    failure = None if outcome == "succeeded" else (run.failure if run else plan.problem)
    entry = {
        "task": plan.spec,
        "outcome": "succeeded" if outcome == "succeeded" else "failed",
        "score": score.as_dict()
        if score is not None
        else dict.fromkeys(("found", "planned", "picked", "stable", "collision", "placed")),
        "failure": failure or (None if outcome == "succeeded" else outcome),
        "estimate": est,
        "sim_time_s": 0.0,
        "planning_wall_s": run.planning_wall_s if run else 0.0,
        "detection_wall_s": run.detection_wall_s if run else 0.0,
        "pick": run.pick.summary() if run is not None and run.pick is not None else None,
        "place": run.place if run is not None else None,
    }
    if score is not None:
        entry["truth"] = {
            "target": score.target,
            "estimate_error_m": score.estimate_error_m,
            "cup_offset_m": score.cup_offset_m,
            "touched": [t.as_dict(t0) for t in score.touched],
            "contacts": [t.as_dict(t0) for t in score.contacts],
            "moved": score.moved,
            "final_location": score.final_location,
        }
    return entry


def _machine_task_entry(kind: str, plan, outcome: str, run, score) -> dict[str, Any]:
    """The entry of a task a machine of its own ran (BIN, TWO_STAGE): ``run`` the robot's
    record (or None), ``score`` its score (or None)."""
    failure = None if outcome == "succeeded" else (run.failure if run else plan.problem)
    return {
        "task": plan.spec,
        "kind": kind,
        "outcome": "succeeded" if outcome == "succeeded" else "failed",
        "score": score.as_dict() if score is not None else None,
        "failure": failure or (None if outcome == "succeeded" else outcome),
        "sim_time_s": 0.0,
        "planning_wall_s": run.planning_wall_s if run else 0.0,
        "detection_wall_s": 0.0,
        "robot": run.summary() if run is not None else None,
    }


def bin_task_entry(plan, outcome: str, run, score, t0: float = 0.0) -> dict[str, Any]:
    """A bin task's report entry: ``run`` the robot's BinRecord (or None), ``score`` its
    BinScore (or None), with where each object ended up."""
    entry = _machine_task_entry("bin", plan, outcome, run, score)
    if score is not None:
        entry["truth"] = {
            "placements": score.placements,
            "touched": [t.as_dict(t0) for t in score.touched],
        }
    return entry


def two_stage_task_entry(plan, outcome: str, run, score, t0: float = 0.0) -> dict[str, Any]:
    """A two-stage task's report entry: ``run`` the robot's TwoStageRecord (or None),
    ``score`` its TwoStageScore (or None), with what it touched."""
    entry = _machine_task_entry("two_stage", plan, outcome, run, score)
    if score is not None:
        entry["truth"] = {"touched": [t.as_dict(t0) for t in score.touched]}
    return entry


def write_report(path: Path, report: dict[str, Any]) -> None:
    write_json(path, report, digits=4)
