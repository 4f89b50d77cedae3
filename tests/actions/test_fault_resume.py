"""After a controller fault the rest of the trajectory is followed from where the joints
stopped: the same positions, from rest, the speed ramped up to the original's."""

from __future__ import annotations

import numpy as np
import pytest

from top_app.planning.timing import resumed
from top_app.robot.types import JointTrajectory

NAMES = ("a", "b")


def line(duration: float = 4.0, hz: float = 50.0) -> JointTrajectory:
    times = np.arange(0.0, duration + 1e-9, 1.0 / hz)
    return JointTrajectory(NAMES, times, np.column_stack([times * 0.1, -times * 0.2]))


def test_the_rest_starts_where_the_joints_stopped_and_ends_where_the_original_did() -> None:
    original = line()
    stopped = original.sample(1.5) + np.array([0.001, 0.0])  # a hair off the path
    rest = resumed(original, 1.5, stopped)
    assert rest is not None
    assert np.allclose(rest.positions[0], stopped)
    assert np.allclose(rest.positions[-1], original.positions[-1])
    assert rest.duration > original.duration - 1.5  # never faster than the original


def test_it_starts_from_rest_and_reaches_the_original_speed() -> None:
    original, ramp = line(), 0.5
    rest = resumed(original, 1.0, original.sample(1.0), ramp_s=ramp)
    assert rest is not None
    speed = np.abs(np.diff(rest.positions[:, 0]) / np.diff(rest.times))
    assert speed[1] < 0.5 * 0.1  # slow at first (the first step is the jump onto the path)
    late = rest.times[1:] > ramp + 0.05
    assert np.allclose(speed[late], 0.1, rtol=0.02)  # then the original's 0.1 rad/s
    assert rest.duration == pytest.approx(original.duration - 1.0 + ramp / 2, abs=1e-6)


def test_nothing_is_left_after_the_end() -> None:
    original = line()
    assert resumed(original, original.duration, original.positions[-1]) is None
