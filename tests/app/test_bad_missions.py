"""Every kind of bad mission gets its own clear message (file, key, value) and exit code 2,
from ``top run`` and from ``top validate``, before anything starts."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from top_app.cli import main
from top_app.missions.loader import load_yaml

DEMO = Path(__file__).resolve().parents[2] / "missions" / "demo.yaml"


def demo_data() -> dict:
    data = load_yaml(DEMO)  # the project's YAML 1.2 reading: `on: desk` is a key, not True
    data["map"] = str(DEMO.parent / data["map"])  # the copy lives elsewhere
    return data


CASES = [
    ("unknown key", lambda m: m.update(colour="red"), "colour", "unknown key"),
    (
        "unknown object type",
        lambda m: m["world"]["objects"].append({"type": "stapler", "on": "desk", "at": [0, 0]}),
        "world.objects[1].type",
        "stapler",
    ),
    (
        "a back side a box does not have",
        lambda m: m["world"]["objects"].append(
            {"type": "box", "side": "back", "on": "desk", "at": [0, 0]}
        ),
        "world.objects[1].side",
        "card",
    ),
    (
        "a coin surface there is not",
        lambda m: m["world"]["objects"].append(
            {"type": "coin", "surface": "shiny", "on": "desk", "at": [0, 0]}
        ),
        "world.objects[1]",
        "shiny",
    ),
    (
        "object on a missing table",
        lambda m: m["world"]["objects"][0].update(on="bench"),
        "world.objects[0].on",
        "bench",
    ),
    (
        "unreachable waypoint name",
        lambda m: m.update(
            map={"waypoints": {"a": {"x": 0, "y": 0}}, "start": "a", "viewpoints": ["nowhere"]}
        ),
        "viewpoints",
        "nowhere",
    ),
    (
        "wrong type",
        lambda m: m["world"]["tables"][0].update(x="far"),
        "world.tables[0].x",
        "far",
    ),
    ("NaN", lambda m: m["world"]["tables"][0].update(y=float("nan")), "world.tables[0].y", "nan"),
    ("task names no object", lambda m: m["tasks"].append({"pick": "coin"}), "tasks[1]", "coin"),
    (
        "a pick after a task that holds",
        lambda m: m.update(tasks=[{"pick": "card", "then": "hold"}, {"pick": "card"}]),
        "tasks[1].pick",
        "ends holding its card",
    ),
]


@pytest.mark.parametrize(("what", "change", "key", "value"), CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("command", ["run", "validate"])
def test_a_bad_mission_is_named_and_exits_2(tmp_path, capsys, command, what, change, key, value):
    data = demo_data()
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    args = [command, str(path)] + (["--out", str(tmp_path / "out")] if command == "run" else [])
    assert main(args) == 2
    err = capsys.readouterr().err
    assert str(path) in err and key in err and value.lower() in err.lower(), err
    assert not (tmp_path / "out").exists()  # nothing started


def test_malformed_yaml_and_a_missing_file_exit_2(tmp_path, capsys):
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: x\nworld: {tables: [\n")
    assert main(["run", str(broken)]) == 2
    assert str(broken) in capsys.readouterr().err
    assert main(["run", str(tmp_path / "missing.yaml")]) == 2
    assert "missing.yaml" in capsys.readouterr().err
    assert main(["validate", str(tmp_path / "missing.yaml")]) == 2


def test_every_shipped_mission_and_map_validates(capsys):
    root = DEMO.parents[1]
    files = sorted(str(p) for p in (root / "missions").glob("*.yaml"))
    assert main(["validate", *files, str(root / "maps" / "lab.yaml")]) == 0
    out = capsys.readouterr().out
    assert out.count("a valid mission") == len(files) and "a valid map" in out


def test_validate_warns_when_the_box_marker_faces_away_from_the_drop_point(tmp_path, capsys):
    """Valid (exit 0: the robot finds the box by its shape or walks round it), but said."""
    data = demo_data()
    path = tmp_path / "turned.yaml"
    for yaw, warned in ((90, False), (-90, True), (30, True)):
        data["world"]["storage_box"]["yaw_deg"] = yaw
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        assert main(["validate", str(path)]) == 0
        out = capsys.readouterr().out
        assert ("warning: world.storage_box: its marker 7 faces" in out) == warned, (yaw, out)
        assert "a valid mission" in out


def test_a_planner_the_mission_names_must_be_one_there_is(tmp_path, capsys):
    data = demo_data()
    data["settings"]["planner"] = "dijkstra"
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "settings.planner" in err and "dijkstra" in err


def test_gui_without_a_display_is_bad_input(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["run", str(DEMO), "--gui", "--out", str(tmp_path / "out")]) == 2
    assert "display" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_mission_without_settings_gives_the_robot_its_default_settings():
    """The defaults are defined once (top_app.settings): the schema and the menu take them."""
    from top_app.menu.settings import MenuSettings
    from top_app.missions.schema import SettingsSpec
    from top_app.settings import DEFAULTS, Settings

    assert SettingsSpec().settings(seed=0) == Settings() == DEFAULTS
    menu = MenuSettings()
    assert (menu.planner, menu.detection_threshold) == (
        DEFAULTS.planner,
        DEFAULTS.detection_threshold,
    )
    chosen = SettingsSpec(close_look_below_m=0.12, detection_threshold=0.4).settings(seed=5)
    assert (chosen.close_look_below_m, chosen.detection_threshold, chosen.seed) == (0.12, 0.4, 5)
