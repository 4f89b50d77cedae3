"""The way to a placement with a load the cup carries face down: joint-space lines that keep
the cup's face as it is, not a free path that tilts it.

A free path (RRT*) between two cup-down configurations may tilt the cup on the way: a gelatin
box held by its 73 x 28 mm end, 85 mm hanging below the cup, had the seal broken on the way to
its cell, the cup 24 degrees off down, the peel at the vacuum's 3 N (random bin try 1). On the
HSR the cup's pitch is the arm's flex plus the wrist's, so a straight joint-space line between
two configurations with the cup down and the arm unrolled keeps it down all the way (the lift,
the base and the wrist's roll only move and turn it about the vertical). The approach tries
such lines to each goal the IK gives, directly or through a corner (the hand first raised or
shaped in place, then the base), keeps the first that is collision-free and tilts the cup
at most ``MAX_EXTRA_TILT_DEG`` beyond its ends' tilts (checked along it, not assumed).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np

from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import cup_pose, solve_cup_pose
from top_app.planning.planner import motion_free
from top_app.planning.robot_model import weighted_distance
from top_app.robot.description import ARM_JOINTS, ARM_LIFT, CONTROLLED, MOVING

MAX_EXTRA_TILT_DEG = 5.0
TILT_SAMPLE = 0.05  # weighted joint distance between the tilt's samples along a line
_ARM = [CONTROLLED.index(j) for j in ARM_JOINTS]
_LIFT = CONTROLLED.index(ARM_LIFT)
N = len(MOVING)


def tilt_deg(world: CollisionWorld, q: np.ndarray) -> float:
    """The cup's axis off straight down at ``q`` (degrees)."""
    axis = cup_pose(world, q).rotation.as_matrix()[:, 2]
    return math.degrees(math.acos(float(np.clip(-axis[2], -1.0, 1.0))))


def _max_tilt(world: CollisionWorld, path: Sequence[np.ndarray]) -> float:
    worst = 0.0
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(weighted_distance(a[:N], b[:N]) / TILT_SAMPLE))
        worst = max(worst, *(tilt_deg(world, a + (b - a) * (k / n)) for k in range(n + 1)))
    return worst


def _corners(q0: np.ndarray, goal: np.ndarray, lift_max: float) -> list[list[np.ndarray]]:
    """The corners tried between ``q0`` and ``goal``: none; the goal's arm on the base where it
    stands; the hand first raised all the way (the arm then swings out over a table's edge,
    the load under the hand above the top), shaped as the goal's there, then the rest."""
    shaped = q0.copy()
    shaped[_ARM] = goal[_ARM]
    raised = q0.copy()
    raised[_LIFT] = lift_max
    high = shaped.copy()
    high[_LIFT] = lift_max
    return [[], [shaped], [raised, high], [raised]]


def carried_approach(
    world: CollisionWorld,
    q_start: np.ndarray,
    cup_at: np.ndarray,
    yaws: Sequence[float],
    end_ok: Callable[[np.ndarray], bool] | None = None,
    max_goals: int = 3,
) -> tuple[list[np.ndarray], float] | None:
    """A path (full configurations) from ``q_start`` to the cup at ``cup_at`` pointing down
    with its long side at one of ``yaws`` (tried in order), and that yaw; None where no line
    or corner keeps the cup level and clear."""
    q0 = np.asarray(q_start, float)
    down = np.array([0.0, 0.0, -1.0])
    limit = tilt_deg(world, q0) + MAX_EXTRA_TILT_DEG
    lift_max = float(world.limits.upper[_LIFT])
    for yaw in yaws:
        goals = [g for g in solve_cup_pose(world, cup_at, down, yaw, q0)
                 if end_ok is None or end_ok(g)]  # fmt: skip
        for goal in goals[:max_goals]:
            for corner in _corners(q0, goal, lift_max):
                path = [q0, *corner, goal]
                if not all(motion_free(world, a, b) for a, b in itertools.pairwise(path)):
                    continue
                if _max_tilt(world, path) <= max(limit, tilt_deg(world, goal) + MAX_EXTRA_TILT_DEG):
                    return path, yaw
    return None
