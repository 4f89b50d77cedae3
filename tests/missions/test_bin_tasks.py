"""Bin tasks in a mission: the shipped one validates and becomes the BIN machine's start (the
grid's cells in the map frame); every bad bin task is refused with exit 2 naming its key."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml

from tests.missions.refused import assert_refused
from top_app.cli import main
from top_app.mission_run.setup import task_plans
from top_app.missions.loader import load_mission, load_yaml

MISSION = Path(__file__).resolve().parents[2] / "missions" / "bin_pick.yaml"


def test_the_shipped_bin_mission_gives_the_bin_machine_its_cells():
    (plan,) = task_plans(load_mission(MISSION))
    start = plan.for_machine()
    assert start["kind"] == "bin" and start["bin"] == "bin_a" and start["wanted"] is None
    cells = start["cells"]
    assert len(cells) == 6
    assert cells[0] == pytest.approx((0.56, -0.4))
    assert cells[1] == pytest.approx((0.71, -0.4))  # columns along the grid's yaw
    assert cells[2] == pytest.approx((0.56, -0.25))  # rows to their left
    assert start["grid_yaw"] == 0.0 and start["orientation"] == "required"
    assert sorted(plan.candidates) == [f"bin_a_box_{k}" for k in range(1, 5)]


def _task(m: dict) -> dict:
    return m["tasks"][0]


CASES = [
    ("unknown bin", lambda m: _task(m).update(pick_from="bin_z"), "tasks[0].pick_from", "bin_z"),
    (
        "unknown stand",
        lambda m: _task(m).update(stand_at="nowhere"),
        "tasks[0].stand_at",
        "nowhere",
    ),
    (
        "unknown table",
        lambda m: _task(m)["place_at"].update(table="shelf"),
        "tasks[0].place_at.table",
        "shelf",
    ),
    (
        "a cell off the table",
        lambda m: _task(m)["place_at"]["grid"].update(origin=[2.0, 0.0]),
        "tasks[0].place_at.grid",
        "not on 'bench'",
    ),
    ("more than the grid holds", lambda m: _task(m).update(count=7), "tasks[0].count", "7"),
    ("no place", lambda m: _task(m).pop("place_at"), "tasks[0]", "place_at"),
    ("then on a bin task", lambda m: _task(m).update(then="hold"), "tasks[0]", "then"),
    ("a bad count", lambda m: _task(m).update(count="some"), "tasks[0].count", "some"),
    (
        "a bad orientation",
        lambda m: _task(m)["place_at"].update(orientation="sideways"),
        "tasks[0].place_at.orientation",
        "sideways",
    ),
    ("an unknown tool", lambda m: m.update(tool="gripper"), "tool", "gripper"),
    (
        "a count on a pick task",
        lambda m: m["tasks"].append({"pick": "box", "count": 2}),
        "tasks[1]",
        "count",
    ),
]


@pytest.mark.parametrize(("what", "change", "key", "value"), CASES, ids=[c[0] for c in CASES])
def test_a_bad_bin_task_is_named_and_exits_2(tmp_path, capsys, what, change, key, value):
    assert_refused(tmp_path, capsys, MISSION, change, key, value)


def test_a_mission_may_name_every_tool_the_robot_has_and_no_other():
    from typing import get_args

    from top_app.missions.schema import MissionSpec
    from top_app.robot.tools import TOOL_NAMES

    assert get_args(MissionSpec.model_fields["tool"].annotation) == TOOL_NAMES


def test_a_turned_grid_turns_its_cells(tmp_path):
    data = copy.deepcopy(load_yaml(MISSION))
    _task(data)["place_at"]["grid"].update(origin=[0.6, -0.3], yaw_deg=90, rows=1, columns=3)
    path = tmp_path / "turned.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    (plan,) = task_plans(load_mission(path))
    cells = plan.for_machine()["cells"]
    assert cells[1] == pytest.approx((0.6, -0.15))  # the columns run along +y now
    assert plan.for_machine()["grid_yaw"] == pytest.approx(math.pi / 2)


def test_a_bin_turned_away_from_its_stand_is_warned_of(tmp_path, capsys):
    data = copy.deepcopy(load_yaml(MISSION))
    data["world"]["bins"][0]["yaw_deg"] = 180
    path = tmp_path / "turned.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr()
    text = out.out + out.err
    assert "world.bins[0]" in text and "faces 180 degrees away from 'at_bin'" in text, text
    assert main(["validate", str(MISSION)]) == 0
    assert "faces" not in capsys.readouterr().out
