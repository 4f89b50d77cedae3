"""Every shipped thesis experiment mission runs to its end and reports honestly."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from top_app.cli import main

MISSIONS = sorted((Path(__file__).resolve().parents[2] / "missions").glob("thesis_*.yaml"))


def test_there_is_one_mission_per_thesis_experiment():
    assert len(MISSIONS) == 5


@pytest.mark.parametrize("mission", MISSIONS, ids=[m.stem for m in MISSIONS])
def test_the_thesis_mission_runs(tmp_path, mission):
    code = main(["run", str(mission), "--out", str(tmp_path), "--no-record", "--quiet"])
    report = json.loads((tmp_path / "report.json").read_text())
    assert "error" not in report
    assert code == (0 if report["outcome"] == "succeeded" else 1)
    (task,) = report["tasks"]
    if task["outcome"] != "succeeded":
        assert task["failure"], task  # a failure always says why
    assert task["score"]["found"] in (0, 1)
