"""The default mission end to end, the way ``make demo`` runs it: the report's contract, the
thesis's scores and the recording read back (a run cut short by a signal: test_signals)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import rerun as rr

from top_app import telemetry

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "missions" / "demo.yaml"
REPORT_KEYS = {"mission", "seed", "outcome", "wall_time_s", "sim_time_s", "tasks", "transitions"}
TASK_KEYS = {
    "task",
    "outcome",
    "score",
    "failure",
    "estimate",
    "sim_time_s",
    "planning_wall_s",
    "detection_wall_s",
}


def entity_paths(path: Path) -> set[str]:
    schema = rr.chunk.RrdReader(path).store().schema()
    return {c.entity_path.lstrip("/") for c in schema.component_columns()}


def test_the_demo_mission_lays_the_card_into_the_box(demo_run):
    code, out = demo_run
    report = json.loads((out / "report.json").read_text())
    assert code == 0, report
    assert set(report) >= REPORT_KEYS and report["outcome"] == "succeeded"
    assert report["mission"] == "card-to-box" and report["seed"] == 0
    (task,) = report["tasks"]
    assert set(task) >= TASK_KEYS
    assert task["task"] == {"pick": "card", "then": "lay_down"}
    assert task["score"] == dict.fromkeys(
        ("found", "planned", "picked", "stable", "collision", "placed"), 1
    )
    assert task["failure"] is None
    assert set(task["estimate"]) == {"x", "y", "z"}
    assert task["truth"]["final_location"] == "in_box"
    states = [t["state"].rsplit("/", 1)[-1] for t in report["transitions"]]
    for state in ("FIND_OBJECT", "PICK_OBJECT", "CHECK_PICK", "MOVE_TO_DROP_POINT", "LAY_DOWN"):
        assert state in states
    assert all(t["sim_time_s"] >= 0 for t in report["transitions"])
    # issue 6's robot-time target, now with the thinking on the clock (issue 17)
    time = report["time"]
    assert report["sim_time_s"] <= 45.0, time
    assert report["sim_time_s"] == pytest.approx(time["motion_s"] + time["thinking_s"], abs=1e-3)
    assert time["thinking_s"] > 0.0
    assert (out / "machine.mmd").read_text().startswith("stateDiagram")


def test_the_recording_holds_what_the_robot_saw_planned_and_did(demo_run):
    _, out = demo_run
    rrd = out / "recording.rrd"
    assert rrd.stat().st_size < 20e6
    paths = entity_paths(rrd)
    wanted = [
        telemetry.ROBOT,
        telemetry.HEAD_CAMERA,
        telemetry.HEAD_IMAGE,
        telemetry.HEAD_DEPTH,
        telemetry.HEAD_DETECTIONS,
        telemetry.ESTIMATE,
        telemetry.TABLE,
        telemetry.VOXELS,
        telemetry.PLAN,
        telemetry.CUP_TRACE,
        telemetry.SUCTION_VACUUM,
        telemetry.SUCTION_PRESSURE_OK,
        telemetry.MACHINE_STRUCTURE,
        telemetry.MACHINE_ACTIVE,
        telemetry.LOG,
    ]
    missing = [e for e in wanted if not any(p == e or p.startswith(e + "/") for p in paths)]
    assert missing == [], sorted(paths)
