"""Every shipped thesis experiment mission runs to its end and reports honestly."""

from __future__ import annotations

from pathlib import Path

import pytest

MISSIONS = sorted((Path(__file__).resolve().parents[2] / "missions").glob("thesis_*.yaml"))


def test_there_is_one_mission_per_thesis_experiment():
    assert len(MISSIONS) == 5


@pytest.mark.parametrize("mission", MISSIONS, ids=[m.stem for m in MISSIONS])
def test_the_thesis_mission_runs(mission_report, mission):
    code, report = mission_report(mission)
    assert "error" not in report
    assert code == (0 if report["outcome"] == "succeeded" else 1)
    (task,) = report["tasks"]
    if task["outcome"] != "succeeded":
        assert task["failure"], task  # a failure always says why
    assert task["score"]["found"] in (0, 1)
