"""The simulated robot stands still while its software thinks, for the charged time in whole
physics steps; hardware, whose clock runs on its own, passes no extra time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from top_app.engine.clock import ManualClock
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought


def test_the_robot_holds_still_for_the_charged_time(world):
    robot = world([]).robot
    robot.wait(0.5)  # at rest first
    q0, t0 = robot.joint_state().positions.copy(), robot.now()
    passed = robot.think(Thought.PLANNING, 0.3)
    steps = math.ceil(0.3 * robot.sim.physics_hz - 1e-9)
    assert passed == pytest.approx(steps * robot.sim.dt)
    assert robot.now() - t0 == pytest.approx(passed)
    assert np.abs(robot.joint_state().positions - q0).max() < 1e-3
    assert robot.thinking.total_s == pytest.approx(passed)
    assert robot.thinking.by_kind == {Thought.PLANNING: pytest.approx(passed)}
    assert robot.think(Thought.DETECTION, 0.0) == 0.0 and robot.now() - t0 == pytest.approx(passed)
    with pytest.raises(ValueError):
        robot.think(Thought.DETECTION, -0.1)


def _hardware() -> Robot:
    """A robot whose clock runs on its own: the interface's default thinking."""
    clock = ManualClock()
    methods = {name: lambda *a, **k: None for name in Robot.__abstractmethods__}
    methods["clock"] = property(lambda self: clock)
    return type("Hardware", (Robot,), methods)()


def test_on_hardware_thinking_is_logged_and_passes_no_extra_time():
    robot = _hardware()
    t0 = robot.now()
    assert robot.think(Thought.DETECTION, 0.036) == 0.036
    assert robot.now() == t0
    assert robot.thinking.total_s == 0.036 and robot.thinking.calls == {Thought.DETECTION: 1}
