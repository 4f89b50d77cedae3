"""The user's own detector, grasp chooser and planner, named ``module:Class``: loaded and
checked against their protocols (a bad one is exit 2 naming the setting and what is missing),
their answers checked, and used: a planner plug-in's paths are checked against the scene and
its budget counted; the demo mission run with a plug-in detector and grasp chooser uses them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from actions.grasps import chosen
from tests.planning.planning_scenes import DOWN, NEUTRAL_Q, TARGET, desk_world
from tests.plugins import toy_plugins
from top_app.cli import main
from top_app.experiments.variants import parse_variant
from top_app.missions.errors import MissionError
from top_app.missions.loader import load_mission, load_yaml
from top_app.perception.localize import ObjectEstimate
from top_app.planning import planner as planning
from top_app.planning.budget import OVERRUN_CHECKS, OVERRUN_FACTOR
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.work import CHECKS_PER_S
from top_app.plugins import loading
from top_app.plugins.checked import CheckedDetector
from top_app.plugins.loading import PluginError

TOY = "tests.plugins.toy_plugins"
DEMO = Path(__file__).resolve().parents[2] / "missions" / "demo.yaml"


def demo_mission(tmp_path: Path, name: str, **settings: str) -> Path:
    """A copy of the demo mission with these settings over its own."""
    data = load_yaml(DEMO)  # YAML 1.2, as the project reads it: `on: desk` is a key
    data["map"] = str(DEMO.parent / data["map"])
    data["settings"] = {**data["settings"], **settings}
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.mark.parametrize(
    ("ref", "message"),
    [
        ("toy_plugins.CardsOnlyDetector", "not a plug-in path: write module:Class"),
        ("no_such_module_here:Detector", "no module 'no_such_module_here'"),
        (f"{TOY}:Missing", f"module '{TOY}' has no 'Missing'"),
        (f"{TOY}:NOT_A_CLASS", "is a int, not a class"),
        (f"{TOY}:NoDetect", r"NoDetect has no method detect\(rgb, threshold\)"),
        (f"{TOY}:DetectWithoutThreshold", r"cannot be called as detect\(rgb, threshold\)"),
        (f"{TOY}:NeedsArguments", "constructor takes no arguments"),
    ],
)
def test_a_plugin_that_does_not_fit_says_what_is_missing(ref, message):
    with pytest.raises(PluginError, match=message):
        loading.build("detector", ref)


def test_a_mission_naming_a_bad_plugin_is_exit_2_naming_file_setting_and_value(tmp_path, capsys):
    for key, ref, what in (
        ("detector", f"{TOY}:NoDetect", "has no method detect"),
        ("grasp_chooser", f"{TOY}:CardsOnlyDetector", "has no method candidates"),
        ("planner", "RRTstr", "unknown planner 'RRTstr'"),
        ("planner", f"{TOY}:Missing", "has no 'Missing'"),
    ):
        path = demo_mission(tmp_path, f"{key}.yaml", **{key: ref})
        with pytest.raises(MissionError, match=f"settings.{key}: .*{what}"):
            load_mission(path)
        assert main(["validate", str(path)]) == 2
        err = capsys.readouterr().err
        assert path.name in err and f"settings.{key}" in err and ref in err, err


def test_a_variant_naming_a_bad_plugin_is_refused_the_same_way(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(f"settings: {{planner: '{TOY}:NoDetect'}}\n")
    with pytest.raises(MissionError, match=r"mine\.yaml: settings\.planner: .*has no method plan"):
        parse_variant(f"mine={path}")


def test_a_plugin_detectors_answers_are_checked():
    rgb = np.zeros((48, 64, 3), np.uint8)
    loading.new_run()
    with pytest.raises(PluginError, match="detection 0: needs label, score, box"):
        CheckedDetector(f"{TOY}:BadDetections").detect(rgb, 0.5)


def _estimate() -> ObjectEstimate:
    return ObjectEstimate("card", np.array([0.75, 0.0, 0.72]), np.array([0.0, 0.0, 1.0]),
                          0.3, (0.086, 0.054), 400, "depth", 0.9)  # fmt: skip


def test_a_grasp_chooser_plugin_gives_the_grasps_and_the_builtin_stays_the_default():
    loading.new_run()
    (grasp,) = chosen(f"{TOY}:TopCentreOnly", _estimate(), np.zeros(2))
    assert grasp.label == "toy: top centre"
    assert np.allclose(grasp.axis, [0.0, 0.0, -1.0])  # made a unit vector
    assert len(chosen(loading.BUILTIN, _estimate(), np.zeros(2))) > 1
    with pytest.raises(PluginError, match=r"candidate 0 is a Detection, not an actions\.grasps"):
        chosen(f"{TOY}:DetectionsAsGrasps", _estimate(), np.zeros(2))


@pytest.fixture(scope="module")
def world():
    w = desk_world(padding=0.01)
    yield w
    w.close()


def _back(q: np.ndarray, dx: float) -> np.ndarray:
    out = q.copy()
    out[0] += dx
    return out


def test_a_planner_plugin_plans_within_its_budget_and_its_paths_are_checked(world):
    loading.new_run()
    start, away = NEUTRAL_Q.copy(), _back(NEUTRAL_Q, -0.3)
    ok = planning.plan(world, start, away, planner=f"{TOY}:StraightOrMidpoint", try_straight=False)
    assert ok.ok and ok.planner == f"{TOY}:StraightOrMidpoint" and len(ok.path) == 2
    assert 0 < ok.checks < CHECKS_PER_S
    assert np.array_equal(ok.path[0], start) and np.array_equal(ok.path[-1], away)
    # the cup low over the desk on either side of a spam can: the straight line goes through
    # it, and TOP does not take the plug-in's path that does
    low = [solve_cup_pose(world, (0.75, y, TARGET[2] + 0.04), DOWN, 0.0, NEUTRAL_Q)[0]
           for y in (0.0, 0.26)]  # fmt: skip
    bad = planning.plan(world, *low, planner=f"{TOY}:ThroughWalls", try_straight=False)
    assert not bad.ok and bad.reason == "plugin_path"
    # a plug-in that never stops is broken off past its budget, as the built-in ones are
    stuck = planning.plan(world, start, away, planner=f"{TOY}:NeverStops", try_straight=False,
                          time_s=0.1)  # fmt: skip
    assert not stuck.ok and stuck.reason == "timeout"
    assert stuck.checks > OVERRUN_FACTOR * 0.1 * CHECKS_PER_S + OVERRUN_CHECKS
    with pytest.raises(PluginError, match="not a list of 8-value rows"):
        planning.plan(world, start, away, planner=f"{TOY}:Rambling", try_straight=False)


def test_the_demo_with_a_plugin_detector_and_grasp_chooser_uses_them(tmp_path):
    mission = demo_mission(tmp_path, "demo_plugins.yaml", detector=f"{TOY}:CardsOnlyDetector",
                           grasp_chooser=f"{TOY}:TopCentreOnly")  # fmt: skip
    frames, asked = toy_plugins.CardsOnlyDetector.frames, toy_plugins.TopCentreOnly.asked
    out = tmp_path / "run"
    code = main(["run", str(mission), "--out", str(out), "--no-record", "--quiet"])
    report = json.loads((out / "report.json").read_text())
    assert code == 0, report["tasks"]
    assert toy_plugins.CardsOnlyDetector.frames > frames
    assert toy_plugins.TopCentreOnly.asked > asked
    assert "toy: top centre" in json.dumps(report)
