"""Every shipped thesis experiment mission succeeds, scored so in every thesis category."""

from __future__ import annotations

from pathlib import Path

import pytest

MISSIONS = sorted((Path(__file__).resolve().parents[2] / "missions").glob("thesis_*.yaml"))


def test_there_is_one_mission_per_thesis_experiment():
    assert len(MISSIONS) == 5


#: what each thesis experiment's shipped layout must give: the thesis's categories, every one
#: scored 1 (the thesis's Table 5.1 has 5/5 in each for these layouts; TOP reproduces it); a
#: hold task places nothing, so ``placed`` is not scored
EXPECTED_SCORE = {
    "found": 1,
    "planned": 1,
    "picked": 1,
    "stable": 1,
    "collision": 1,
    "placed": None,
}


@pytest.mark.parametrize("mission", MISSIONS, ids=[m.stem for m in MISSIONS])
def test_the_thesis_mission_succeeds_in_every_category(mission_report, mission):
    code, report = mission_report(mission)
    assert "error" not in report
    (task,) = report["tasks"]
    assert (code, report["outcome"], task["outcome"]) == (0, "succeeded", "succeeded"), task
    assert task["failure"] is None
    assert task["score"] == EXPECTED_SCORE
