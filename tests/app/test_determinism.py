"""The same mission and seed give the same report (less its wall-clock fields) however fast
the machine is: every budget that decides an outcome counts work, not seconds.

The software is slowed down deterministically: every collision check and every detection is
wrapped to sleep first, so the planners see a machine several times slower than this one
(under the wall-clock budgets of before, a 1 s planning budget ran out after a third of its
checks). The reports must not change by a byte, for the demo and for a desk with obstacles.
"""

from __future__ import annotations

import importlib
import json
import time
from pathlib import Path

import pytest

from top_app.cli import main
from top_app.mission_run.compare import first_difference, is_wall_clock, without_wall_clock
from top_app.perception.detector.infer import Detector
from top_app.planning.collision import CollisionWorld

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "missions" / "demo.yaml"
OBSTACLES = ROOT / "missions" / "thesis_exp2_obstacles_aside.yaml"
CHECK_SLEEP_S = 1e-3  # a check takes about 0.13 ms here: with this, about eight times longer
DETECT_SLEEP_S = 0.3  # a detection takes about 0.03-0.07 s


@pytest.fixture
def slow_machine(monkeypatch):
    """Every collision check and every detection sleeps first; counts how often. A test may
    set ``calls["check_sleep_s"]`` before the run."""
    calls = {"checks": 0, "detections": 0, "check_sleep_s": CHECK_SLEEP_S}
    in_collision, detect = CollisionWorld.in_collision, Detector.detect

    def slow_check(self, *args, **kwargs):
        calls["checks"] += 1
        time.sleep(calls["check_sleep_s"])
        return in_collision(self, *args, **kwargs)

    def slow_detect(self, *args, **kwargs):
        calls["detections"] += 1
        time.sleep(DETECT_SLEEP_S)
        return detect(self, *args, **kwargs)

    monkeypatch.setattr(CollisionWorld, "in_collision", slow_check)
    monkeypatch.setattr(Detector, "detect", slow_detect)
    return calls


def _slowed_report(mission: Path, out: Path) -> dict:
    main(["run", str(mission), "--report", str(out / "report.json"), "--no-record", "--quiet"])
    return json.loads((out / "report.json").read_text())


def test_the_demo_reports_the_same_on_a_slow_machine(demo_run, slow_machine, tmp_path):
    _, out = demo_run
    idle = json.loads((out / "report.json").read_text())  # recorded, as make demo runs it
    slowed = _slowed_report(DEMO, tmp_path)
    assert slow_machine["checks"] > 1000 and slow_machine["detections"] >= 1
    assert idle["outcome"] == "succeeded"
    assert first_difference(idle, slowed) is None
    assert idle["wall_time_s"] != slowed["wall_time_s"]  # it was slowed, the rest is the same


def test_a_desk_with_obstacles_reports_the_same_on_a_slow_machine(
    mission_report, slow_machine, tmp_path
):
    _, idle = mission_report(OBSTACLES)
    slow_machine["check_sleep_s"] = CHECK_SLEEP_S / 4  # its plans spend more checks: 2-3x slower
    slowed = _slowed_report(OBSTACLES, tmp_path)
    assert slow_machine["checks"] > 1000
    assert first_difference(idle, slowed) is None


def test_wall_clock_fields_are_named_so_and_left_out():
    report = {
        "wall_time_s": 3.0,
        "sim_time_s": 25.0,
        "tasks": [{"planning_wall_s": 0.4, "detection_wall_s": 0.1, "estimate": {"x": 0.8}}],
    }
    assert is_wall_clock("wall_time_s") and is_wall_clock("planning_wall_s")
    assert not is_wall_clock("sim_time_s") and not is_wall_clock("walls")
    assert without_wall_clock(report) == {"sim_time_s": 25.0, "tasks": [{"estimate": {"x": 0.8}}]}
    other = json.loads(json.dumps(report))
    other["tasks"][0]["planning_wall_s"] = 9.0
    assert first_difference(report, other) is None
    other["tasks"][0]["estimate"]["x"] = 0.80001
    assert first_difference(report, other) == "tasks[0].estimate.x: 0.8 != 0.80001"
    other["transitions"] = []
    assert first_difference(report, other) == "tasks[0].estimate.x: 0.8 != 0.80001"
    assert first_difference({"a": [1, 2]}, {"a": [1]}) == "a: 2 entries != 1"
    assert first_difference({"a": 1}, {}) == "a: only in the first report"


def test_repeat_says_whether_the_runs_agree_and_names_the_first_difference(
    tmp_path, monkeypatch, capsys
):
    """``top run --repeat``, with the mission runs scripted: identical reports pass, a
    difference in the third run is named with both files."""
    run_command = importlib.import_module("top_app.commands.run")
    reports = iter(
        [
            {"outcome": "succeeded", "wall_time_s": 1.0, "tasks": [{"estimate": {"x": 0.5}}]},
            {"outcome": "succeeded", "wall_time_s": 2.0, "tasks": [{"estimate": {"x": 0.5}}]},
            {"outcome": "succeeded", "wall_time_s": 3.0, "tasks": [{"estimate": {"x": 0.6}}]},
        ]
    )
    written = []

    def scripted(mission, args, report, record):
        written.append(report.name)
        return next(reports)

    monkeypatch.setattr(run_command, "_run_once", scripted)
    argv = ["run", str(DEMO), "--out", str(tmp_path), "--no-record", "--quiet"]
    assert main([*argv, "--repeat", "2"]) == 0
    assert written == ["report.json", "report-2.json"]
    reports = iter(
        [
            {"outcome": "succeeded", "tasks": [{"estimate": {"x": 0.5}}]},
            {"outcome": "succeeded", "tasks": [{"estimate": {"x": 0.5}}]},
            {"outcome": "succeeded", "tasks": [{"estimate": {"x": 0.6}}]},
        ]
    )
    capsys.readouterr()
    assert main([*argv, "--repeat", "3"]) == 1
    said = capsys.readouterr().out
    assert "not reproducible: run 3" in said and "report-3.json" in said
    assert "tasks[0].estimate.x: 0.5 != 0.6" in said
    assert main([*argv, "--repeat", "0"]) == 2
