"""Two-stage tasks in a mission (seeds 000 and 002): the shipped one validates and becomes the
TWO_STAGE machine's start, with what the robot knows of its part (its mass, its lying height,
the learnt single-part area); every bad one is refused with exit 2 naming its key."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.missions.refused import assert_refused
from top_app.cli import main
from top_app.mission_run.setup import task_plans
from top_app.missions.loader import load_mission
from top_app.robot.part_models import part_model

MISSION = Path(__file__).resolve().parents[2] / "missions" / "two_stage_nuts.yaml"


def test_the_shipped_two_stage_mission_starts_the_two_stage_machine():
    (plan,) = task_plans(load_mission(MISSION))
    start = plan.for_machine()
    assert start["kind"] == "two_stage" and start["bin"] == "bin_a"
    assert start["into"] == "returnable" and start["wanted"] == 4
    assert start["part"] == "nut" and start["part_kg"] == pytest.approx(0.034)
    nut = part_model("nut")
    assert start["single_area_m2"] == nut.single_area_m2
    # the learnt area is about a nut's outline (24 mm across flats: 5.0 cm^2), not its ring
    assert 4.5e-4 < nut.single_area_m2 < 6.5e-4
    assert len(plan.candidates) == 60


def _two(m: dict) -> dict:
    return m["tasks"][0]["two_stage"]


CASES = [
    ("the cup, not the magnet", lambda m: m.update(tool="suction"), "tool", "magnet"),
    ("no returnable box", lambda m: _two(m).update(into="crate"), "two_stage.into", "crate"),
    ("the box is the bin", lambda m: _two(m).update(into="bin_a"), "two_stage.into", "another"),
    (
        "a release off the table",
        lambda m: _two(m).update(release_at=[2.0, 0.0]),
        "two_stage.release_at",
        "not on 'bench'",
    ),
    ("an unknown table", lambda m: _two(m).update(table="shelf"), "two_stage.table", "shelf"),
    (
        "an unknown stand",
        lambda m: _two(m).update(stand_at="nowhere"),
        "two_stage.stand_at",
        "nowhere",
    ),
    ("too strong a grab", lambda m: _two(m).update(grab_force_n=80), "grab_force_n", "80"),
    (
        "a NaN height",
        lambda m: _two(m).update(release_height_m=float("nan")),
        "release_height_m",
        "nan",
    ),
    ("more than the bin holds", lambda m: m["tasks"][0].update(count=61), "tasks[0].count", "61"),
    ("count all", lambda m: m["tasks"][0].update(count="all"), "tasks[0]", "count"),
    (
        "a part that is not steel",
        lambda m: m["world"]["bins"][0].update(fill=[{"type": "box", "count": 3}]),
        "tasks[0].pick_from",
        "not steel",
    ),
    (
        "a place_at as well",
        lambda m: m["tasks"][0].update(
            place_at={"table": "bench", "stand_at": "at_bench", "grid": {"origin": [0.6, 0.0]}}
        ),
        "tasks[0]",
        "place_at",
    ),
    ("an unknown key", lambda m: _two(m).update(speed=3), "two_stage.speed", "speed"),
]


@pytest.mark.parametrize(("what", "change", "key", "value"), CASES, ids=[c[0] for c in CASES])
def test_a_bad_two_stage_task_is_named_and_exits_2(tmp_path, capsys, what, change, key, value):
    assert_refused(tmp_path, capsys, MISSION, change, key, value)


def test_the_two_stage_machine_is_wired_and_drawn(capsys):
    from top_app.commands.common import MACHINES

    machine = MACHINES["two_stage"]()
    machine.validate()
    assert main(["graph", "--machine", "two_stage"]) == 0
    out = capsys.readouterr().out
    for state in ("GRAB_FROM_BIN", "RELEASE_ON_TABLE", "SCAN_TABLE", "PICK_ALONG_PATH",
                  "DROP_INTO_BOX", "PUT_BACK"):  # fmt: skip
        assert state in out
