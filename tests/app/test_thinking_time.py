"""Thinking on the robot's clock, in the mission report: motion, thinking and their sum per
state, per task and for the run, the same for the same seed, at the rates the report states."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from top_app.perception.latency import LATENCY_S
from top_app.planning.work import CHECKS_PER_S

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "missions" / "demo.yaml"
SPLIT = ("motion_s", "thinking_s", "total_s")


def _demo_report(demo_run) -> dict:
    _, out = demo_run
    return json.loads((out / "report.json").read_text())


def test_thinking_time_appears_per_state_per_task_and_for_the_run(demo_run):
    report = _demo_report(demo_run)
    run, (task,) = report["time"], report["tasks"]
    for split in (run, task["time"], *task["time"]["by_state"].values()):
        assert set(split) >= set(SPLIT)
        assert split["motion_s"] + split["thinking_s"] == pytest.approx(split["total_s"], abs=1e-3)
    assert run["total_s"] == pytest.approx(report["sim_time_s"], abs=1e-3)
    assert task["time"]["total_s"] == pytest.approx(task["sim_time_s"], abs=1e-3)
    states = task["time"]["by_state"]
    # finding the card is all thinking: the detector, the table, the card's pose
    assert states["FIND_OBJECT"]["thinking_s"] >= LATENCY_S["detection"]
    assert states["FIND_OBJECT"]["thinking_s"] == pytest.approx(states["FIND_OBJECT"]["total_s"])
    assert states["PICK_OBJECT"]["thinking_s"] > 0 and states["PICK_OBJECT"]["motion_s"] > 0
    by_kind = task["time"]["thinking_by_kind"]
    assert {"detection", "localisation", "planning", "ik", "marker"} <= set(by_kind)
    assert sum(by_kind.values()) == pytest.approx(task["time"]["thinking_s"], abs=1e-3)
    assert sum(s["thinking_s"] for s in states.values()) == pytest.approx(
        task["time"]["thinking_s"], abs=1e-3
    )
    rates = run["rates"]
    assert rates["collision_checks_per_s"] == CHECKS_PER_S
    assert rates["perception_s_per_call"]["detection"] == LATENCY_S["detection"]
    found = next(t for t in report["transitions"] if t["state"].endswith("/FIND_OBJECT"))
    assert found["thinking_s"] == pytest.approx(states["FIND_OBJECT"]["thinking_s"])


def test_thinking_time_is_the_same_for_the_same_seed(demo_run, mission_report):
    first = _demo_report(demo_run)
    _, second = mission_report(DEMO)  # a second run of the same mission and seed
    assert first["seed"] == second["seed"]
    assert first["time"]["thinking_s"] > 0
    assert second["time"] == first["time"]
    assert [t["thinking_s"] for t in second["transitions"]] == [
        t["thinking_s"] for t in first["transitions"]
    ]
