"""The floor is drawn by a visual-only mesh made after the world (a fast render, issue 3); it
must look exactly like the GEOM_PLANE it replaces on screen, which stays for physics."""

from __future__ import annotations

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.robot.types import CameraInfo
from top_app.sim.cameras import render


def _set_alpha(client: int, body: int, alpha: float) -> None:
    rgba = p.getVisualShapeData(body, physicsClientId=client)[0][7]
    p.changeVisualShape(body, -1, rgbaColor=[*rgba[:3], alpha], physicsClientId=client)


def _overview_pose() -> tuple[np.ndarray, np.ndarray]:
    """Looking from behind the robot over the desk, far out to the plane's edge."""
    eye = np.array([-2.0, -1.5, 2.6])
    forward = np.array([0.6, 0.0, 0.7]) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0, 0, 1.0])
    right /= np.linalg.norm(right)
    rot = Rotation.from_matrix(np.column_stack([right, np.cross(forward, right), forward]))
    return eye, rot.as_quat()


def test_the_floor_mesh_looks_like_the_plane_it_replaces(world):
    s = world([{"type": "card", "on": "desk", "at": [0.0, 0.05], "yaw_deg": 90}])
    c, floor = s.sim.client, s.sim.bodies["floor"]
    mesh = floor.info["visual_id"]
    head = s.robot.link_pose("head_rgbd_sensor_optical_frame")
    views = [
        (s.robot.head_info, head.position, head.quaternion, 8.0),
        (CameraInfo(480, 360, 350.0, 350.0, 240.0, 180.0, 0.05, 30.0), *_overview_pose(), 30.0),
    ]

    def shots():
        return [render(c, info, pos, quat, clip_far=far) for info, pos, quat, far in views]

    with_mesh = shots()
    _set_alpha(c, mesh, 0.0)
    _set_alpha(c, floor.id, 1.0)  # the plane as it was: made first, drawn first
    with_plane = shots()
    for new, old in zip(with_mesh, with_plane, strict=True):
        diff = np.abs(new.rgb.astype(int) - old.rgb.astype(int))
        assert diff.mean() < 0.01  # identical but for a few pixels on square edges
        assert (diff.sum(axis=-1) > 0).mean() < 1e-3
        assert (np.abs(new.depth - old.depth) <= 1e-4 * old.depth).all()  # float rounding


def test_the_plane_still_carries_the_physics_and_the_mesh_none(world):
    s = world([])
    c, floor = s.sim.client, s.sim.bodies["floor"]
    assert p.getVisualShapeData(floor.id, physicsClientId=c)[0][7][3] == 0.0  # not drawn
    hit = p.rayTest([2.5, -3.5, 1.0], [2.5, -3.5, -1.0], physicsClientId=c)[0]
    assert hit[0] == floor.id and abs(hit[3][2]) < 1e-6
    assert p.getCollisionShapeData(floor.info["visual_id"], -1, physicsClientId=c) == ()
