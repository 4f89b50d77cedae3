"""Straight cup moves along the cup axis: descend, back off, lift."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planning_scenes import DESK_TOP

from top_app.planning.cartesian import back_off, descend, lift, move_cup, tip_cup
from top_app.planning.kinematics import cup_pose
from top_app.robot.description import MOVING


def test_descent_goes_ten_centimetres_straight_down_with_the_axis_fixed(world, pregrasp):
    start = cup_pose(world, pregrasp)
    result = descend(world, pregrasp, 0.10, speed=0.05, ignore=("table",))
    assert result.ok, result
    assert result.fraction == 1.0
    axis0 = start.rotation.as_matrix()[:, 2]
    for q in result.configurations:
        pose = cup_pose(world, q)
        offset = pose.position - start.position
        assert np.linalg.norm(offset[:2]) < 0.002  # on the vertical line
        angle = math.degrees(math.acos(min(1.0, pose.rotation.as_matrix()[:, 2] @ axis0)))
        assert angle < 1.0
    end = cup_pose(world, result.configurations[-1]).position
    assert end[2] == pytest.approx(start.position[2] - 0.10, abs=0.002)
    assert end[2] == pytest.approx(DESK_TOP, abs=0.002)
    traj = result.trajectory
    assert traj.joint_names == MOVING
    v = np.diff(traj.positions, axis=0) / np.diff(traj.times)[:, None]
    assert np.all(np.abs(v) <= world.limits.velocity[:8] * (1 + 1e-6))
    assert traj.duration > 0.10 / 0.05  # at or under the cup speed


def test_descent_into_the_desk_stops_at_the_padding(world, pregrasp):
    result = descend(world, pregrasp, 0.10)  # the desk is not ignored
    assert not result.ok and result.reason == "collision"
    assert 0.7 < result.fraction < 1.0
    assert any("table" in d for d in result.details)


def test_back_off_and_lift_return_along_the_same_line(world, pregrasp):
    down = descend(world, pregrasp, 0.05, ignore=("table",))
    bottom = down.configurations[-1]
    up = back_off(world, bottom, 0.05)
    assert up.ok
    assert np.allclose(
        cup_pose(world, up.configurations[-1]).position,
        cup_pose(world, pregrasp).position,
        atol=0.002,
    )
    raised = lift(world, bottom, 0.08)
    assert raised.ok
    z0 = cup_pose(world, bottom).position[2]
    assert cup_pose(world, raised.configurations[-1]).position[2] == pytest.approx(
        z0 + 0.08, abs=0.002
    )


def test_a_tip_turns_the_cup_about_a_line_as_if_fixed_to_a_body_turning_there(world, pregrasp):
    """The cup turned 20 degrees about a horizontal line 10 cm under it and 1.4 cm aside (a
    standing box's foot): every step keeps its distance to the line, and the axis turns with
    it, so what the cup holds turns about its foot's edge."""
    start = cup_pose(world, pregrasp)
    pivot = start.position + np.array([0.014, 0.0, -0.10])
    axis = np.array([0.0, 1.0, 0.0])
    result = tip_cup(world, pregrasp, pivot, axis, math.radians(20.0), ignore=("table",))
    assert result.ok, result
    radius = np.linalg.norm((start.position - pivot)[[0, 2]])
    for q in result.configurations:
        pose = cup_pose(world, q)
        assert np.linalg.norm((pose.position - pivot)[[0, 2]]) == pytest.approx(radius, abs=0.002)
    end = cup_pose(world, result.configurations[-1])
    turn = math.degrees(
        math.acos(end.rotation.as_matrix()[:, 2] @ start.rotation.as_matrix()[:, 2])
    )
    assert turn == pytest.approx(20.0, abs=1.0)
    assert end.position[0] > start.position[0] + 0.03  # the top went over towards +x


def test_a_lift_the_ik_steps_cannot_follow_is_made_by_the_arm_s_lift_joint_alone(bare):
    """The cup pointing down low over a bin's floor, the wrist's roll at its limit (a pick
    configuration of fresh seed 103's random bin_d try 1): the damped IK steps failed 76 %
    up; the arm's lift joint raises the cup the whole 12.3 cm exactly, axis held, base
    still. Above the lift joint's travel there is no such move."""
    q = np.zeros(len(bare.limits.lower))
    q[:8] = [0.223, 0.596, -0.553, 0.273, -1.526, -0.046, -1.503, 3.669]
    steps = move_cup(bare, q, (0.0, 0.0, 1.0), 0.123, check_collisions=False, move_base=False)
    assert not steps.ok and steps.reason == "ik_failed"
    up = lift(bare, q, 0.123, check_collisions=False, move_base=False)
    assert up.ok and up.fraction == 1.0
    start, end = cup_pose(bare, q), cup_pose(bare, up.configurations[-1])
    assert np.allclose(end.position - start.position, [0.0, 0.0, 0.123], atol=1e-6)
    assert (end.rotation * start.rotation.inv()).magnitude() < 1e-6
    assert np.array_equal(up.configurations[-1][:3], q[:3])
    assert up.trajectory is not None and up.trajectory.times[-1] > 0
    q[3] = 0.6  # 9 cm of travel left
    assert not lift(bare, q, 0.123, check_collisions=False, move_base=False).ok
