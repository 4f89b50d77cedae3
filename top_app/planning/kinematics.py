"""Forward kinematics of the suction cup and whole-body inverse kinematics for a cup pose.

TOP plans for ``suction_cup_link`` itself (the thesis planned for the gripper centre and had to
offset the goal by hand). The cup's +z points out of the cup: a pick asks for it along the
surface's inward normal, e.g. (0, 0, -1) onto a level table. Rotation about the axis aligns
the hand's long side (the cup frame's y, along which the palm is 8 cm and the cup sits at one
end) with the object's long side.

IK is damped least squares on pybullet's Jacobian over the base (x, y, yaw) and the five arm
joints, head held, from several base placements around the target: solutions differ in where
the robot stands, and the caller gets the collision-free ones nearest its current pose first.
Everything is deterministic: the seeds are a fixed pattern (plus seeded random ones).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence

import numpy as np
import pybullet as p

from top_app.planning.collision import CollisionWorld
from top_app.planning.robot_model import YAW, weighted_distance, wrap_near
from top_app.robot.description import CONTROLLED, CUP_LINK, MOVING
from top_app.robot.types import Pose

N_MOVING = len(MOVING)
_ARM = slice(3, N_MOVING)
#: the pick pose (arm and wrist flex -pi/2): the cup is this far left of the base's axis, and
#: this high at arm lift 0
_CUP_LEFT, _CUP_Z0 = 0.049, 0.1448
_ARM_LENGTH = 0.345  # arm flex to wrist flex: raising the arm by theta lifts the hand by L sin
#: how readily each joint moves in the IK step (the base moves less than the arm)
_MOBILITY = np.array([0.3, 0.3, 0.3, 1.0, 1.0, 1.0, 1.0, 1.0])


def cup_pose(world: CollisionWorld, q: Sequence[float] | np.ndarray) -> Pose:
    """The suction cup frame in the map frame at configuration ``q`` (CONTROLLED order)."""
    world.set_configuration(q)
    pos, quat = world.link_pose(CUP_LINK)
    return Pose(pos, quat)


def cup_axis(world: CollisionWorld, q: Sequence[float] | np.ndarray) -> np.ndarray:
    """Unit vector out of the cup (its +z) in the map frame at ``q``."""
    return cup_pose(world, q).rotation.as_matrix()[:, 2]


def target_rotation(axis: Sequence[float], yaw_of_long_side: float) -> np.ndarray:
    """Rotation matrix of the cup frame: z along ``axis``, y (the hand's long side) along the
    map-frame direction ``yaw_of_long_side`` projected perpendicular to the axis."""
    z = np.asarray(axis, dtype=float)
    z = z / np.linalg.norm(z)
    d = np.array([math.cos(yaw_of_long_side), math.sin(yaw_of_long_side), 0.0])
    y = d - (d @ z) * z
    if np.linalg.norm(y) < 1e-6:  # long side along the axis: any perpendicular
        y = np.cross(z, [0.0, 0.0, 1.0] if abs(z[2]) < 0.9 else [1.0, 0.0, 0.0])
    y /= np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


def _rotation_error(r: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Rotation vector (map frame) that turns ``r`` into ``target``."""
    m = target @ r.T
    cos = np.clip((np.trace(m) - 1.0) / 2.0, -1.0, 1.0)
    angle = math.acos(cos)
    v = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    s = np.linalg.norm(v)
    if s < 1e-9:
        if angle < 1e-6:
            return np.zeros(3)
        # half a turn: the axis is the eigenvector of m with eigenvalue 1
        w, vecs = np.linalg.eigh((m + m.T) / 2)
        return vecs[:, int(np.argmax(w))] * angle
    return v / s * angle


class CupJacobian:
    """Cup pose and Jacobian over the 8 moving joints from pybullet, at one configuration."""

    def __init__(self, world: CollisionWorld, head: np.ndarray) -> None:
        self.world = world
        self.head = head
        self.client, self.robot, self.cup = world.client, world.robot, world.cup_link

    def full(self, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x, self.head])

    def __call__(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self.world.work.ik_iterations += 1  # one iteration: this Jacobian and its step
        self.world.set_configuration(self.full(x))
        state = p.getLinkState(self.robot, self.cup, physicsClientId=self.client)
        pos = np.array(state[4])
        rot = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        # pybullet's movable-joint order: x, y, yaw, lift, flex, roll, wrist flex, wrist roll,
        # torso, head pan, head tilt (torso does not move the cup)
        dofs = [*x.tolist(), 0.5 * float(x[3]), *self.head.tolist()]
        zero = [0.0] * len(dofs)
        lin, ang = p.calculateJacobian(
            self.robot, self.cup, [0.0, 0.0, 0.0], dofs, zero, zero, physicsClientId=self.client
        )
        jac = np.vstack([np.array(lin)[:, :N_MOVING], np.array(ang)[:, :N_MOVING]])
        return pos, rot, jac


def solve_dls(
    kin: CupJacobian,
    x0: np.ndarray,
    position: np.ndarray,
    rotation: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    iterations: int,
    pos_tol: float,
    rot_tol: float,
) -> np.ndarray | None:
    """Damped least squares from ``x0``; the moving joints, or None if it did not converge."""
    x = np.clip(x0, lower, upper)
    damping = 0.02
    last = math.inf
    for k in range(iterations):
        pos, rot, jac = kin(x)
        err = np.concatenate([position - pos, _rotation_error(rot, rotation)])
        if np.linalg.norm(err[:3]) < pos_tol and np.linalg.norm(err[3:]) < rot_tol:
            return x
        if k % 10 == 9:  # stalled (out of reach, or stuck at a limit): give up early
            size = float(np.linalg.norm(err[:3]) + 0.2 * np.linalg.norm(err[3:]))
            if size > 0.7 * last:
                return None
            last = size
        # weighted DLS: dx = M J^T (J M J^T + l^2 I)^-1 e, steps capped
        jm = jac * _MOBILITY
        dx = jm.T @ np.linalg.solve(jm @ jac.T + damping**2 * np.eye(6), err)
        scale = max(1.0, float(np.max(np.abs(dx) / np.array([0.1, 0.1, 0.3] + [0.2] * 5))))
        x = np.clip(x + dx / scale, lower, upper)
    return None


def _seeds(
    kin: CupJacobian,
    position: np.ndarray,
    rotation: np.ndarray,
    x_seed: np.ndarray,
    radii: Sequence[float],
    angles_deg: Sequence[float],
    n_random: int,
    rng: np.random.Generator,
    lift_max: float,
) -> list[np.ndarray]:
    """Start configurations: the current one, then the base on circles around the target,
    facing it, the arm in the pick pose (cup down) at the target's height, the wrist roll
    turning the hand's long side towards the wanted one. Above what the lift reaches (a
    pre-grasp over a kitchen counter) the arm is raised and the wrist bent back so the cup
    still points down: from the lift at its limit, the step would stall on it."""
    lift = position[2] - _CUP_Z0
    raised = math.asin(min(1.0, max(0.0, lift - lift_max) / _ARM_LENGTH))
    here = position[:2] - x_seed[:2]
    toward = math.atan2(here[1], here[0]) if np.linalg.norm(here) > 1e-6 else float(x_seed[YAW])
    seeds = [x_seed.copy()]
    pattern = [(r, a) for a in angles_deg for r in radii]
    pattern += [
        (rng.uniform(min(radii), max(radii)), rng.uniform(-180.0, 180.0)) for _ in range(n_random)
    ]
    for r, a in pattern:
        yaw = toward + math.radians(a)
        fwd = np.array([math.cos(yaw), math.sin(yaw)])
        left = np.array([-fwd[1], fwd[0]])
        base = position[:2] - r * fwd - _CUP_LEFT * left
        x = np.zeros(N_MOVING)
        x[:3] = base[0], base[1], wrap_near(yaw, float(x_seed[YAW]))
        x[3] = min(lift, lift_max)
        x[4], x[6] = -math.pi / 2 + raised, -math.pi / 2 - raised
        _, rot, _ = kin(x)
        # the wrist roll turns the hand about the cup axis: the signed angle from its long
        # side now to the wanted one, about that axis
        z, y_now, y_want = rot[:, 2], rot[:, 1], rotation[:, 1]
        x[7] = wrap_near(math.atan2(np.cross(y_now, y_want) @ z, y_now @ y_want), 0.8)
        seeds.append(x)
    return seeds


def solve_cup_pose(
    world: CollisionWorld,
    position: Sequence[float],
    axis: Sequence[float],
    yaw_of_long_side: float,
    q_seed: Sequence[float] | np.ndarray,
    *,
    symmetric: bool = True,
    max_solutions: int = 6,
    max_base_travel: float = 1.5,
    radii: Sequence[float] = (0.45, 0.6, 0.75),
    angles_deg: Sequence[float] = (0.0, -30.0, 30.0, -60.0, 60.0, 90.0, -90.0),
    n_random: int = 6,
    seed: int = 0,
    ignore: Collection[str] = (),
    check_collisions: bool = True,
    iterations: int = 60,
    pos_tol: float = 5e-4,
    rot_tol: float = 2e-3,
) -> list[np.ndarray]:
    """Whole-body configurations (CONTROLLED order, head as in ``q_seed``) that put the cup at
    ``position`` with its +z along ``axis`` and the hand's long side along
    ``yaw_of_long_side``, within joint limits and (unless ``check_collisions`` is False)
    collision-free in ``world`` (``ignore`` names obstacles to leave out). Sorted by weighted
    joint distance from ``q_seed``; empty when the pose is out of reach.

    ``symmetric`` also tries the hand turned by pi (same for a card); the base moves at most
    ``max_base_travel`` metres from where it stands. Tolerances: ``pos_tol`` m, ``rot_tol``
    rad (well inside 2 mm and 1 degree).
    """
    q_seed = np.asarray(q_seed, dtype=float)
    if q_seed.shape != (len(CONTROLLED),):
        raise ValueError(f"q_seed must have {len(CONTROLLED)} values")
    position = np.asarray(position, dtype=float)
    x_seed, head = q_seed[:N_MOVING].copy(), q_seed[N_MOVING:].copy()
    lim = world.limits
    lower, upper = lim.lower[:N_MOVING].copy(), lim.upper[:N_MOVING].copy()
    lower[:2] = np.maximum(lower[:2], x_seed[:2] - max_base_travel)
    upper[:2] = np.minimum(upper[:2], x_seed[:2] + max_base_travel)
    lower[YAW], upper[YAW] = x_seed[YAW] - 2 * math.pi, x_seed[YAW] + 2 * math.pi
    if np.linalg.norm(position[:2] - x_seed[:2]) > max_base_travel + 1.2:
        return []  # farther than the arm reaches from anywhere the base may go
    kin = CupJacobian(world, head)
    rng = np.random.default_rng(seed)
    yaws = [yaw_of_long_side, yaw_of_long_side + math.pi] if symmetric else [yaw_of_long_side]
    targets = [target_rotation(axis, y) for y in yaws]
    found: list[np.ndarray] = []
    seed_lists = [
        _seeds(kin, position, r, x_seed, radii, angles_deg, n_random, rng, float(upper[3]))
        for r in targets
    ]
    for k in range(max(len(s) for s in seed_lists)):  # alternate the two hand yaws
        for rotation, seeds in zip(targets, seed_lists, strict=True):
            if k >= len(seeds) or len(found) >= max_solutions:
                continue
            x = solve_dls(
                kin, seeds[k], position, rotation, lower, upper, iterations, pos_tol, rot_tol
            )
            if x is None:
                continue
            x[YAW] = wrap_near(float(x[YAW]), float(x_seed[YAW]))
            x[_ARM] = np.clip(x[_ARM], lower[_ARM], upper[_ARM])
            if np.linalg.norm(x[:2] - x_seed[:2]) > max_base_travel:
                continue
            if any(weighted_distance(x, f) < 0.05 for f in found):
                continue
            q = kin.full(x)
            if check_collisions and world.in_collision(q, ignore):
                continue
            found.append(x)
    found.sort(key=lambda x: weighted_distance(x, x_seed))
    return [kin.full(x) for x in found]


def pose_error(
    world: CollisionWorld, q: np.ndarray, position: Sequence[float], axis: Sequence[float]
) -> tuple[float, float]:
    """(position error in m, axis error in degrees) of the cup at ``q``: for checks."""
    pose = cup_pose(world, q)
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    z = pose.rotation.as_matrix()[:, 2]
    angle = math.degrees(math.acos(float(np.clip(z @ a, -1.0, 1.0))))
    return float(np.linalg.norm(pose.position - np.asarray(position, dtype=float))), angle
