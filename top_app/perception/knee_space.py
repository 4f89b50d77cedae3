"""Knee space: the free room under a table top's edges that depth rays showed.

A table is modelled as a box from its top down to the floor (the camera sees the top, never
the legs). That box keeps the base a hand's breadth off the edge, and an object 35 cm in on a
deep coffee table is then out of reach, although a person, or the HSR's base, would go a
little under the top, where there is nothing but the legs at the corners. The robot knows that
space is free only where it has seen through it: a depth ray that passes under the top's
front edge and ends on the floor (or a far leg) behind it crossed free space all the way. So
the space under the edges, up to the base's height, is carved like an octomap clears the
cells a ray crosses; a column of the floor plan is free when every level of it, from just
above the floor to ``KNEE_TOP_M``, was crossed by some ray short of what it hit. Anything the
rays did not cross (behind a leg, under a part never seen) stays occupied.

Free columns are kept as packed map-frame cell keys, so the views of one table merge by union
and the planner (:func:`top_app.planning.table_model.table_boxes`) decides per cell of the
top's own rectangle whether the box under it reaches the floor.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from top_app.perception.pointcloud import camera_to_map, points_in_camera
from top_app.robot.types import CameraFrame

if TYPE_CHECKING:
    from top_app.perception.table_plane import TablePlane

#: the height the knee space must be free to: the base's 0.29 m and the planner's padding
KNEE_TOP_M = 0.32
KNEE_FLOOR_M = 0.03  # below this a ray's samples are the floor itself
KNEE_BAND_M = 0.20  # how far in from the top's edges the space is carved (the base's reach)
CELL_M = 0.015  # floor-plan cells of the carving
LEVEL_M = 0.03  # its height levels
STEP_M = 0.01  # samples along a ray
HIT_MARGIN_M = 0.03  # a ray frees space only this far short of what it hit
STRIDE = 3  # every third row and column of the depth image
GROW_M = 0.05  # carved beyond the outline seen, which a later view may widen
LEVELS = int(np.ceil((KNEE_TOP_M - KNEE_FLOOR_M) / LEVEL_M))
EMPTY = np.zeros(0, dtype=np.int64)

_BITS = 31
_OFF = 1 << (_BITS - 1)


def cell_keys(xy: np.ndarray) -> np.ndarray:
    """Packed keys of the floor-plan cells holding map points ``xy`` (N, 2)."""
    ij = np.floor(np.asarray(xy, dtype=float).reshape(-1, 2) / CELL_M).astype(np.int64) + _OFF
    return (ij[:, 0] << _BITS) | ij[:, 1]


def free_at(keys: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Which map points ``xy`` (N, 2) lie in a free column of ``keys`` (sorted, unique)."""
    if len(keys) == 0:
        return np.zeros(len(np.asarray(xy).reshape(-1, 2)), dtype=bool)
    k = cell_keys(xy)
    at = np.clip(np.searchsorted(keys, k), 0, len(keys) - 1)
    return keys[at] == k


def carve(frame: CameraFrame, table: TablePlane) -> np.ndarray:
    """Sorted keys of the floor-plan columns under ``table``'s edges that ``frame``'s depth rays
    crossed at every level from ``KNEE_FLOOR_M`` to ``KNEE_TOP_M`` (see the module)."""
    if frame.dropped or frame.depth is None:
        return EMPTY
    if float(table.corners()[:, 2].min()) < KNEE_TOP_M + LEVEL_M:
        return EMPTY  # a top this low leaves the base no room under it
    ends = camera_to_map(points_in_camera(frame, stride=STRIDE), frame)
    eye = np.asarray(frame.pose.position, dtype=float)
    ends = ends[ends[:, 2] < KNEE_TOP_M]  # a ray that crosses the knee space ends below it
    if len(ends) == 0 or eye[2] <= KNEE_TOP_M:
        return EMPTY
    rays = ends - eye
    length = np.linalg.norm(rays, axis=1)
    drop = eye[2] - ends[:, 2]  # > 0: the eye is above every end kept
    t_in = (eye[2] - KNEE_TOP_M) / drop  # where the ray comes down to the knee space's top
    t_out = np.minimum((eye[2] - KNEE_FLOOR_M) / drop, 1.0 - HIT_MARGIN_M / length)
    n = np.maximum(np.floor((t_out - t_in) * length / STEP_M).astype(np.int64) + 1, 0)
    if n.sum() == 0:
        return EMPTY
    ray_of = np.repeat(np.arange(len(ends)), n)
    first = np.repeat(np.cumsum(n) - n, n)
    t = t_in[ray_of] + (np.arange(len(ray_of)) - first) * (STEP_M / length[ray_of])
    samples = eye + rays[ray_of] * t[:, None]
    local = table.to_plane(samples)
    hx, hy = table.size / 2 + GROW_M
    edge = np.minimum(hx - np.abs(local[:, 0]), hy - np.abs(local[:, 1]))
    near_edge = (edge >= 0.0) & (edge <= KNEE_BAND_M + 2 * GROW_M)
    samples = samples[near_edge]
    if len(samples) == 0:
        return EMPTY
    level = np.floor((samples[:, 2] - KNEE_FLOOR_M) / LEVEL_M).astype(np.int64)
    ok = (level >= 0) & (level < LEVELS)
    columns, which = np.unique(cell_keys(samples[ok, :2]), return_inverse=True)
    levels_seen = np.unique(which.ravel() * LEVELS + level[ok])  # (column, level) pairs
    count = np.bincount(levels_seen // LEVELS, minlength=len(columns))
    return columns[count == LEVELS]


def union(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The free columns two views showed."""
    return np.union1d(a, b)
