"""Where the base could stand instead, when a pick has no plan from where it stands.

The object may lie across a table, or too far in from the near edge: the whole-body IK with
the base free to go anywhere within ``TRAVEL_M`` says where the cheapest grasps could be
reached from, its seeds circling the object all round (the far side included). The way there
is the drive's to plan; the pick from there is a new pick.

A top the base can go under (knee space) is reached from nearer than its outline allows: where
no standpoint clear of every top has IK, the base may reach ``KNEE_GUESS_M`` under the edge of
the target's table (its legs and what lies under it are not known from this side). The
standpoint the drive gets is then backed off until the base is clear of every top again (a
base parked under a top would have the head hit the edge as it looks down), so the pick from
there looks under the edge itself (:mod:`actions.knee_look`) before it counts on that space.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from actions.grasps import Grasp
from actions.knee_look import BASE_FRONT_M, worth_a_look
from top_app.perception.table_plane import TablePlane
from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.scene import TABLE, PlanningScene
from top_app.planning.table_model import footprint_distance
from top_app.robot.description import BASE_LINKS
from top_app.robot.types import Pose2D

GRASPS = 4  # the cheapest grasps tried
#: IK goals asked for per grasp, before the filter on where the base may stand: the first
#: few found all round may all lie nearer than that allows (wild seed 149 try 7: three
#: under a coffee table's edge, deeper than the knee guess, and none asked for beyond)
GOALS = 12
TRAVEL_M = 2.5  # how far from where it stands the base may be
MIN_M = 0.3  # nearer than this is no other standpoint
BACK_M, BACK_MAX_M = 0.1, 0.6  # backed off this much, and further while under a top
BASE_CLEAR_M = BASE_FRONT_M + 0.03  # the base's reach (its bumper), the padding and a margin
#: how far under the target table's edge the base may reach in the IK (a guess the knee look
#: will check: a chair's knee space is deeper than this); small enough that the base's torso
#: column, part of its link and 0.07 m ahead of the base's centre, stays outside the edge it
#: faces (0.12 left a coin 0.24 m in on a tilted 0.86 m counter without one: wild seed 149
#: try 18)
KNEE_GUESS_M = 0.16
ALL_ROUND_DEG = tuple(float(a) for a in range(-180, 180, 30))


def standpoint(
    scene: PlanningScene,
    candidates: Sequence[Grasp],
    q: np.ndarray,
    hovers_m: Sequence[float],
) -> Pose2D | None:
    """The standpoint for the cheapest of ``candidates`` that has IK from somewhere else, or
    None if none has (``scene.table`` is the target's; ``q`` where the robot stands).
    ``hovers_m``: the pre-grasp heights the pick would try, in its order (over a high counter
    only the lower one is within the hand's reach, from any side)."""
    world, tables, target_table = scene.world, scene.tables, scene.table
    found = None
    for hover in hovers_m:
        found = found or _reach(world, candidates, q, hover, lambda xy: True)
    if found is None and target_table is not None and worth_a_look(target_table):
        with world.touching(scene.names(TABLE), BASE_LINKS):
            for hover in hovers_m:
                found = found or _reach(
                    world, candidates, q, hover,
                    lambda xy: footprint_distance(target_table, xy) >= BASE_CLEAR_M - KNEE_GUESS_M,
                )  # fmt: skip
    if found is None:
        return None
    x, y, yaw = found
    back = BACK_M
    while back < BACK_MAX_M and _under_a_top(
        tables, x - back * math.cos(yaw), y - back * math.sin(yaw)
    ):
        back += 0.05
    return Pose2D(x - back * math.cos(yaw), y - back * math.sin(yaw), yaw)


def _reach(
    world: CollisionWorld,
    candidates: Sequence[Grasp],
    q: np.ndarray,
    approach_offset_m: float,
    base_ok: Callable[[np.ndarray], bool],
) -> tuple[float, float, float] | None:
    """The base pose (x, y, yaw) of the first IK goal, cheapest grasp first, that lies far
    enough from ``q`` and where ``base_ok`` lets the base stand."""
    for grasp in candidates[:GRASPS]:
        goals = solve_cup_pose(
            world, grasp.hover(approach_offset_m), grasp.axis, grasp.yaw, q,
            max_base_travel=TRAVEL_M, max_solutions=GOALS, angles_deg=ALL_ROUND_DEG,
        )  # fmt: skip
        for g in goals:
            if np.linalg.norm(g[:2] - q[:2]) > MIN_M and base_ok(g[:2]):
                return float(g[0]), float(g[1]), float(g[2])
    return None


def _under_a_top(tables: Sequence[TablePlane], x: float, y: float) -> bool:
    """Whether a base at (x, y) would reach under a known table's top."""
    xy = np.array([x, y])
    return any(footprint_distance(t, xy) < BASE_CLEAR_M for t in tables)
