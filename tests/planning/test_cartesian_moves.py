"""Straight cup moves along the cup axis: descend, back off, lift."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planning_scenes import DESK_TOP

from top_app.planning.cartesian import back_off, descend, lift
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
