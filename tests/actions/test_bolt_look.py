"""Where the magnet goes for a bolt lying on the work table: the scan (1.4 mm pixels) puts the
head within a few millimetres, and the closer look (0.8 mm pixels, the bare scan carried onto
its view) within about one, the angle within 5 degrees either way."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from actions.bolt_look import BoltLookGoal, BoltLookWorker
from actions.client import run_worker
from actions.work_table import regions_near, single_bolts
from tests.actions.work_table_rig import RELEASE, bare_scan
from tests.sim.worlds import bench_mission, session
from top_app.robot.part_models import part_model

BOLT = part_model("bolt")
#: where the bolts lie (bench frame) and their yaw: apart, round the release point
LAID = [((-0.13, -0.06), 35.0), ((-0.05, 0.02), -70.0), ((-0.02, -0.09), 160.0),
        ((-0.12, 0.04), 100.0)]  # fmt: skip
MISSION = bench_mission(
    "bolt-look",
    5,
    {
        "tables": [{"name": "bench", "x": 0.7, "y": 0.0, "size": [0.5, 1.0, 0.48]}],
        "objects": [{"type": "bolt", "on": "bench", "at": [0.2, y]} for y in (0.1, 0.2, 0.3, 0.4)],
    },
)  # fmt: skip


def _lay_down(bodies: list[int], table_z: float) -> None:
    """The bolts laid on their sides where ``LAID`` says (the test's setting of the scene)."""
    for body, ((x, y), yaw) in zip(bodies, LAID, strict=True):
        lying = Rotation.from_euler("z", yaw, degrees=True) * Rotation.from_euler(
            "y", 90, degrees=True
        )
        p.resetBasePositionAndOrientation(body, [0.7 + x, y, table_z + 0.008], lying.as_quat())


def _errors(head, yaw, body: int) -> tuple[float, float]:
    """The head's distance from the true head's centre (m) and the angle's error (deg):
    ground truth, to score the estimate."""
    pos, quat = p.getBasePositionAndOrientation(body)
    axis = Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])[:2]  # shank to head
    true_yaw = math.atan2(-axis[1], -axis[0])  # head to shank
    turn = math.degrees(math.remainder(yaw - true_yaw, math.tau))
    return float(np.hypot(*(np.asarray(head) - np.asarray(pos[:2])))), abs(turn)


def test_the_closer_look_puts_the_head_within_about_a_millimetre(tmp_path: Path):
    s = session(tmp_path, MISSION)
    try:
        rig = bare_scan(s)
        robot, settings, scene, bodies = rig.robot, rig.settings, rig.scene, rig.bodies
        bare = rig.bare
        _lay_down(bodies, bare.table_z)
        robot.wait(1.0)
        scan = rig.scan()
        near = regions_near(scan.frame, bare.frame.rgb, bare.table_z, RELEASE)
        bolts, _ = single_bolts(scan.frame, near, BOLT.single_area_m2, bare.table_z,
                                BOLT.length_m, BOLT.head_h_m, BOLT.lying_height_m / 2)  # fmt: skip
        assert len(bolts) == len(LAID)
        look_worker = BoltLookWorker(robot, scene, settings)
        scanned, closer = [], []
        for bolt in bolts:
            body = min(bodies, key=lambda b: np.hypot(*np.subtract(
                p.getBasePositionAndOrientation(b)[0][:2], bolt["head"])))  # fmt: skip
            scanned.append(_errors(bolt["head"], math.radians(bolt["yaw_deg"]), body))
            goal = BoltLookGoal(tuple(bolt["head"]), bare.table_z, bare.frame, BOLT.length_m,
                                BOLT.head_h_m, BOLT.lying_height_m / 2)  # fmt: skip
            look = run_worker(look_worker, goal).value
            assert look.head is not None, look.reason
            closer.append(_errors(look.head, look.yaw, body))
        scanned, closer = np.array(scanned), np.array(closer)
        assert scanned[:, 0].max() < 0.004 and scanned[:, 1].max() < 5.0
        assert closer[:, 0].max() < 0.0015 and closer[:, 1].max() < 5.0
        assert np.sqrt(np.mean(closer[:, 0] ** 2)) < np.sqrt(np.mean(scanned[:, 0] ** 2))
    finally:
        s.close()
