"""Bolts standing on their heads on the work table: the scan sees them (round specks the size
of a head, which the regions' speck filter drops), the push lays them on their sides, and the
magnet then takes each by its head, hanging head up (not by its shank's end, head down)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from actions.client import run_worker
from actions.topple import ToppleGoal, ToppleWorker
from actions.work_table import (
    MagnetPathWorker,
    PathGoal,
    regions_near,
    single_bolts,
    standing_near,
)
from states.fixture_states import bolt_force, push_direction
from tests.actions.work_table_rig import RELEASE, bare_scan
from tests.sim.worlds import bench_mission, session
from top_app.robot.part_models import part_model

BOLT = part_model("bolt")
STOOD = [(-0.08, -0.05), (-0.02, 0.005)]  # bench frame: two standing bolts
LAID = [((-0.01, -0.09), 40.0)]  # and one lying, near the second
MISSION = bench_mission(
    "topple",
    7,
    {
        "tables": [{"name": "bench", "x": 0.7, "y": 0.0, "size": [0.5, 1.0, 0.48]}],
        "objects": [{"type": "bolt", "on": "bench", "at": [0.2, y]} for y in (0.1, 0.2, 0.3)],
    },
)


def _up(body: int) -> float:
    """The bolt's +z (shank to head) along the world's up: ground truth, to score."""
    return float(Rotation.from_quat(p.getBasePositionAndOrientation(body)[1]).apply([0, 0, 1])[2])


def test_a_standing_bolt_is_seen_pushed_over_and_then_taken_by_its_head(tmp_path: Path):
    s = session(tmp_path, MISSION)
    try:
        rig = bare_scan(s)
        robot, settings, scene, bodies = rig.robot, rig.settings, rig.scene, rig.bodies
        tz = rig.table_z
        bare, scan = rig.bare, rig.scan
        upside_down = Rotation.from_euler("x", 180, degrees=True).as_quat()
        for body, (x, y) in zip(bodies, STOOD, strict=False):
            p.resetBasePositionAndOrientation(body, [0.7 + x, y, tz + 0.0026], upside_down)
        (x, y), yaw = LAID[0]
        lying = Rotation.from_euler("z", yaw, degrees=True) * Rotation.from_euler(
            "y", 90, degrees=True
        )
        p.resetBasePositionAndOrientation(bodies[2], [0.7 + x, y, tz + 0.0045], lying.as_quat())
        robot.wait(1.0)
        assert [_up(b) < -0.99 for b in bodies] == [True, True, False]

        frame = scan().frame
        standing = standing_near(frame, bare.frame.rgb, tz, RELEASE, BOLT.lying_height_m)
        truth = np.array([[0.7 + x, y] for x, y in STOOD])
        seen = np.array([b["centre"] for b in standing]).reshape(-1, 2)
        assert len(seen) == 2  # the lying one is not taken for one
        assert all(np.hypot(*(truth - c).T).min() < 0.004 for c in seen)
        near = regions_near(frame, bare.frame.rgb, tz, RELEASE)
        bolts, _ = single_bolts(frame, near, BOLT.single_area_m2, tz, BOLT.length_m,
                                BOLT.head_h_m, BOLT.lying_height_m / 2)  # fmt: skip
        assert len(bolts) == 1  # only the lying one is a single bolt to pick

        topple = ToppleWorker(robot, scene, settings)
        others = [r.centre for r in near] + [b["centre"] for b in standing]
        for b in standing:
            push = push_direction(b["centre"], others, RELEASE)
            result = run_worker(topple, ToppleGoal(tuple(b["centre"]), tz, BOLT.length_m,
                                                   push)).value  # fmt: skip
            assert result.outcome.name == "SUCCEEDED", result.reason
        robot.wait(1.0)
        assert all(abs(_up(b)) < 0.3 for b in bodies[:2])  # on their sides now

        frame = scan().frame
        assert standing_near(frame, bare.frame.rgb, tz, RELEASE, BOLT.lying_height_m) == ()
        near = regions_near(frame, bare.frame.rgb, tz, RELEASE)
        bolts, _ = single_bolts(frame, near, BOLT.single_area_m2, tz, BOLT.length_m,
                                BOLT.head_h_m, BOLT.lying_height_m / 2)  # fmt: skip
        assert len(bolts) == 3
        # the one the first push laid down, taken by its head, hangs head up
        first = min(bolts, key=lambda b: np.hypot(*(np.asarray(b["head"]) - truth[0])))
        force = bolt_force(BOLT.mass_kg, BOLT.lying_height_m, BOLT.head_h_m,
                           robot.tool.rim_radius_m)  # fmt: skip
        goal = PathGoal((tuple(first["head"]),), tz, BOLT.lying_height_m, force)
        picked = run_worker(MagnetPathWorker(robot, scene, settings), goal).value
        assert robot.magnet.held_bodies == (bodies[0],), picked.reason
        assert _up(bodies[0]) > 0.95
    finally:
        s.close()
