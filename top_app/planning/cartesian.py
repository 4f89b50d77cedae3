"""Straight-line moves of the suction cup: descend onto an object, lift, back off.

A pick's last centimetres must be a straight line along the cup axis, or the rim slides over
the card and pushes it away (as the thesis's hand did). The line is followed as a dense chain
of IK solutions, each from the previous one, in small steps, the cup's orientation held; every
step is checked for collisions (the caller names what the cup may touch, e.g. the table and
the target, in ``ignore``), and joint jumps are refused. The result is a joint trajectory at a
given cup speed with a gentle ramp, slowed wherever a joint would exceed its speed limit.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import CupJacobian, cup_pose, solve_dls
from top_app.planning.robot_model import YAW, Limits, weighted_distance
from top_app.robot.description import MOVING
from top_app.robot.types import JointTrajectory

N = len(MOVING)
ARM_LIFT = MOVING.index("arm_lift_joint")
STEP = 0.005  # m of cup travel between IK solutions
MAX_JUMP = 0.05  # weighted joint distance allowed per step (a 5 mm step needs about 5 mm)


class CartesianFailure(StrEnum):
    """Why a straight cup move stopped short; ``NONE`` ("") when it went the whole way."""

    NONE = ""
    IK_FAILED = "ik_failed"
    JUMP = "jump"  # the next IK solution jumps too far in joint space from the last
    COLLISION = "collision"


@dataclass(frozen=True)
class CartesianResult:
    """A straight cup move: ``configurations`` (full, CONTROLLED order) and their timing.

    ``fraction`` of the distance was reached; when ``ok`` is False the trajectory covers that
    fraction only (None if not even one step), and ``reason`` is ik_failed, jump or collision.
    """

    ok: bool
    trajectory: JointTrajectory | None
    configurations: list[np.ndarray] = field(default_factory=list)
    fraction: float = 0.0
    reason: CartesianFailure = CartesianFailure.NONE
    details: tuple[str, ...] = ()


def _times(
    s: np.ndarray, qs: list[np.ndarray], limits: Limits, speed: float, acceleration: float
) -> np.ndarray:
    """Times at cup arc lengths ``s``: a trapezoidal speed profile, stretched where a joint
    would exceed its speed limit between two configurations."""
    total = float(s[-1])
    ramp = speed**2 / acceleration  # distance to speed up and slow down together
    if total < ramp:
        v_peak = math.sqrt(total * acceleration)
        t_acc, t_total = v_peak / acceleration, 2 * v_peak / acceleration
    else:
        v_peak = speed
        t_acc = speed / acceleration
        t_total = 2 * t_acc + (total - ramp) / speed

    def t_of(x: float) -> float:
        d_acc = 0.5 * acceleration * t_acc**2
        if x <= d_acc:
            return math.sqrt(2 * x / acceleration)
        if x >= total - d_acc:
            return t_total - math.sqrt(max(2 * (total - x) / acceleration, 0.0))
        return t_acc + (x - d_acc) / v_peak

    nominal = np.array([t_of(float(x)) for x in s])
    vel = limits.velocity[:N]
    times = [0.0]
    for k in range(1, len(s)):
        dq = np.abs(qs[k][:N] - qs[k - 1][:N])
        dt = max(nominal[k] - nominal[k - 1], float(np.max(dq / vel)), 1e-4)
        times.append(times[-1] + dt)
    return np.array(times)


def move_cup(
    world: CollisionWorld,
    q_start: Sequence[float] | np.ndarray,
    direction: Sequence[float],
    distance: float,
    *,
    step: float = STEP,
    **kwargs,
) -> CartesianResult:
    """Move the cup ``distance`` metres along the map-frame ``direction`` in a straight line,
    its orientation fixed, from ``q_start`` (full configuration). Keywords: ``speed`` and
    ``acceleration`` (m/s, m/s^2), ``ignore``, ``check_collisions``, and ``move_base=False``,
    which keeps the base still (then only moves the arm can make exactly are possible, e.g.
    vertical ones)."""
    q_start = np.asarray(q_start, dtype=float)
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    start = cup_pose(world, q_start)
    rotation = start.rotation.as_matrix()
    n = max(1, math.ceil(abs(distance) / step))
    targets = [(start.position + d * (distance * k / n), rotation) for k in range(1, n + 1)]
    return _follow(world, q_start, targets, abs(distance), **kwargs)


def tip_cup(
    world: CollisionWorld,
    q_start: Sequence[float] | np.ndarray,
    pivot: Sequence[float],
    axis: Sequence[float],
    angle: float,
    *,
    step: float = STEP,
    **kwargs,
) -> CartesianResult:
    """Turn the cup by ``angle`` (rad) about the map-frame line through ``pivot`` along
    ``axis``, as if it were fixed to a body turning about that line (what it holds tips over
    an edge there), from ``q_start``. Keywords as for :func:`move_cup`."""
    q_start = np.asarray(q_start, dtype=float)
    start = cup_pose(world, q_start)
    pivot = np.asarray(pivot, dtype=float)
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    arm = start.position - pivot
    length = abs(angle) * float(np.linalg.norm(arm - (arm @ u) * u))
    n = max(1, math.ceil(length / step))
    targets = []
    for k in range(1, n + 1):
        turn = Rotation.from_rotvec(u * angle * k / n)
        position = pivot + turn.apply(arm)
        targets.append((position, (turn * start.rotation).as_matrix()))
    return _follow(world, q_start, targets, length, **kwargs)


def _follow(
    world: CollisionWorld,
    q_start: np.ndarray,
    targets: list[tuple[np.ndarray, np.ndarray]],
    length: float,
    *,
    speed: float = 0.05,
    acceleration: float = 0.25,
    ignore: Collection[str] = (),
    check_collisions: bool = True,
    move_base: bool = True,
) -> CartesianResult:
    """The cup through ``targets`` (position, rotation matrix), ``length`` metres of cup
    travel in all, as a chain of IK solutions each from the previous one."""
    head = q_start[N:].copy()
    kin = CupJacobian(world, head)
    lim = world.limits
    lower, upper = lim.lower[:N].copy(), lim.upper[:N].copy()
    x0 = q_start[:N]
    lower[YAW], upper[YAW] = x0[YAW] - math.pi, x0[YAW] + math.pi
    if not move_base:
        lower[:3], upper[:3] = x0[:3], x0[:3]
    else:
        lower[:2], upper[:2] = x0[:2] - 0.5, x0[:2] + 0.5
    n = len(targets)
    qs = [q_start.copy()]
    reason, details = CartesianFailure.NONE, ()
    if check_collisions:
        bad = world.collisions(q_start, ignore)
        if bad:
            return CartesianResult(False, None, qs, 0.0, CartesianFailure.COLLISION, tuple(bad))
    x = x0.copy()
    for position, rotation in targets:
        nxt = solve_dls(kin, x, position, rotation, lower, upper, 30, 2e-4, 1e-3)
        if nxt is None:
            reason = CartesianFailure.IK_FAILED
            break
        if weighted_distance(nxt, x) > MAX_JUMP:
            reason = CartesianFailure.JUMP
            break
        q = kin.full(nxt)
        if check_collisions and world.in_collision(q, ignore):
            reason, details = CartesianFailure.COLLISION, tuple(world.collisions(q, ignore))
            break
        x = nxt
        qs.append(q)
    return _result(qs, n, length, lim, (speed, acceleration), reason, details)


def _result(
    qs: list[np.ndarray],
    n: int,
    length: float,
    lim: Limits,
    profile: tuple[float, float],
    reason: CartesianFailure = CartesianFailure.NONE,
    details: tuple[str, ...] = (),
) -> CartesianResult:
    """The move through ``qs``, the first ``len(qs) - 1`` of ``n`` even steps over ``length``
    m of cup travel, timed with ``profile`` (speed, acceleration)."""
    trajectory = None
    if len(qs) > 1:
        s = length * np.arange(len(qs)) / n
        times = _times(s, qs, lim, *profile)
        trajectory = JointTrajectory(MOVING, times, np.array([q[:N] for q in qs]))
    ok = reason is CartesianFailure.NONE
    return CartesianResult(ok, trajectory, qs, (len(qs) - 1) / n, reason, details)


def move_along_axis(
    world: CollisionWorld, q_start: Sequence[float] | np.ndarray, distance: float, **kwargs
) -> CartesianResult:
    """Move the cup along its own axis: positive ``distance`` goes out of the cup (descend
    onto a surface), negative backs off. Keywords as for :func:`move_cup`."""
    axis = cup_pose(world, q_start).rotation.as_matrix()[:, 2]
    return move_cup(world, q_start, axis, distance, **kwargs)


def descend(
    world: CollisionWorld, q_start: Sequence[float] | np.ndarray, distance: float, **kwargs
) -> CartesianResult:
    """Approach along the cup axis by ``distance`` m (the pick's and the lay-down's last part)."""
    return move_along_axis(world, q_start, abs(distance), **kwargs)


def back_off(
    world: CollisionWorld, q_start: Sequence[float] | np.ndarray, distance: float, **kwargs
) -> CartesianResult:
    """Retreat against the cup axis by ``distance`` m."""
    return move_along_axis(world, q_start, -abs(distance), **kwargs)


def lift(
    world: CollisionWorld, q_start: Sequence[float] | np.ndarray, height: float, **kwargs
) -> CartesianResult:
    """Raise the cup straight up (map z) by ``height`` m, orientation held. Where the chain of
    IK steps fails, the arm's lift joint alone makes the move: it is vertical, so it raises
    the cup exactly (the damped steps share the rise with the arm's flex and the wrist, and
    over 5 cm drove the wrist's roll into its limit: a workpiece on the floor of a bin on a
    0.41 m bench had no pick that could be lifted, fresh seed 103's random bin_d try 1)."""
    result = move_cup(world, q_start, (0.0, 0.0, 1.0), abs(height), **kwargs)
    if result.ok or result.reason is not CartesianFailure.IK_FAILED:
        return result
    by_lift = by_arm_lift(world, np.asarray(q_start, float), abs(height), **kwargs)
    return by_lift if by_lift.ok else result


def by_arm_lift(
    world: CollisionWorld, q_start: np.ndarray, height: float, **kwargs
) -> CartesianResult:
    """``height`` m up (down where negative) by the arm's lift joint alone, every other joint
    still: an exactly vertical move of the whole hand. The keywords are :func:`move_cup`'s
    (``move_base`` is moot: the base does not move)."""
    lim = world.limits
    ignore, check = kwargs.get("ignore", ()), kwargs.get("check_collisions", True)
    profile = (kwargs.get("speed", 0.05), kwargs.get("acceleration", 0.25))
    if not lim.lower[ARM_LIFT] - 1e-9 <= q_start[ARM_LIFT] + height <= lim.upper[ARM_LIFT] + 1e-9:
        return CartesianResult(False, None, [q_start.copy()], 0.0, CartesianFailure.IK_FAILED)
    n = max(1, math.ceil(abs(height) / kwargs.get("step", STEP)))
    qs = [q_start.copy()]
    for k in range(1, n + 1):
        q = q_start.copy()
        q[ARM_LIFT] += height * k / n
        if check and world.in_collision(q, ignore):
            bad = tuple(world.collisions(q, ignore))
            return _result(qs, n, abs(height), lim, profile, CartesianFailure.COLLISION, bad)
        qs.append(q)
    return _result(qs, n, abs(height), lim, profile)
