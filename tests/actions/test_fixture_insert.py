"""Seed 002's second stage on the robot: the magnet, at the force for one bolt, put on a lying
bolt's head lifts it hanging head up under the face (on its shank's end, it comes up lying
across the face, as the seed's bolts that went next to the hole); the hanging bolt let down
into a hole of the fixture (located by its marker) is seated by touch, and the angled move
away leaves it standing in the hole, filling it, with nothing left on the magnet."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import yaml

from actions.box_search import locate_marked
from actions.client import run_worker
from actions.insert import InsertGoal, InsertWorker, search_offsets
from actions.outcomes import MotionOutcome
from actions.work_table import MagnetPathWorker, PathGoal
from states.fixture_states import bolt_force
from states.two_stage_states import parts_by_weight
from tests.sim.worlds import bench_mission
from top_app.mission_run.setup import fixture_models
from top_app.missions.loader import load_mission
from top_app.planning.scene import PlanningScene
from top_app.robot.description import CUP_LINK, NEUTRAL
from top_app.robot.part_models import part_model
from top_app.scoring.fixture import filled_holes
from top_app.settings import Settings
from top_app.sim.session import start_session

BOLT = part_model("bolt")
MISSION = bench_mission(
    "fixture-insert",
    3,
    {
        "tables": [{"name": "bench", "x": 0.7, "y": 0.0, "size": [0.5, 1.0, 0.5]}],
        "objects": [
            {"type": "bolt", "on": "bench", "at": [-0.08, -0.02], "yaw_deg": 30},
            {"type": "bolt", "on": "bench", "at": [-0.08, 0.1], "yaw_deg": -60},
        ],
        "fixtures": [{"name": "fixture", "on": "bench", "at": [-0.1, -0.25], "holes": [2, 2]}],
    },
)


def _head(body: int) -> np.ndarray:
    """The bolt's head's centre (its origin) and its axis, in the map: ground truth, the
    test's perfect detector."""
    pos, quat = p.getBasePositionAndOrientation(body)
    return np.asarray(pos), np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)[:, 2]


def test_a_bolt_picked_by_its_head_hangs_and_goes_into_the_fixture(tmp_path: Path):
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(MISSION))
    mission = load_mission(path)
    s = start_session(mission)
    try:
        robot, settings = s.robot, Settings()
        scene = PlanningScene(settings.padding_m, robot.tool.urdf)
        path_worker = MagnetPathWorker(robot, scene, settings)
        path_worker.look()
        table_z = float(scene.table.height_at(np.array([0.62, 0.0])))
        bolts = [b.id for b in s.sim.objects()]
        force = bolt_force(BOLT.mass_kg, BOLT.lying_height_m, BOLT.head_h_m,
                           robot.tool.rim_radius_m)  # fmt: skip
        empty = tuple(robot.wrist_wrench().force)  # the arm at rest, face down after the look
        # the first bolt by its head: it hangs, head up, under the face's centre
        head, _ = _head(bolts[0])
        goal = PathGoal(((head[0], head[1]),), table_z, BOLT.lying_height_m, force)
        picked = run_worker(path_worker, goal).value
        assert picked.outcome == MotionOutcome.SUCCEEDED, picked.summary()
        assert robot.magnet.held_bodies == (bolts[0],)
        assert parts_by_weight(picked.held_kg, BOLT.mass_kg) == 1  # weighed over the bolt
        at, axis = _head(bolts[0])
        face = robot.link_pose(CUP_LINK).position
        assert axis[2] > math.cos(math.radians(5))  # hanging, head up
        assert np.hypot(*(at - face)[:2]) < 0.003
        # into the fixture, located by its marker
        model = fixture_models(mission.spec)["fixture"]
        robot.move_joints(dict(NEUTRAL))
        pose = locate_marked(robot, model, np.array([0.6, -0.2, 0.55]))
        assert pose is not None
        scene.set_bin("fixture", model, pose)
        insert = InsertWorker(robot, scene, settings)
        done = run_worker(insert, InsertGoal("fixture", model, 2, empty, BOLT.length_m,
                                             BOLT.head_h_m, yaw=pose.heading)).value  # fmt: skip
        assert done.outcome == MotionOutcome.SUCCEEDED and done.seated, done.summary()
        assert not robot.magnet.held  # the angled move left the remanence nothing to hold
        assert filled_holes(s.truth, "fixture", [b.name for b in s.sim.objects()]) == {
            2: s.sim.objects()[0].name
        }
        # the second bolt by its shank's end: the field draws that end up, and the bolt comes
        # up lying across the face (seed 002's bolts that went next to the hole)
        head, axis = _head(bolts[1])
        tip = head - axis * (BOLT.length_m - BOLT.head_h_m / 2 - 0.002)
        goal = PathGoal(((tip[0], tip[1]),), table_z, BOLT.lying_height_m, force)
        picked = run_worker(path_worker, goal).value
        assert robot.magnet.held_bodies == (bolts[1],), picked.summary()
        assert parts_by_weight(picked.held_kg, BOLT.mass_kg) == 1
        assert abs(_head(bolts[1])[1][2]) < math.sin(math.radians(20))  # lying, not hanging
    finally:
        s.close()


def test_the_search_round_a_hole_leaves_no_gap_wider_than_the_shank_s_clearance():
    """The spiral's points, nearest first, 1.8 mm apart on a square grid: every place within
    its reach is within 1 mm (the clearance, per axis) of one of them."""
    points = np.array(search_offsets())
    assert np.allclose(points[0], 0.0)
    radii = np.hypot(*points.T)
    assert (np.diff(radii) >= -1e-9).sum() >= len(radii) - 1 - 8  # ring by ring outwards
    grid = np.stack(np.meshgrid(*[np.linspace(-0.005, 0.005, 41)] * 2), -1).reshape(-1, 2)
    nearest = np.abs(grid[:, None, :] - points[None, :, :]).max(axis=2).min(axis=1)
    assert nearest.max() <= 0.001
