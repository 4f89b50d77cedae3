"""The storage box from its shape in depth, for when its marker faces away.

The robot knows its box's size as it knows its marker. Seen from a standing robot, an open box
on the floor shows the rims of its four walls, the outside of the near ones and the inside of
the far ones: in depth, a cluster of points up to the box's height whose outline on the floor
is a rectangle of the box's length and width. The box is symmetric, so that rectangle is its
pose up to a half turn; the lay-down needs only its walls, so the pose is taken with the box's
front (-x, where the marker would be) towards the camera.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

from top_app.perception.pointcloud import depth_to_points
from top_app.robot.types import CameraFrame, Pose

FLOOR_CLEAR_M = 0.03  # points above this are not the floor (nor the box's bottom)
CELL_M = 0.01  # the floor grid the points are clustered on
GAP_CELLS = 2  # points this few cells apart belong to one cluster
MIN_POINTS = 150
SIZE_TOL_M, HEIGHT_TOL_M = 0.035, 0.03
MAX_RANGE_M = 3.0


def find_box_by_shape(
    frame: CameraFrame,
    size: Sequence[float],
    near: np.ndarray | None = None,
    within_m: float = 1.5,
) -> Pose | None:
    """The box (its centre at half height, x along its length) whose outline and height
    match ``size`` = (length, width, height), nearest ``near`` (map x, y) and within
    ``within_m`` of it if given; None if no cluster in view matches."""
    if frame.dropped or frame.depth is None:
        return None
    length, width, height = (float(v) for v in size)
    points = depth_to_points(frame, stride=2)
    eye = np.asarray(frame.pose.position, float)
    keep = (points[:, 2] > FLOOR_CLEAR_M) & (points[:, 2] < height + HEIGHT_TOL_M)
    keep &= np.linalg.norm(points - eye, axis=1) < MAX_RANGE_M
    points = points[keep]
    if len(points) < MIN_POINTS:
        return None
    best: tuple[float, Pose] | None = None
    for cluster in _clusters(points):
        pose = _match(cluster, length, width, height, eye)
        if pose is None:
            continue
        d = 0.0 if near is None else float(np.linalg.norm(pose.position[:2] - near[:2]))
        if near is not None and d > within_m:
            continue
        if best is None or d < best[0]:
            best = (d, pose)
    return None if best is None else best[1]


def _clusters(points: np.ndarray) -> list[np.ndarray]:
    """Points grouped by connected cells of the floor grid (``GAP_CELLS`` of slack)."""
    ij = np.floor(points[:, :2] / CELL_M).astype(int)
    lo = ij.min(axis=0)
    ij -= lo
    grid = np.zeros(ij.max(axis=0) + 1, dtype=bool)
    grid[ij[:, 0], ij[:, 1]] = True
    grown = ndimage.binary_dilation(grid, iterations=GAP_CELLS)
    labels, n = ndimage.label(grown)
    of_point = labels[ij[:, 0], ij[:, 1]]
    return [points[of_point == k] for k in range(1, n + 1) if (of_point == k).sum() >= MIN_POINTS]


def _match(points: np.ndarray, length: float, width: float, height: float,
           eye: np.ndarray) -> Pose | None:  # fmt: skip
    """The box pose if the cluster's outline and top fit the box, else None."""
    top = float(np.percentile(points[:, 2], 97))
    if abs(top - height) > HEIGHT_TOL_M:
        return None
    (cx, cy), (a, b), angle = cv2.minAreaRect(points[:, :2].astype(np.float32))
    long_side, short_side = max(a, b), min(a, b)
    if abs(long_side - length) > SIZE_TOL_M or abs(short_side - width) > SIZE_TOL_M:
        return None
    yaw = math.radians(angle) + (0.0 if a >= b else math.pi / 2)
    x_axis = np.array([math.cos(yaw), math.sin(yaw)])
    if x_axis @ (np.array([cx, cy]) - eye[:2]) < 0:  # the front (-x) towards the camera
        yaw += math.pi
    yaw = math.remainder(yaw, 2 * math.pi)
    centre = np.array([cx, cy, height / 2])
    return Pose(centre, Rotation.from_euler("z", yaw).as_quat())
