"""Drive geometry: the space a drive to meet a person leaves out of its path watch (ahead of
the goal pose, where the person stands and reaches, never the robot's own footprint there or
behind it), and the legs a long drive is cut into."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actions.drive import first_leg, space_ahead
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


def test_a_long_drive_is_cut_into_legs_of_base_travel():
    path = [np.array(q, float) for q in ([0, 0, 0, 0], [1.5, 0, 0, 0], [1.5, 1.5, 0.5, 0])]
    leg, whole = first_leg(path, 2.0)
    assert not whole and len(leg) == 3
    assert np.allclose(leg[-1][:2], [1.5, 0.5])  # 2 m along, a third into the second segment
    assert leg[-1][2] == pytest.approx(0.5 / 1.5 * 0.5)  # the yaw interpolated with it
    short, whole = first_leg(path, 5.0)
    assert whole and len(short) == 3 and np.allclose(short[-1], path[-1])


def test_a_waypoint_only_the_carrying_arm_would_touch_is_stood_back_from():
    """The transport pose's hand hangs low ahead of the base: beside a coffee table's edge it
    reaches under the top at the waypoint, the base does not. The drive stands back along the
    waypoint's heading instead of calling it occupied; a waypoint the base itself would
    touch stays blocked."""
    from types import SimpleNamespace

    from actions.drive import BaseGoal, BaseMoveWorker
    from top_app.planning.carry import transport_arm
    from top_app.planning.collision import CollisionWorld
    from top_app.robot.description import CONTROLLED

    world = CollisionWorld()
    try:
        carrying = transport_arm(np.zeros(len(CONTROLLED)))
        # a low shelf 0.3-0.54 m ahead of the base centre at the hand's height, over the base
        world.add_box("shelf#0", (0.42, 0.0, 0.40), (0.12, 0.3, 0.02))
        assert world.contacts(carrying) and not any(
            c.part == "base_link" for c in world.contacts(carrying)
        )
        me = SimpleNamespace(mover=SimpleNamespace(world=world), _target=lambda goal: carrying)
        target, bad = BaseMoveWorker._free_target(me, BaseGoal(Pose2D(0.0, 0.0, 0.0), "view"))
        assert bad == [] and target[0] < -0.05 and target[1] == pytest.approx(0.0)
        world.add_box("wall#0", (0.2, 0.0, 0.1), (0.02, 0.3, 0.1))  # against the base too
        target, bad = BaseMoveWorker._free_target(me, BaseGoal(Pose2D(0.0, 0.0, 0.0), "view"))
        assert bad and target[0] == pytest.approx(0.0)
    finally:
        world.close()
