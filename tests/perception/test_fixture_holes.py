"""Seed 002's fixture seen by the hand camera (its look worker): the first look finds every
hole open and its fit corrects the marker's pose to under a millimetre (the shank's
clearance); a later look from the same joints tells a seated bolt from one that fell into its
hole head first, and from one lying across the block."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
import yaml
from scipy.spatial.transform import Rotation

from actions.box_search import locate_marked
from actions.client import run_worker
from actions.fixture_look import FixtureLookGoal, FixtureLookWorker
from actions.outcomes import MotionOutcome
from tests.sim.worlds import bench_mission
from top_app.mission_run.setup import fixture_models
from top_app.missions.loader import load_mission
from top_app.planning.scene import PlanningScene
from top_app.robot.description import NEUTRAL
from top_app.robot.part_models import part_model
from top_app.scoring.fixture import filled_holes
from top_app.settings import Settings
from top_app.sim.session import start_session

BOLT = part_model("bolt")
MISSION = bench_mission(
    "fixture-look",
    4,
    {
        "tables": [{"name": "bench", "x": 0.7, "y": 0.0, "size": [0.5, 1.0, 0.5]}],
        "objects": [{"type": "bolt", "on": "bench", "at": [0.15, y]} for y in (0.2, 0.3, 0.4)],
        # turned, and not where the shipped mission has it
        "fixtures": [{"name": "fixture", "on": "bench", "at": [-0.08, -0.22], "yaw_deg": 12,
                      "holes": [4, 4]}],
    },
)  # fmt: skip


def _true_holes(session) -> np.ndarray:
    """The holes' centres on the block's top, from the simulator: the test's ground truth."""
    body = session.truth.sim.bodies["fixture"]
    spec, frame = body.spec, body.info["frame"]
    top = spec.block_size()[2]
    return np.array([frame.position + frame.rotation.apply([x, y, top])
                     for x, y in spec.hole_centres()])  # fmt: skip


def test_the_holes_are_found_and_a_seated_bolt_told_from_a_fallen_or_lying_one(tmp_path: Path):
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(MISSION))
    mission = load_mission(path)
    s = start_session(mission)
    try:
        robot, settings = s.robot, Settings()
        scene = PlanningScene(settings.padding_m, robot.tool.urdf)
        worker = FixtureLookWorker(robot, scene, settings)
        worker.look()  # the table into the planning scene
        model = fixture_models(mission.spec)["fixture"]
        robot.move_joints(dict(NEUTRAL))
        pose = locate_marked(robot, model, np.array([0.6, -0.2, 0.55]))
        assert pose is not None
        scene.set_bin("fixture", model, pose)
        truth = _true_holes(s)
        before = np.hypot(*(model.hole_tops(pose) - truth)[:, :2].T)
        look = run_worker(worker, FixtureLookGoal("fixture", model, BOLT.lying_height_m)).value
        assert look.outcome == MotionOutcome.SUCCEEDED, look.reason
        assert look.of_state("open") == tuple(range(16))
        after = np.hypot(*(model.hole_tops(scene.bins["fixture"][1]) - truth)[:, :2].T)
        assert after.max() < min(0.001, before.max())  # under the shank's clearance in the hole

        # a bolt seated in hole 5, one fallen head first into hole 10, one lying across 3
        bolts = [b.id for b in s.sim.objects()]
        turn = Rotation.from_euler("z", 12, degrees=True)
        p.resetBasePositionAndOrientation(bolts[0], (truth[5] + [0, 0, 0.0025]).tolist(),
                                          [0, 0, 0, 1])  # fmt: skip
        head_first = Rotation.from_euler("x", 180, degrees=True).as_quat()
        p.resetBasePositionAndOrientation(bolts[1], (truth[10] - [0, 0, 0.017]).tolist(),
                                          head_first)  # fmt: skip
        lying = turn * Rotation.from_euler("y", 90, degrees=True)
        p.resetBasePositionAndOrientation(bolts[2], (truth[3] + [0.004, 0, 0.0045]).tolist(),
                                          lying.as_quat())  # fmt: skip
        robot.wait(0.5)
        assert filled_holes(s.truth, "fixture", [b.name for b in s.sim.objects()]) == {
            5: s.sim.objects()[0].name
        }
        goal = FixtureLookGoal("fixture", model, BOLT.lying_height_m, q=look.q,
                               bare_rgb=look.rgb)  # fmt: skip
        states = run_worker(worker, goal).value.holes
        seen = {v.index: v.state for v in states if v.state != "open"}
        assert seen == {5: "seated", 10: "covered", 3: "covered"}
    finally:
        s.close()
