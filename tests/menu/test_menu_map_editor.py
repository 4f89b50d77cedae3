"""MAP_SETTINGS without a simulator: the editor reads a pose from a stand-in and saves a map
that loads again with ``load_map``; the session hands every change to the robot's map."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import pytest

from states.context import RobotMap
from top_app.menu.io import ScriptedIO
from top_app.menu.map_draft import MapDraft, MapEditError, robot_map_of
from top_app.menu.map_editor import MapEditor
from top_app.menu.session import MenuSession
from top_app.missions.loader import load_map
from top_app.robot.types import Pose2D

ROOT = Path(__file__).resolve().parents[2]
POSE = Pose2D(0.5, -0.25, math.radians(30.0))


def editor(answers: list[str], draft: MapDraft | None = None):
    io = ScriptedIO(answers)
    changes: list[MapDraft] = []
    ed = MapEditor(io, draft or MapDraft(), lambda: POSE, changes.append)
    return ed, io, changes


def test_a_new_map_with_the_current_pose_saves_and_loads_again(tmp_path):
    path = tmp_path / "maps" / "mine.yaml"
    ed, io, changes = editor(
        [
            "e",  # a new empty map
            "s", str(path),  # refused: nothing in it yet
            "a", "desk view", "",  # refused: a space in the name
            "a", "desk_view", "1.0 0 0.3",  # the robot's pose, with a gaze point
            "o", "desk_view",
            "d", "desk_view",
            "h", "nowhere",  # refused: not a waypoint
            "s", str(path),
            "b",
        ]
    )  # fmt: skip
    final = ed.loop()
    out = io.text
    assert "not done: the map has no waypoints yet" in out
    assert "not done: waypoint name 'desk view'" in out
    assert "not done: unknown waypoint(s) nowhere" in out
    assert f"saved {path}" in out

    spec = load_map(path)
    wp = spec.waypoints["desk_view"]
    assert (wp.x, wp.y, wp.yaw_deg, wp.gaze) == (0.5, -0.25, 30.0, (1.0, 0.0, 0.3))
    assert spec.start == "desk_view"  # the first waypoint is the start
    assert spec.viewpoints == ["desk_view"]
    assert spec.drop_point == "desk_view" and spec.handover_point is None
    # what the robot was given after the last change is what the file says
    assert changes and changes[-1] is final
    assert final.robot_map() == robot_map_of(spec)
    assert final.robot_map().waypoints["desk_view"].pose.yaw == pytest.approx(POSE.yaw)


def test_a_loaded_map_extended_and_saved_keeps_its_waypoints(tmp_path):
    out_path = tmp_path / "lab2.yaml"
    ed, io, _ = editor(
        ["l", str(ROOT / "maps" / "lab.yaml"), "a", "extra", "", "o", "extra view_desk",
         "s", str(out_path), "w", ""]
    )  # fmt: skip
    ed.loop()
    original, saved = load_map(ROOT / "maps" / "lab.yaml"), load_map(out_path)
    assert set(saved.waypoints) == {*original.waypoints, "extra"}
    assert saved.viewpoints == ["extra", "view_desk"]
    assert saved.waypoints["extra"].gaze is None
    assert "extra: x=0.500 y=-0.250 yaw=30.0 deg  (viewpoint)" in io.text


def test_load_errors_and_overwrite_are_asked_not_crashed(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("waypoints: {a: {x: 0, y: 0}}\nstart: b\nviewpoints: [a]\n", encoding="utf-8")
    existing = tmp_path / "keep.yaml"
    existing.write_text("keep me\n", encoding="utf-8")
    ed, io, _ = editor(
        ["l", str(tmp_path / "missing.yaml"), "l", str(bad), "z",
         "a", "p1", "1 2", "a", "p1", "", "o", "p1", "s", str(existing), "n"]
    )  # fmt: skip
    ed.loop()  # ends at the end of the answers, as at the end of input
    out = io.text
    assert "not loaded:" in out and "file not found" in out
    assert "unknown waypoint 'b'" in out
    assert "unknown map command 'z'" in out
    assert "gaze point: give three numbers x y z" in out
    assert "not saved" in out and existing.read_text(encoding="utf-8") == "keep me\n"


def test_the_session_gives_every_map_change_to_the_robot(tmp_path):
    spec = load_map(ROOT / "maps" / "lab.yaml")
    ctx = SimpleNamespace(map=robot_map_of(spec), on_note=None)
    app = SimpleNamespace(mission=SimpleNamespace(map_path=None, spec=SimpleNamespace(map=spec)),
                          ctx=ctx)  # fmt: skip
    session = MenuSession(app, ScriptedIO([]))
    io = ScriptedIO(["a", "here", "", "o", "here", ""])
    MapEditor(io, session.draft, lambda: POSE, session.use_map).loop()
    assert isinstance(ctx.map, RobotMap)
    assert ctx.map.viewpoints == ("here",)
    assert ctx.map.waypoints["here"].pose.x == 0.5
    assert ctx.map.drop_point == "drop"  # the rest of the mission's map is kept


def test_a_draft_refuses_what_the_map_format_does_not_allow():
    draft = MapDraft()
    with pytest.raises(MapEditError, match="no waypoints"):
        draft.to_spec()
    draft.add_waypoint("a", POSE)
    with pytest.raises(MapEditError, match="no viewpoints"):
        draft.to_spec()
    with pytest.raises(MapEditError, match="finite"):
        draft.add_waypoint("b", Pose2D(math.nan, 0.0, 0.0))
    with pytest.raises(MapEditError, match="at least one"):
        draft.set_viewpoints([])
