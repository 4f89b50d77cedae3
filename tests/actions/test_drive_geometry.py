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
        me = SimpleNamespace(
            mover=SimpleNamespace(world=world),
            scene=SimpleNamespace(table_parts=lambda: {"desk", "desk#1"}),
            _target=lambda goal: carrying,
        )
        target, bad = BaseMoveWorker._free_target(me, BaseGoal(Pose2D(0.0, 0.0, 0.0), "view"))
        assert bad == [] and target[0] < -0.05 and target[1] == pytest.approx(0.0)
        world.add_box("wall#0", (0.2, 0.0, 0.1), (0.02, 0.3, 0.1))  # against the base too
        target, bad = BaseMoveWorker._free_target(me, BaseGoal(Pose2D(0.0, 0.0, 0.0), "view"))
        assert bad and target[0] == pytest.approx(0.0)
        # a table's modelled near edge over the base's front (a tilted top seen from afar):
        # stood back from too, where a wall is not
        world.remove("wall#0")
        world.add_box("desk#1", (0.25, 0.0, 0.3), (0.05, 0.4, 0.3))
        target, bad = BaseMoveWorker._free_target(me, BaseGoal(Pose2D(0.0, 0.0, 0.0), "view"))
        assert bad == [] and target[0] < -0.05
    finally:
        world.close()


def test_the_person_space_kept_out_of_a_drive_ends_short_of_a_base_already_in_its_far_part():
    """The drive to a handover keeps its base out of the space ahead of the goal. A robot that
    picked beside the handover point may stand in that space's far end: the space then ends
    0.9 m ahead (where a waiting person still is), so the drive's start is free; a robot in
    that nearer part gets no keep-out at all (wild seed 149 try 4: 'start or goal in
    collision: base_link touches person_space')."""
    from types import SimpleNamespace

    from actions.drive import PERSON_KEEP_MIN_M, PERSON_SPACE, BaseMoveWorker
    from top_app.planning.collision import CollisionWorld
    from top_app.robot.description import CONTROLLED

    world = CollisionWorld()
    try:
        goal = Pose2D(0.0, 0.0, 0.0)
        here = np.zeros(len(CONTROLLED))
        me = SimpleNamespace(mover=SimpleNamespace(world=world, q_now=lambda: here))

        def kept(x: float, y: float) -> bool:
            here[0], here[1] = x, y
            out = BaseMoveWorker._keep_out(me, space_ahead(goal))
            if out:
                assert not world.contacts(here)  # the start is free of it
                person = here.copy()
                person[0], person[1] = 0.6, 0.0  # a base where the person stands
                assert any(c.other == PERSON_SPACE for c in world.contacts(person))
                world.remove(PERSON_SPACE)
            return out

        assert kept(-1.0, 0.0)  # behind the goal: the whole space is kept out
        assert kept(1.3, 0.6)  # beside its far end: the shorter space
        assert PERSON_KEEP_MIN_M < 1.3 - 0.25
        assert not kept(0.7, 0.55)  # beside where the person stands: none
    finally:
        world.close()
