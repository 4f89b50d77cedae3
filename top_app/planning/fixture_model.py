"""The robot's model of seed 002's fixture, like a CAD model of it: the block's size, its
grid of holes, and where its marker is on the post beside it. Seen by its marker, the model
puts the block into the planning scene and gives each hole's centre on the block's top: where
the magnet lets a bolt down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.markers import MarkerPose
from top_app.robot.types import Pose


@dataclass(frozen=True)
class FixtureModel:
    size: tuple[float, float, float]  # the block's length (x: its rows), width and height
    holes: tuple[tuple[float, float], ...]  # each hole's centre (block frame x, y), in order
    hole_m: float  # a hole's side
    marker_id: int
    marker_side_m: float
    #: the printed marker's centre in the block's frame (origin at its underside's centre);
    #: the marker faces the block's -x
    marker_at: tuple[float, float, float]
    #: the post the marker is on: its centre (block frame) and half extents
    post: tuple[tuple[float, float, float], tuple[float, float, float]]

    def pose_from_marker(self, marker: MarkerPose) -> Pose:
        """The block's frame in the map: upright, its -x along the marker's normal made
        level, its origin where the marker's offset puts it."""
        n = np.asarray(marker.normal, float).copy()
        n[2] = 0.0
        if np.linalg.norm(n) < 1e-6:
            raise ValueError("the fixture's marker faces straight up or down")
        yaw = math.atan2(-n[1], -n[0])
        rot = Rotation.from_euler("z", yaw)
        origin = np.asarray(marker.pose.position, float) - rot.apply(self.marker_at)
        return Pose(origin, rot.as_quat())

    def hole_tops(self, pose: Pose) -> np.ndarray:
        """Each hole's centre on the block's top (map frame, N x 3), in the holes' order."""
        local = np.array([[x, y, self.size[2]] for x, y in self.holes], float)
        return pose.transform_points(local)

    def walls(self, pose: Pose) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(centre, half extents, quaternion) of the block and the post, map frame: the
        planning scene's obstacles (the holes are too small for the hand to matter)."""
        length, width, height = self.size
        local = [((0.0, 0.0, height / 2), (length / 2, width / 2, height / 2)), self.post]
        return [(pose.transform_points(np.array([c]))[0], np.array(h, float),
                 pose.quaternion.copy()) for c, h in local]  # fmt: skip

    def top_z(self, pose: Pose) -> float:
        return float(pose.position[2] + self.size[2])
