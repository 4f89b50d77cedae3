"""What the planner knows of the robot: its URDF, joint order and joint limits.

Planning sits above the robot interface and must not import the simulator, so the URDF path,
the load flags and the torso mimic are restated here (a test checks they agree with
``top_app.sim.robot_body``). The joint order is the robot interface's: base, arm, head.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p

from top_app.robot.interface import Robot

ROBOT_URDF = Path(__file__).resolve().parents[2] / "models" / "robot" / "hsr_like.urdf"
LOAD_FLAGS = p.URDF_USE_SELF_COLLISION | p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER

#: every controlled joint, in the order of ``top_app.sim.robot_body.CONTROLLED``
CONTROLLED: tuple[str, ...] = (*Robot.BASE_JOINTS, *Robot.ARM_JOINTS, *Robot.HEAD_JOINTS)
#: the joints the planner moves (base and arm); the head is held where it is
MOVING: tuple[str, ...] = (*Robot.BASE_JOINTS, *Robot.ARM_JOINTS)
MOVING_IDX = np.arange(len(MOVING))  # the moving joints lead CONTROLLED
HEAD_IDX = np.arange(len(MOVING), len(CONTROLLED))
YAW = CONTROLLED.index("base_yaw_joint")
TORSO, MIMIC_OF, MIMIC_RATIO = "torso_lift_joint", "arm_lift_joint", 0.5
CUP_LINK = "suction_cup_link"
HEAD_CAMERA_LINK = "head_rgbd_sensor_link"
#: link pairs that cannot meet on the robot although their boxes in the model do: the head
#: tilted all the way down (-1.2 rad looks at a storage box by the base) swings the model's
#: head box into the torso's top plate, which the real head's shape clears (MoveIt's SRDF
#: lists such pairs as "disable_collisions")
NEVER_TOUCHING: frozenset[frozenset[str]] = frozenset(
    {frozenset(("torso_lift_link", "head_tilt_link"))}
)
#: the mobile base's links below the torso (a base may reach under a table's top; the torso not)
BASE_LINKS: tuple[str, ...] = ("base_link", "base_range_sensor_link")
#: the links at the cup's end that may touch the surface it descends onto (the arm may not)
HAND_LINKS: tuple[str, ...] = (
    "wrist_roll_link",
    "wrist_ft_sensor_frame",
    "hand_palm_link",
    "hand_camera_frame",
    "hand_l_finger_link",
    "hand_r_finger_link",
    "hand_suction_link",
    CUP_LINK,
)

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
