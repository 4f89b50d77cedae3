"""A look under a table's near edge: where the knee space is, before a far pick gives up.

The head aims at a table's top to find objects, and the space under the edge is out of the
picture then; the planning scene takes it as occupied to the floor, which keeps the base a
hand's breadth off the edge. When no grasp has a whole-body configuration at all (every one
``no_ik``: an object deep on a low table), the pick looks down under the edge nearest the
base, carves the free space the rays cross (:mod:`top_app.perception.knee_space`), lets the
table keep it and searches again; the head then looks back at the object.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, replace

import numpy as np

from actions.thinking import charge_perception
from top_app.perception import knee_space
from top_app.perception.table_plane import TablePlane
from top_app.planning.table_model import footprint_distance
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought

#: the head aims this far in under the nearest edge, this high (the middle of the knee space)
AIM_IN_M, AIM_Z_M = 0.10, 0.12
#: a top lower than this above the knee space leaves no room for the base under it
MIN_CLEARANCE_M = 0.05
#: the look should show the knee space this far in under the edge, the base stepping back
#: up to ``MAX_STEP_BACK_M`` for it (from close by, the top hides all but a sliver under it)
SEE_IN_M, MAX_STEP_BACK_M = 0.15, 0.3
#: the sight line under the edge is taken to pass at the top's face: the robot never sees the
#: edge's thickness, and counting 5 cm of it made a low coffee table's look step back 0.3 m
#: (the pick from that deeper knee space touched the table)
#: the base's own front (its bumper 0.23 m out, the base 0.29 m high) hides the floor just
#: under the edge from a head that looks down past it: the sight line from the head over the
#: bumper must reach the floor before the edge, with ``FLOOR_MARGIN_M`` to spare (a pick
#: 0.30 m off a 0.78 m counter, the head 8 cm ahead of the base's centre, saw the knee space
#: only from 5 cm under the edge on)
BASE_FRONT_M, BASE_TOP_M, FLOOR_MARGIN_M = 0.23, 0.30, 0.06


@dataclass(frozen=True)
class KneeLook:
    """What the look showed: ``table`` with the knee space it added, ``free_m2`` the floor
    plan under the edges now known to be free (before and after)."""

    table: TablePlane
    free_before_m2: float
    free_m2: float

    def summary(self) -> dict:
        return {"free_before_m2": round(self.free_before_m2, 4), "free_m2": round(self.free_m2, 4)}


def worth_a_look(table: TablePlane | None) -> bool:
    """Whether the base could go under ``table``'s top at all."""
    if table is None:
        return False
    lowest = float(table.corners()[:, 2].min())
    return lowest > knee_space.KNEE_TOP_M + MIN_CLEARANCE_M


def step_back(table: TablePlane, eye: np.ndarray, base_xy: np.ndarray) -> float:
    """How far the base at ``base_xy`` should step back so that a look from ``eye`` (the
    head camera, map) under the nearest edge shows the knee space from the edge to
    ``SEE_IN_M`` in: the sight line over the edge comes down to the knee space's top that
    far under it, and the base's own front no longer hides the floor at the edge."""
    top = float(table.corners()[:, 2].min())
    above = float(eye[2]) - top
    room = top - knee_space.KNEE_TOP_M
    if room <= 0 or above <= 0:
        return 0.0
    far = SEE_IN_M * above / room - footprint_distance(table, eye[:2])
    base_gap = footprint_distance(table, base_xy)
    ahead = base_gap - footprint_distance(table, eye[:2])  # the head ahead of the base's centre
    h = float(eye[2])
    floor_seen_from = (BASE_FRONT_M * h - BASE_TOP_M * ahead) / (h - BASE_TOP_M)
    near = floor_seen_from + FLOOR_MARGIN_M - base_gap
    return float(np.clip(max(far, near), 0.0, MAX_STEP_BACK_M))


def aim_under_edge(table: TablePlane, base_xy: np.ndarray) -> np.ndarray:
    """The point under ``table``'s edge nearest ``base_xy``, ``AIM_IN_M`` in, ``AIM_Z_M`` up."""
    local = table.to_plane(np.array([[base_xy[0], base_xy[1], table.centre[2]]]))[0, :2]
    half = table.size / 2
    edge = np.clip(local, -half, half)
    gaps = half - np.abs(local)
    axis = int(np.argmin(gaps)) if np.all(gaps > 0) else int(np.argmax(np.abs(local) - half))
    edge[axis] = math.copysign(half[axis] - AIM_IN_M, local[axis])
    point = table.frame.transform_points(np.array([[edge[0], edge[1], 0.0]]))[0]
    return np.array([point[0], point[1], AIM_Z_M])


def look_under(
    robot: Robot,
    table: TablePlane,
    base_xy: np.ndarray,
    look_back_at: np.ndarray,
    cancel: threading.Event | None = None,
) -> KneeLook:
    """Aim the head under the edge of ``table`` nearest ``base_xy``, carve what the frame
    shows, then aim at ``look_back_at`` again."""
    robot.gaze_at(aim_under_edge(table, base_xy), cancel=cancel)
    frame = robot.head_rgbd()
    robot.gaze_at(look_back_at, cancel=cancel)
    before = len(table.knee)
    carved = knee_space.union(table.knee, knee_space.carve(frame, table))
    charge_perception(robot, Thought.KNEE_SPACE)
    area = knee_space.CELL_M**2
    return KneeLook(replace(table, knee=carved), before * area, len(carved) * area)
