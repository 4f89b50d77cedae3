"""OMPL planning over base and arm: collision-free, seeded, with the failure reasons."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from planning_scenes import DOWN, NEUTRAL_Q, TARGET, pick_pose

from top_app.planning import planner as planning
from top_app.planning.kinematics import cup_pose, solve_cup_pose
from top_app.planning.planner import motion_free, plan, plan_to_cup_pose
from top_app.planning.robot_model import path_cost, weighted_distance


def assert_free(world, path, step=0.01):
    for a, b in itertools.pairwise(path):
        assert motion_free(world, a, b, resolution=step)


def test_neutral_to_pregrasp_with_spam_beside_the_target(world, bare, pregrasp):
    result = plan(world, NEUTRAL_Q, pregrasp, try_straight=False, seed=1)
    assert result.ok, result
    assert result.reason == ""
    assert np.array_equal(result.path[0], NEUTRAL_Q)
    assert np.array_equal(result.path[-1], pregrasp)
    assert_free(bare, result.path)  # every state at 1 cm steps, true geometry
    assert not any(world.in_collision(q) for q in result.path)  # waypoints clear by the padding
    straight = weighted_distance(NEUTRAL_Q[:8], pregrasp[:8])
    assert result.cost == pytest.approx(path_cost([q[:8] for q in result.path]))
    assert straight - 1e-9 <= result.cost < 3.0 * straight


def test_the_same_seed_gives_the_same_path(world, pregrasp):
    a = plan(world, NEUTRAL_Q, pregrasp, try_straight=False, seed=4)
    b = plan(world, NEUTRAL_Q, pregrasp, try_straight=False, seed=4)
    assert a.ok and b.ok
    assert len(a.path) == len(b.path)
    assert all(np.array_equal(x, y) for x, y in zip(a.path, b.path, strict=True))


def test_a_free_straight_move_is_taken_without_planning(world, pregrasp):
    result = plan(world, NEUTRAL_Q, pregrasp)
    assert result.ok and len(result.path) == 2


def test_over_the_spam_the_hand_goes_up_and_around(world, bare):
    low = TARGET[2] + 0.04  # 4 cm above the desk: the spam cans stand 5 cm tall
    a = solve_cup_pose(world, (0.75, 0.0, low), DOWN, 0.0, NEUTRAL_Q)[0]
    b = solve_cup_pose(world, (0.75, 0.26, low), DOWN, 0.0, a)[0]
    assert not motion_free(world, a, b)  # straight through the can
    result = plan(world, a, b, seed=0)
    assert result.ok, result
    assert len(result.path) > 2
    assert_free(bare, result.path)
    heights = [cup_pose(world, q).position[2] for q in result.path]
    assert max(heights) > low + 0.01


def test_goal_and_start_in_collision(world, pregrasp):
    inside = pick_pose((0.75, 0.0), 0.70)  # cup in the desk
    result = plan(world, NEUTRAL_Q, inside)
    assert not result.ok and result.reason == "goal_in_collision"
    assert any("table" in d for d in result.details)
    result = plan(world, inside, pregrasp)
    assert not result.ok and result.reason == "start_in_collision"


def test_no_ik_for_an_unreachable_pose(world):
    result = plan_to_cup_pose(world, NEUTRAL_Q, (3.0, 0.0, 0.8), DOWN, 0.0)
    assert not result.ok and result.reason == "no_ik"


def test_every_planner_can_be_selected(world):
    goal = NEUTRAL_Q.copy()
    goal[3], goal[4] = 0.1, -0.3  # lift a little and lean forward: an easy query
    for name in planning.PLANNERS:
        result = plan(world, NEUTRAL_Q, goal, planner=name, time_s=3.0, try_straight=False)
        assert result.ok, (name, result)
        assert result.planner == name
    with pytest.raises(ValueError):
        plan(world, NEUTRAL_Q, goal, planner="PRM")


def test_the_thesis_preset_is_rrt_star_ten_seconds_five_attempts():
    assert planning._resolve("thesis", 1.0, 1, None) == ("RRTstar", 10.0, 5, 0.0)
    assert planning._resolve("RRTstar", 0.5, 2, math.inf) == ("RRTstar", 0.5, 2, math.inf)


def test_a_start_a_hair_beyond_a_limit_is_planned_from_the_limit(world, pregrasp):
    start = NEUTRAL_Q.copy()
    start[3] = -2e-4  # arm lift read back just under 0
    result = plan(world, start, pregrasp)
    assert result.ok, result
    assert result.path[0][3] == 0.0
