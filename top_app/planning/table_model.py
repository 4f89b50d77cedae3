"""A perceived table as the planner's collision boxes: the top, what stands under it, and the
knee space depth showed free under its edges.

The camera sees the top, never the legs, so the space under the top is taken as occupied down
to the floor, except the columns :mod:`top_app.perception.knee_space` saw free up to the base's
height: there the boxes end at ``KNEE_TOP_M`` and the base may go under the edge (a coffee
table's far side is within reach only so).
"""

from __future__ import annotations

import math

import numpy as np

from top_app.perception.knee_space import KNEE_TOP_M, free_at
from top_app.perception.table_plane import TablePlane

Box = tuple[np.ndarray, np.ndarray, np.ndarray]  # centre, half extents, quaternion (map)
LEVEL_DEG = 1.0  # a table tilted less than this is treated as level
TABLE_SLAB_M = 0.03  # thickness of a tilted table's top, as the planner models it
KNEE_CELL_M = 0.03  # the floor plan under the top is decided in cells this size
#: where in a cell (fractions of its size from its centre) the knee space must be free
_PROBES = np.array([[0.0, 0.0], [-0.45, -0.45], [-0.45, 0.45], [0.45, -0.45], [0.45, 0.45]])


def table_boxes(table: TablePlane) -> list[Box]:
    """Collision boxes of a perceived table: for a level one a box from the top to the floor;
    for a tilted one a slab under the top and, under its lowest point, an upright box over the
    top's footprint (legs stand vertically: a box leaning along the normal would reach out
    over the floor towards the robot, 12 cm at 10 degrees on a 0.72 m table). Below
    ``KNEE_TOP_M``, cells of the footprint whose knee space was seen free are left out."""
    knee = len(table.knee) > 0
    if table.tilt_deg < LEVEL_DEG:
        if not knee:
            return [table.collision_box()]
        return [table.collision_box(floor_z=KNEE_TOP_M), *_under(table, KNEE_TOP_M)]
    hx, hy = table.size / 2
    frame = table.frame
    slab_centre = frame.transform_points(np.array([[0.0, 0.0, -TABLE_SLAB_M / 2]]))[0]
    slab = (slab_centre, np.array([hx, hy, TABLE_SLAB_M / 2]), frame.quaternion.copy())
    low = float((table.corners() - table.normal * TABLE_SLAB_M)[:, 2].min())
    if not knee or low <= KNEE_TOP_M:
        return [slab, _upright(table, 0.0, low)]
    return [slab, _upright(table, KNEE_TOP_M, low), *_under(table, KNEE_TOP_M)]


def _footprint(table: TablePlane) -> tuple[np.ndarray, np.ndarray, float]:
    """(centre x, y; half extents along and across; yaw) of the top's rectangle seen from above."""
    yaw = table.frame.heading
    c, s = math.cos(yaw), math.sin(yaw)
    corners = table.corners()[:, :2]
    centre = corners.mean(axis=0)
    rel = corners - centre
    local = np.column_stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]])
    return centre, np.abs(local).max(axis=0), yaw


def footprint_distance(table: TablePlane, xy: np.ndarray) -> float:
    """How far map point ``xy`` lies outside the top's rectangle seen from above (< 0 inside)."""
    return rectangle_distance(*_footprint(table), xy)


def rectangle_distance(centre: np.ndarray, half: np.ndarray, yaw: float, xy: np.ndarray) -> float:
    """How far map point ``xy`` lies outside the rectangle of ``half`` extents at ``centre``
    (x, y), turned ``yaw`` (< 0 inside: minus the distance to its nearest side)."""
    c, s = math.cos(yaw), math.sin(yaw)
    rel = np.asarray(xy, dtype=float)[:2] - np.asarray(centre, dtype=float)[:2]
    local = np.abs(np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]])) - half
    return float(np.linalg.norm(np.maximum(local, 0.0)) + min(float(local.max()), 0.0))


def _quat(yaw: float) -> np.ndarray:
    return np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def _upright(table: TablePlane, bottom: float, top: float) -> Box:
    centre, half, yaw = _footprint(table)
    z = np.array([centre[0], centre[1], (bottom + top) / 2])
    return z, np.array([half[0], half[1], (top - bottom) / 2]), _quat(yaw)


def _under(table: TablePlane, top: float) -> list[Box]:
    """The footprint's cells from the floor to ``top`` that are not knee space, merged into
    rectangles (runs across, then equal runs of neighbouring rows along)."""
    centre, half, yaw = _footprint(table)
    n = np.maximum(np.ceil(2 * half / KNEE_CELL_M).astype(int), 1)
    step = 2 * half / n
    u = -half[0] + step[0] * (np.arange(n[0]) + 0.5)
    v = -half[1] + step[1] * (np.arange(n[1]) + 0.5)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    c, s = math.cos(yaw), math.sin(yaw)
    free = np.ones(uu.shape, dtype=bool)
    for du, dv in _PROBES:
        pu, pv = uu + du * step[0], vv + dv * step[1]
        xy = np.column_stack([(c * pu - s * pv).ravel(), (s * pu + c * pv).ravel()]) + centre
        free &= free_at(table.knee, xy).reshape(uu.shape)
    # the cells along the rim itself: the rays that cross their lowest levels end on the floor
    # right at the edge, which the base's own front often hides; a rim cell is free where the
    # one inside it is (a leg stands further in, and keeps both occupied)
    if min(n) > 2:
        free[0, :] |= free[1, :]
        free[-1, :] |= free[-2, :]
        free[:, 0] |= free[:, 1]
        free[:, -1] |= free[:, -2]
    rects: list[tuple[int, int, int, int]] = []  # row from, row to, column from, column to
    open_runs: dict[tuple[int, int], int] = {}
    for i in range(n[0] + 1):
        runs = set() if i == n[0] else set(_runs(~free[i]))
        for run in [r for r in open_runs if r not in runs]:
            rects.append((open_runs.pop(run), i, *run))
        for run in runs - open_runs.keys():
            open_runs[run] = i
    boxes = []
    for i0, i1, j0, j1 in rects:
        lu, lv = (u[i0] + u[i1 - 1]) / 2, (v[j0] + v[j1 - 1]) / 2
        at = centre + np.array([c * lu - s * lv, s * lu + c * lv])
        half_box = np.array([(i1 - i0) * step[0] / 2, (j1 - j0) * step[1] / 2, top / 2])
        boxes.append((np.array([at[0], at[1], top / 2]), half_box, _quat(yaw)))
    return boxes


def _runs(row: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) of each run of True in ``row``, end exclusive."""
    padded = np.r_[False, row, False].astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))
