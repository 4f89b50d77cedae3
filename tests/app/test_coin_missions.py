"""Coins end to end, chosen by the mission's ``surface``: a smooth one is picked with the hand
camera's close look and laid into the box; an embossed one cannot seal, and the task ends as
failed with ``no_seal`` after the retry bound instead of looping."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from top_app.cli import main
from top_app.missions.loader import load_yaml

DEMO = Path(__file__).resolve().parents[2] / "missions" / "demo.yaml"


def coin_mission(tmp_path: Path, surface: str) -> Path:
    data = load_yaml(DEMO)
    data["map"] = str(DEMO.parent / data["map"])
    data["name"] = f"coin-{surface}"
    data["world"]["objects"] = [
        {"type": "coin", "surface": surface, "on": "desk", "at": [-0.05, 0.05]}
    ]
    data["tasks"] = [{"pick": "coin", "then": "lay_down"}]
    path = tmp_path / f"coin_{surface}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def run(tmp_path: Path, surface: str) -> tuple[int, dict]:
    out = tmp_path / surface
    code = main(["run", str(coin_mission(tmp_path, surface)), "--out", str(out), "--no-record",
                 "--quiet"])  # fmt: skip
    return code, json.loads((out / "report.json").read_text())


def test_a_smooth_coin_is_picked_precisely_and_laid_into_the_box(tmp_path):
    code, report = run(tmp_path, "smooth")
    (task,) = report["tasks"]
    assert code == 0 and task["outcome"] == "succeeded", task
    assert task["score"]["placed"] == 1
    look = task["pick"]["close_look"]
    assert look is not None and look["seen"], look
    assert task["truth"]["cup_offset_m"] < 0.003  # ground truth: the cup near the centre


def test_an_embossed_coin_ends_in_no_seal_within_the_retry_bound(tmp_path):
    code, report = run(tmp_path, "embossed")
    (task,) = report["tasks"]
    assert code == 1 and task["outcome"] == "failed"
    assert task["failure"].startswith("no_seal"), task["failure"]
    assert task["score"]["picked"] == 0
    picks = [t for t in report["transitions"] if t["state"].endswith("PICK_OBJECT")]
    assert 1 < len(picks) <= 3  # the bound (find again twice), then it stops


def test_the_ending_says_whether_the_object_was_there_at_all():
    """After the bound: no_seal if a grasp was tried and lost, not_found if the hand camera
    found every place the head camera pointed to empty."""
    from types import SimpleNamespace

    from states.task import Miss
    from states.viewpoints import MoveToLastViewpoint

    missed = (Miss.NOT_THERE, Miss.NOT_THERE, Miss.NOT_THERE)
    ud = SimpleNamespace(target="coin", retries=2, misses=missed)
    assert MoveToLastViewpoint._why(ud).startswith("not_found: the hand camera saw no coin")
    ud.misses = (Miss.NOT_THERE, Miss.NO_SEAL, Miss.NOT_THERE)
    assert MoveToLastViewpoint._why(ud).startswith("no_seal")


def test_a_blocked_way_back_goes_to_another_viewpoint_to_find_again():
    """From behind the desk the drive to the viewpoint in front found no way round; the one
    beside the desk is reached instead, and the task finds again from there. Only when every
    viewpoint is blocked does the task fail, naming each."""
    from types import SimpleNamespace

    from states.context import TopContext
    from states.task import TaskRecord
    from states.viewpoints import MoveToLastViewpoint

    robot = SimpleNamespace(set_suction=lambda on: None)
    waypoints = {"front": "front", "beside": "beside"}
    the_map = SimpleNamespace(viewpoints=["front", "beside"], waypoints=waypoints)
    state = MoveToLastViewpoint(TopContext(SimpleNamespace(robot=robot), the_map))
    state.fold_arm = lambda: None
    blocked = {"front"}

    def drive(wp):
        state.why = "blocked" if wp in blocked else ""
        return "blocked" if wp in blocked else "succeeded"

    state.drive = drive

    def task() -> SimpleNamespace:
        start = {**TaskRecord.start("coin", "lay_down"), "last_viewpoint": "front"}
        return SimpleNamespace(**start, retries=start["find_again"])

    run = task()
    assert state.step(run) == "reached" and run.last_viewpoint == "beside"
    blocked.add("beside")
    run = task()
    assert state.step(run) == "failed"
    assert run.failure == (
        "could not return to viewpoint front, nor reach another: front (blocked), beside (blocked)"
    )


def test_objects_the_close_look_verifies_are_accepted_at_a_lower_score():
    from types import SimpleNamespace

    from states.context import TopContext
    from top_app.settings import Settings

    ctx = TopContext(SimpleNamespace(settings=Settings(detection_threshold=0.5)), None)
    assert ctx.threshold_for("coin") == 0.3 and ctx.threshold_for("card") == 0.5
    ctx.tools.settings = Settings(close_look_below_m=0.0)  # no close look: no lower bar
    assert ctx.threshold_for("coin") == 0.5
