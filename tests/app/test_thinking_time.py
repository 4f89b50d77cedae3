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


def test_the_bench_lower_bound_includes_the_least_thinking_a_run_needs():
    from types import SimpleNamespace

    import numpy as np

    from top_app.bench.mission import LEAST_PERCEPTION, _Observer, lower_bound, markdown
    from top_app.robot.description import CONTROLLED, NEUTRAL

    start = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
    pre, above = start.copy(), start.copy()
    pre[0] += 0.4  # the pre-grasp 40 cm ahead; the box 1 m to the side
    above[1] += 1.0
    obs = _Observer()
    obs.start, obs.velocity = start, np.full(len(CONTROLLED), 0.2)
    obs.pick, obs.lay_down = SimpleNamespace(path=[start, pre]), SimpleNamespace(path=[pre, above])
    motion, thinking = lower_bound(obs, 0.1)
    least = sum(LATENCY_S[k] for k in LEAST_PERCEPTION)
    assert motion > 0 and thinking > least  # the checks of the straight lines come on top
    far = above.copy()
    far[1] += 1.0
    obs.lay_down = SimpleNamespace(path=[pre, far])
    assert lower_bound(obs, 0.1)[1] > thinking  # a longer line takes more checks to clear
    m = {"mission": "demo", "outcome": "succeeded", "meets_targets": True, "wall_s": 10.0,
         "robot_s": 43.5, "robot_thinking_s": 3.4, "lower_bound_s": 20.0,
         "lower_bound_thinking_s": 0.1, "robot_over_lower_bound": 2.2,
         "targets": {"wall_s": 8.0, "robot_over_lower_bound": 1.5}}  # fmt: skip
    text = "\n".join(markdown(m))
    assert "thinking included" in text and "| of it thinking (s) | 3.4 |" in text
