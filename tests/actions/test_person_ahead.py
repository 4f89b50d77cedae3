"""The space a drive to meet a person leaves out of its path watch: ahead of the goal pose,
where the person stands and reaches, never the robot's own footprint there or behind it."""

from __future__ import annotations

import math

import numpy as np

from actions.drive import space_ahead
from top_app.robot.types import Pose2D


def test_the_space_ahead_holds_the_person_and_not_the_robot():
    pose = Pose2D(1.0, 2.0, math.radians(30))
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)

    def at(ahead: float, side: float, z: float) -> np.ndarray:
        return np.array([[pose.x + c * ahead - s * side, pose.y + s * ahead + c * side, z]])

    box = space_ahead(pose)
    assert box.contains(at(0.6, 0.0, 1.0))[0]  # where the person stands (0.6 m ahead)
    assert box.contains(at(0.4, 0.2, 0.95))[0]  # the hand held out to take the object
    assert box.contains(at(0.6, -0.3, 0.1))[0]  # a foot
    assert not box.contains(at(0.0, 0.0, 0.5))[0]  # the robot at the goal
    assert not box.contains(at(0.2, 0.0, 0.2))[0]  # the base's front (0.23 m)
    assert not box.contains(at(-0.5, 0.0, 1.0))[0]  # behind the goal: the way there
    assert not box.contains(at(0.6, 0.8, 1.0))[0]  # well off to a side
