"""Planning is charged to the robot's time by the work it did: every collision check and IK
iteration the planning client counts, at the stated rates, each piece of work once."""

from __future__ import annotations

import numpy as np
import pytest
from planning_scenes import DOWN, NEUTRAL_Q, above_target

from actions.thinking import charge_perception, charge_planning
from top_app.perception.latency import LATENCY_S
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.planner import plan
from top_app.planning.work import CHECKS_PER_S, IK_ITERATIONS_PER_S
from top_app.robot.thinking import Thought


class Charges:
    """Stands in for the robot: what it was charged, by kind."""

    def __init__(self) -> None:
        self.charged: list[tuple[Thought, float]] = []

    def think(self, kind: Thought, seconds: float) -> float:
        self.charged.append((kind, seconds))
        return seconds

    def seconds(self, kind: Thought) -> float:
        return sum(s for k, s in self.charged if k is kind)


def _charged_plan(world, q_goal: np.ndarray) -> tuple[float, int]:
    world.work.take()  # whatever the fixtures spent
    robot = Charges()
    result = plan(world, NEUTRAL_Q, q_goal, seed=3)
    assert result.ok
    charge_planning(robot, world)
    return robot.seconds(Thought.PLANNING), result.checks


def test_a_plan_that_spends_more_checks_charges_more(world, pregrasp):
    near = NEUTRAL_Q.copy()
    near[0] += 0.05  # a short straight drive: a few checks
    easy_s, _ = _charged_plan(world, near)
    hard_s, hard_checks = _charged_plan(world, pregrasp)  # between the two cans: a search
    assert 0.0 < easy_s < hard_s
    # every check counts, the start, goal and straight-line ones as well as the budget's
    assert hard_s >= hard_checks / CHECKS_PER_S


def test_planning_is_charged_at_the_stated_rate_and_each_check_once(world, pregrasp):
    world.work.take()
    before = world.work.total()
    plan(world, NEUTRAL_Q, pregrasp, seed=4)
    checks = world.work.total().checks - before.checks
    robot = Charges()
    charge_planning(robot, world)
    assert robot.seconds(Thought.PLANNING) == pytest.approx(checks / CHECKS_PER_S)
    charge_planning(robot, world)  # nothing new was done: nothing more is charged
    assert robot.seconds(Thought.PLANNING) == pytest.approx(checks / CHECKS_PER_S)


def test_ik_is_charged_per_iteration(world):
    world.work.take()
    before = world.work.total().ik_iterations
    goals = solve_cup_pose(world, above_target(0.0, 0.0, 0.1), DOWN, 0.0, NEUTRAL_Q)
    assert goals
    iterations = world.work.total().ik_iterations - before
    assert iterations > 0
    robot = Charges()
    charge_planning(robot, world)
    assert robot.seconds(Thought.IK) == pytest.approx(iterations / IK_ITERATIONS_PER_S)


def test_perception_is_charged_at_its_stated_latency():
    robot = Charges()
    charge_perception(robot, Thought.DETECTION)
    charge_perception(robot, Thought.MARKER, calls=3)
    assert robot.seconds(Thought.DETECTION) == LATENCY_S[Thought.DETECTION]
    assert robot.seconds(Thought.MARKER) == pytest.approx(3 * LATENCY_S[Thought.MARKER])
    assert set(LATENCY_S) == set(Thought) - {Thought.PLANNING, Thought.IK}
