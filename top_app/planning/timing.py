"""Time a planned path with ruckig: jerk-limited, at the HSR's joint speed limits.

The community ruckig build cannot do intermediate waypoints offline, and a blended corner
would leave the straight joint-space segments the collision checker verified. So each segment
is its own state-to-state motion from rest to rest, and the segments are chained. ruckig's
``Synchronization.Phase`` falls back to time synchronisation whenever scaling the slowest
joint's profile would break another joint's acceleration or jerk limit (it does for a base
plus arm move: 1 cm off the line), so the segment is timed as one coordinate instead: the
fraction s of the segment travelled, with the tightest of the joints' limits divided by their
displacements. Every joint then moves in phase, exactly on the line, within its own limits.
ruckig does not enforce position limits: the extrema are checked here.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory

from top_app.planning.robot_model import ACCELERATION, Limits
from top_app.robot.description import MOVING
from top_app.robot.types import JointTrajectory

N = len(MOVING)
JERK_PER_ACCELERATION = 10.0  # max jerk = this x max acceleration (1/s)
SAMPLE_HZ = 50.0


class TimingError(ValueError):
    """The path cannot be timed (ruckig failed, or it leaves the joint limits)."""


class Segment:
    """One timed straight segment from ``a`` to ``b`` (moving joints): ``at(t)``."""

    def __init__(self, a: np.ndarray, b: np.ndarray, traj: Trajectory) -> None:
        self.a, self.b, self.traj = a, b, traj
        self.duration = float(traj.duration)

    def at(self, t: float) -> np.ndarray:
        s = self.traj.at_time(min(max(t, 0.0), self.duration))[0][0]
        return self.a + (self.b - self.a) * s


def _segment(
    a: np.ndarray, b: np.ndarray, v_max: np.ndarray, a_max: np.ndarray, j_max: np.ndarray
) -> Segment:
    """A rest-to-rest ruckig profile of the path fraction s from 0 to 1 along ``a`` -> ``b``."""
    d = np.abs(b - a)
    moving = d > 1e-12
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [1.0], [0.0], [0.0]
    inp.max_velocity = [float(np.min(v_max[moving] / d[moving]))]
    inp.max_acceleration = [float(np.min(a_max[moving] / d[moving]))]
    inp.max_jerk = [float(np.min(j_max[moving] / d[moving]))]
    inp.synchronization = Synchronization.Phase  # one coordinate: every joint in phase
    traj = Trajectory(1)
    result = Ruckig(1).calculate(inp, traj)
    if result not in (Result.Working, Result.Finished):
        raise TimingError(f"ruckig failed on a segment: {result}")
    ext = traj.position_extrema[0]
    if ext.min < -1e-9 or ext.max > 1.0 + 1e-9:
        raise TimingError("ruckig overshot a segment")
    return Segment(a, b, traj)


def time_segments(
    path: Sequence[np.ndarray],
    limits: Limits,
    speed_scale: float = 1.0,
    acceleration: np.ndarray | None = None,
) -> list[Segment]:
    """Timed segments of the moving joints, one per path segment (zero-length skipped).

    ``path`` holds full configurations (CONTROLLED order) or moving-joint vectors (8,);
    ``limits`` are the world's (CONTROLLED order). ``speed_scale`` in (0, 1] slows the whole
    motion down (a stretch in time). Raises :class:`TimingError` if a waypoint is beyond the
    joint limits (on a straight segment the extrema are its ends).
    """
    if not 0.0 < speed_scale <= 1.0:
        raise ValueError("speed_scale must be in (0, 1]")
    moving = limits.subset(MOVING)
    # a pure stretch in time: velocity x s, acceleration x s^2, jerk x s^3
    a_full = ACCELERATION if acceleration is None else np.asarray(acceleration, dtype=float)
    v_max = moving.velocity * speed_scale
    a_max = a_full * speed_scale**2
    j_max = a_full * JERK_PER_ACCELERATION * speed_scale**3
    points = [np.asarray(q, dtype=float)[:N] for q in path]
    for q in points:
        bad = moving.violations(q, tol=1e-6)
        if bad:
            raise TimingError(f"{', '.join(bad)} beyond the joint limits on the path")
    return [
        _segment(a, b, v_max, a_max, j_max)
        for a, b in itertools.pairwise(points)
        if np.max(np.abs(b - a)) >= 1e-9
    ]


def time_path(
    path: Sequence[np.ndarray],
    limits: Limits,
    *,
    speed_scale: float = 1.0,
    sample_hz: float = SAMPLE_HZ,
    acceleration: np.ndarray | None = None,
) -> JointTrajectory:
    """The path as a :class:`JointTrajectory` of the moving joints (CONTROLLED order), sampled
    at ``sample_hz`` and at every waypoint, so it passes through each one exactly. The options
    are keywords: a speed scale passed where the sample rate stood sampled turns and drives
    once a second, and the straight line between samples started them with a jump to full
    speed (a turn with a box hanging 4 cm under the cup tore it off)."""
    if len(path) == 0:
        raise TimingError("an empty path")
    segments = time_segments(path, limits, speed_scale, acceleration)
    start = np.asarray(path[0], dtype=float)[:N]
    times, positions = [0.0], [start]
    t0 = 0.0
    dt = 1.0 / sample_hz
    for traj in segments:
        duration = traj.duration
        local = np.arange(dt, duration, dt)
        local = local[duration - local > 0.2 * dt]  # no sliver before the waypoint
        for t in local:
            times.append(t0 + float(t))
            positions.append(traj.at(float(t)))
        times.append(t0 + duration)
        positions.append(traj.b.copy())  # the waypoint itself, exactly
        t0 += duration
    if len(times) == 1:  # nothing moves: hold for one sample
        times.append(dt)
        positions.append(start)
    return JointTrajectory(MOVING, np.array(times), np.array(positions))


def resumed(
    trajectory: JointTrajectory, stopped_at: float, q_now: np.ndarray, ramp_s: float = 0.5
) -> JointTrajectory | None:
    """The rest of ``trajectory`` after ``stopped_at`` seconds, from ``q_now`` (where a
    controller fault left the joints, at rest): the same path at the same speeds, ramped up
    from rest over ``ramp_s`` (a jump to full speed would jerk a held object off the cup).
    None when nothing is left. Original time ``u`` after the stop maps to ``sqrt(2 R u)``
    while ``u < R/2`` and to ``u + R/2`` after: speed grows linearly over ``R``."""
    after = trajectory.times > stopped_at + 1e-6
    if not after.any():
        return None
    u = trajectory.times[after] - stopped_at
    half = ramp_s / 2
    warped = np.where(u < half, np.sqrt(2 * ramp_s * u), u + half)
    start = np.asarray(q_now, dtype=float)[: len(trajectory.joint_names)]
    positions = np.vstack([start, trajectory.positions[after]])
    return JointTrajectory(trajectory.joint_names, np.concatenate([[0.0], warped]), positions)
