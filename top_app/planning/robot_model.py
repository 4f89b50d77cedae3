"""What the planner knows of the robot: the description's joints and links, joint limits
from the URDF, and the metric and accelerations of its joint space.

The names (joints, links, the cup, the neutral pose) are :mod:`top_app.robot.description`'s;
the pybullet load flags are the simulator's (a test checks they agree with
``top_app.sim.robot_body``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pybullet as p

from top_app.robot.description import BASE_YAW, CONTROLLED, MOVING

LOAD_FLAGS = p.URDF_USE_SELF_COLLISION | p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER
MOVING_IDX = np.arange(len(MOVING))  # the moving joints lead CONTROLLED
HEAD_IDX = np.arange(len(MOVING), len(CONTROLLED))
YAW = CONTROLLED.index(BASE_YAW)

#: joint-space metric weights, roughly the lever arm (m per unit) of each joint at the hand:
#: a weighted distance of 1 cm moves no point of the robot much more than about 1 cm
WEIGHTS = np.array([1.0, 1.0, 0.8, 1.0, 0.6, 0.25, 0.25, 0.1])
#: acceleration limits chosen for the model (m/s^2 or rad/s^2): smooth, well under the motors'
ACCELERATION = np.array([1.0, 1.0, 2.0, 1.0, 2.0, 2.0, 2.0, 2.0])


@dataclass(frozen=True)
class Limits:
    """Position and speed limits of joints, as arrays in one joint order."""

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    continuous: np.ndarray  # bool: no position limit (the base yaw)

    def within(self, q: np.ndarray, tol: float = 1e-9) -> bool:
        q = np.asarray(q, dtype=float)
        bounded = ~self.continuous
        return bool(
            np.all(q[bounded] >= self.lower[bounded] - tol)
            and np.all(q[bounded] <= self.upper[bounded] + tol)
        )

    def violations(self, q: np.ndarray, tol: float = 1e-9) -> list[str]:
        q = np.asarray(q, dtype=float)
        bad = ~self.continuous & ((q < self.lower - tol) | (q > self.upper + tol))
        return [self.names[i] for i in np.flatnonzero(bad)]

    def clip(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        return np.where(self.continuous, q, np.clip(q, self.lower, self.upper))

    def subset(self, names: tuple[str, ...]) -> Limits:
        idx = [self.names.index(n) for n in names]
        return Limits(
            names,
            self.lower[idx],
            self.upper[idx],
            self.velocity[idx],
            self.continuous[idx],
        )


def read_limits(body: int, client: int, names: tuple[str, ...] = CONTROLLED) -> Limits:
    """Joint limits from a loaded URDF (a continuous joint has upper < lower in pybullet)."""
    info = {}
    for i in range(p.getNumJoints(body, physicsClientId=client)):
        j = p.getJointInfo(body, i, physicsClientId=client)
        info[j[1].decode()] = (float(j[8]), float(j[9]), float(j[11]))
    lo, hi, vel = (np.array([info[n][k] for n in names]) for k in range(3))
    cont = hi < lo
    return Limits(names, np.where(cont, -np.inf, lo), np.where(cont, np.inf, hi), vel, cont)


def weighted_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Length of the straight joint-space move between two moving-joint vectors (8,)."""
    return float(np.linalg.norm((np.asarray(b) - np.asarray(a)) * WEIGHTS))


def path_cost(path: list[np.ndarray]) -> float:
    """Weighted joint-space length of a path of moving-joint vectors."""
    return sum(weighted_distance(a, b) for a, b in itertools.pairwise(path))


def wrap_near(angle: float, reference: float) -> float:
    """``angle`` plus a multiple of 2 pi, within pi of ``reference`` (the short way round)."""
    return reference + (angle - reference + np.pi) % (2 * np.pi) - np.pi
