"""ruckig timing of a path: speed limits, through every waypoint, on the straight segments."""

from __future__ import annotations

import numpy as np
import pytest
from planning_scenes import NEUTRAL_Q

from top_app.planning.collision import CollisionWorld
from top_app.planning.timing import SAMPLE_HZ, TimingError, time_path, time_segments
from top_app.robot.description import MOVING


@pytest.fixture(scope="module")
def limits():
    with CollisionWorld() as w:
        yield w.limits


def waypoints() -> list[np.ndarray]:
    a = NEUTRAL_Q.copy()
    b = a.copy()
    b[[0, 1, 2, 3, 4]] = 0.3, -0.1, 0.4, 0.5, -1.2  # base and arm together
    c = b.copy()
    c[[3, 6, 7]] = 0.35, -1.9, 1.0
    return [a, b, c]


def test_the_trajectory_respects_the_speed_limits_and_passes_the_waypoints(limits):
    path = waypoints()
    traj = time_path(path, limits)
    assert traj.joint_names == MOVING
    assert traj.times[0] == 0.0 and np.all(np.diff(traj.times) > 0)
    v = np.diff(traj.positions, axis=0) / np.diff(traj.times)[:, None]
    v_max = limits.subset(MOVING).velocity
    assert np.all(np.abs(v) <= v_max * (1 + 1e-6))
    assert np.abs(v).max(axis=0)[3] > 0.9 * v_max[3]  # the arm lift, the slowest, runs at its limit
    for q in path:  # every waypoint is a sample, exactly
        assert np.min(np.abs(traj.positions - q[:8]).max(axis=1)) < 1e-9
    assert np.allclose(traj.positions[0], path[0][:8]) and np.allclose(
        traj.positions[-1], path[-1][:8]
    )
    # phase synchronisation: each sample lies on its segment's straight line
    a, b = path[0][:8], path[1][:8]
    d = (b - a) / np.linalg.norm(b - a)
    first = traj.positions[traj.positions[:, 4] > -1.2 + 1e-9]  # before reaching b
    rel = first - a
    off_line = rel - np.outer(rel @ d, d)
    assert np.abs(off_line).max() < 1e-6


def test_one_segment_per_pair_of_waypoints(limits):
    """Speed is measured by `top bench`; here only that a path becomes chained segments."""
    assert len(time_segments(waypoints(), limits)) == 2


def test_limits_and_degenerate_paths(limits):
    bad = waypoints()[:2]
    bad[1] = bad[1].copy()
    bad[1][4] = -3.0  # arm flex beyond -2.62
    with pytest.raises(TimingError):
        time_path(bad, limits)
    still = time_path([NEUTRAL_Q, NEUTRAL_Q.copy()], limits)
    assert np.allclose(still.positions, NEUTRAL_Q[:8])
    slow = time_path(waypoints(), limits, speed_scale=0.5)
    assert slow.duration > 1.8 * time_path(waypoints(), limits).duration


def test_a_slowed_turn_is_sampled_finely_and_starts_from_rest(limits):
    """The options are keywords: a speed scale passed where the sample rate stood sampled a
    base turn once a second, and the line between samples jumped to full speed at once."""
    a = NEUTRAL_Q.copy()
    b = a.copy()
    b[2] += 1.0  # the base turns a radian on the spot
    with pytest.raises(TypeError):
        time_path([a, b], limits, 0.5)
    turn = time_path([a, b], limits, speed_scale=0.5)
    assert np.diff(turn.times).max() <= 1 / SAMPLE_HZ + 1e-9
    first = (turn.positions[1, 2] - turn.positions[0, 2]) / (turn.times[1] - turn.times[0])
    assert abs(first) < 0.01  # rad/s over the first sample: the turn ramps up from rest
