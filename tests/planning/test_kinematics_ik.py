"""Whole-body IK for the suction cup: reach, axis, hand yaw, limits, collisions, no solution."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planning_scenes import DESK_TOP, DOWN, NEUTRAL_Q, above_target, desk_world

from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import cup_pose, pose_error, solve_cup_pose
from top_app.planning.robot_model import weighted_distance
from top_app.robot.description import MOVING


@pytest.fixture(scope="module")
def world():
    w = desk_world(padding=0.01)
    yield w
    w.close()


def test_ik_reaches_a_cup_pose_above_the_desk_with_several_solutions(world):
    above = above_target(0.0, 0.0, 0.05)
    sols = solve_cup_pose(world, above, DOWN, 0.3, NEUTRAL_Q)
    assert len(sols) >= 3
    for q in sols:
        err_m, err_deg = pose_error(world, q, above, DOWN)
        assert err_m < 0.002 and err_deg < 1.0
        assert world.limits.within(q)
        assert not world.in_collision(q)
        assert np.array_equal(q[len(MOVING) :], NEUTRAL_Q[len(MOVING) :])  # head held
        # the hand's long side (cup y) along the object's long side, either way round
        y = cup_pose(world, q).rotation.as_matrix()[:, 1]
        assert abs(y @ [math.cos(0.3), math.sin(0.3), 0.0]) > math.cos(math.radians(1.0))
    dists = [weighted_distance(q[: len(MOVING)], NEUTRAL_Q[: len(MOVING)]) for q in sols]
    assert dists == sorted(dists)
    bases = np.array([q[:3] for q in sols])
    assert np.ptp(bases, axis=0).max() > 0.05  # they differ in where the robot stands


def test_ik_is_deterministic(world):
    above = above_target(0.0, 0.1, 0.08)
    a = solve_cup_pose(world, above, DOWN, 0.0, NEUTRAL_Q, max_solutions=3)
    b = solve_cup_pose(world, above, DOWN, 0.0, NEUTRAL_Q, max_solutions=3)
    assert len(a) == len(b) > 0
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_a_tilted_axis_is_reached(world):
    t = math.radians(10.0)
    for normal in ([math.sin(t), 0.0, math.cos(t)], [0.0, -math.sin(t), math.cos(t)]):
        axis = -np.array(normal)  # against the tilted surface's normal
        above = above_target(0.0, 0.0, 0.06)
        sols = solve_cup_pose(world, above, axis, 0.0, NEUTRAL_Q, max_solutions=2)
        assert sols, normal
        err_m, err_deg = pose_error(world, sols[0], above, axis)
        assert err_m < 0.002 and err_deg < 1.0


def test_out_of_reach_gives_no_solution(world):
    assert solve_cup_pose(world, (3.0, 0.0, 0.8), DOWN, 0.0, NEUTRAL_Q) == []
    assert solve_cup_pose(world, (0.5, -0.4, -0.2), DOWN, 0.0, NEUTRAL_Q) == []


def test_a_pose_inside_the_desk_is_refused_unless_the_desk_is_ignored(world):
    touching = above_target(0.0, 0.0, 0.0008)  # the cup on a card: the desk is within the padding
    assert solve_cup_pose(world, touching, DOWN, 0.0, NEUTRAL_Q, max_solutions=1) == []
    sols = solve_cup_pose(world, touching, DOWN, 0.0, NEUTRAL_Q, max_solutions=1, ignore=("table",))
    assert sols and cup_pose(world, sols[0]).position[2] == pytest.approx(DESK_TOP, abs=0.002)


def test_a_pregrasp_above_the_lifts_reach_is_found_with_the_arm_raised():
    """10 cm over a box on a 0.82 m counter the lift alone does not reach: the seeds raise the
    arm and bend the wrist back (from the lift at its limit the step stalls)."""
    world = CollisionWorld(padding=0.01)
    world.add_floor()
    try:
        above = np.array([1.2, 0.3, 0.95])
        sols = solve_cup_pose(world, above, DOWN, 0.4, NEUTRAL_Q, max_solutions=3)
        assert len(sols) == 3
        lift = MOVING.index("arm_lift_joint")
        for q in sols:
            err_m, err_deg = pose_error(world, q, above, DOWN)
            assert err_m < 0.002 and err_deg < 1.0
            assert q[lift] == pytest.approx(world.limits.upper[lift], abs=0.02)
    finally:
        world.close()
