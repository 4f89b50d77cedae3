"""Which side a marker's depth plane faces is told along the line of sight to the marker: a
marker near the image's edge, seen at a slant, has a plane nearly parallel to the optical
axis, and the axis alone chose the wrong one of PnP's two poses (a box placed 30 cm off,
behind its marker: wild seed 103, try 20)."""

from __future__ import annotations

import numpy as np

from top_app.perception.markers import _depth_position
from top_app.robot.types import CameraFrame, CameraInfo, Pose

INFO = CameraInfo(640, 480, 537.5, 536.6, 320.0, 244.6, near=0.2, far=5.0)
CENTRE = np.array([-0.411, 0.244, 0.764])  # the marker's centre, optical frame, left in view
NORMAL = np.array([0.99, -0.12, 0.09]) / np.linalg.norm([0.99, -0.12, 0.09])  # out of it


def plane_frame() -> tuple[CameraFrame, np.ndarray]:
    """A depth image of the wall the marker is on, and the marker's corners in pixels."""
    u, v = np.meshgrid(np.arange(INFO.width), np.arange(INFO.height))
    rays = np.stack([(u - INFO.cx) / INFO.fx, (v - INFO.cy) / INFO.fy, np.ones(u.shape)], -1)
    t = (NORMAL @ CENTRE) / (rays @ NORMAL)
    depth = np.where(t > 0, t, np.nan).astype(np.float32)
    a = np.cross(NORMAL, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(NORMAL, a)
    corners3 = [
        CENTRE + 0.06 * (sa * a + sb * b) for sa, sb in ((-1, 1), (1, 1), (1, -1), (-1, -1))
    ]
    corners = np.array([[INFO.fx * p[0] / p[2] + INFO.cx, INFO.fy * p[1] / p[2] + INFO.cy]
                        for p in corners3])  # fmt: skip
    rgb = np.zeros((INFO.height, INFO.width, 3), np.uint8)
    return CameraFrame(rgb, depth, INFO, Pose(np.zeros(3), np.array([0, 0, 0, 1.0])), 0.0), corners


def test_the_plane_faces_the_camera_along_the_line_of_sight() -> None:
    frame, corners = plane_frame()
    placed = _depth_position(frame, corners, 25)
    assert placed is not None
    position, points, facing = placed
    assert np.linalg.norm(position - CENTRE) < 0.005 and points > 100
    assert facing @ NORMAL > 0.99  # the marker's own outward normal
    assert facing @ CENTRE < 0  # back along the line of sight, towards the camera
    assert facing[2] > 0  # though it points away along the optical axis
