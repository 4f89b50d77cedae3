"""Stage one of the two-stage picking on the robot: the magnet grabs blind from a bin of nuts
(down until the wrist feels the pile), the wrist weighs what came up, and the sweep release
leaves it on the work table, weighed off the hand again: what the hand lost there is what
the simulator sees lying round the release point."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
import yaml

from actions.blind_grab import BlindGrabGoal, BlindGrabWorker
from actions.client import run_worker
from actions.outcomes import MotionOutcome, PickOutcome
from actions.release import ReleaseGoal, ReleaseWorker
from tests.sim.worlds import bench_mission
from top_app.mission_run.setup import bin_models
from top_app.missions.loader import load_mission
from top_app.planning.scene import PlanningScene
from top_app.settings import Settings
from top_app.sim.session import start_session

NUT_KG = 0.034
MISSION = bench_mission(
    "blind-grab",
    5,
    {
        "tables": [{"name": "bench", "x": 0.7, "y": 0.0, "size": [0.5, 1.0, 0.5]}],
        "bins": [
            {
                "name": "bin_a",
                "on": "bench",
                "at": [-0.08, 0.25],
                "inner_size": [0.12, 0.12, 0.08],
                "marker_id": 3,
                "fill": [{"type": "nut", "count": 30}],
            },
        ],
    },
)


def test_a_blind_grab_comes_up_with_nuts_and_the_release_leaves_them_on_the_table(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(MISSION))
    mission = load_mission(Path(path))
    s = start_session(mission)
    try:
        robot, settings = s.robot, Settings()
        scene = PlanningScene(settings.padding_m, robot.tool.urdf)
        grab, release = BlindGrabWorker(robot, scene, settings), ReleaseWorker(robot, scene)
        grab.look()
        model = bin_models(mission.spec)["bin_a"]
        goal = BlindGrabGoal("bin_a", model, np.array([0.62, 0.25, 0.55]), 50.0, NUT_KG)
        grabbed = run_worker(grab, goal).value
        assert grabbed.outcome == PickOutcome.PICKED, grabbed.summary()
        assert grabbed.descent_stop == "touched"
        held = grabbed.count(NUT_KG)
        assert held >= 2
        point = np.array([0.62, -0.05, 0.5])
        done = run_worker(release, ReleaseGoal(point, 0.1, grabbed.empty_force, sweep_m=0.1,
                                               force_n=50.0)).value  # fmt: skip
        assert done.outcome == MotionOutcome.SUCCEEDED, done.summary()
        assert not robot.magnet.held
        released = round(done.released_kg / NUT_KG)  # what was left by the carry: the chain's
        assert 1 <= released <= held  # weakest links may fall on the way
        near = [b for b in s.sim.objects()
                if np.hypot(*(np.asarray(p.getBasePositionAndOrientation(b.id)[0][:2]) -
                              point[:2])) < 0.15]  # fmt: skip
        assert len(near) == released
    finally:
        s.close()
