"""Planning scenes of the tests, built the way the pick worker will: from perceived things only.

The desk is the one of ``tests/sim/worlds.py`` scaled to the brief (0.4 x 0.8 x 0.72 m at
x = 0.81), given as a ``TablePlane`` (what ``find_table`` returns); spam-sized cans beside the
target arrive as voxels from points on their surfaces (what ``VoxelMap`` makes of depth).
"""

from __future__ import annotations

import numpy as np

from top_app.perception.obstacles import VoxelMap
from top_app.perception.table_plane import UP, TablePlane, plane_frame
from top_app.planning.collision import CollisionWorld
from top_app.robot.description import CONTROLLED, NEUTRAL

DESK_X, DESK_SIZE = 0.81, np.array([0.4, 0.8, 0.72])
DESK_TOP = float(DESK_SIZE[2])
TARGET = np.array([0.75, 0.0, DESK_TOP])  # a card lies here
SPAM_HALF = np.array([0.0478, 0.03875, 0.0258])  # YCB 010, lying flat
SPAM_AT = (
    np.array([0.75, 0.13, DESK_TOP + SPAM_HALF[2]]),
    np.array([0.75, -0.13, DESK_TOP + SPAM_HALF[2]]),
)
DOWN = np.array([0.0, 0.0, -1.0])
NEUTRAL_Q = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])


def above_target(dx: float, dy: float, dz: float) -> np.ndarray:
    """A point offset from the card's place on the desk."""
    return TARGET + np.array([dx, dy, dz])


def desk_plane(x: float = DESK_X, tilt_deg: float = 0.0) -> TablePlane:
    """The desk top as perception reports it (level, or tilted about the map's y)."""
    t = np.radians(tilt_deg)
    normal = np.array([np.sin(t), 0.0, np.cos(t)]) if tilt_deg else UP
    centre = np.array([x, 0.0, DESK_TOP])
    hx, hy = DESK_SIZE[:2] / 2
    hull = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return TablePlane(
        normal,
        float(normal @ centre),
        plane_frame(normal, centre),
        DESK_SIZE[:2].copy(),
        hull,
        1000,
        0.0,
    )


def box_surface_points(centre: np.ndarray, half: np.ndarray, step: float = 0.005) -> np.ndarray:
    """Points on the faces of a box (a stand-in for a depth cloud of it)."""
    axes = [np.arange(-h, h + 1e-9, step) for h in half]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    on_face = np.any(np.abs(np.abs(grid) - half) < step / 2, axis=1)
    return grid[on_face] + centre


def spam_voxels(centres=SPAM_AT) -> VoxelMap:
    pts = np.vstack([box_surface_points(c, SPAM_HALF) for c in centres])
    return VoxelMap.from_points(pts, 0.015)


def desk_world(padding: float = 0.01, spam: bool = True, tilt_deg: float = 0.0) -> CollisionWorld:
    """Floor, the desk box down to the floor, and (optionally) two spam cans as voxels."""
    world = CollisionWorld(padding=padding)
    world.add_floor()
    world.add_table("table", desk_plane(tilt_deg=tilt_deg))
    if spam:
        world.add_voxel_map("voxels", spam_voxels())
    return world


def pick_pose(cup_xy: tuple[float, float], cup_z: float) -> np.ndarray:
    """The cup straight down at (x, y, z) with arm and wrist flex at -pi/2 (base facing +x):
    the cup sits 0.4743 m ahead of and 0.049 m left of the base, at 0.1448 m + arm lift."""
    q = NEUTRAL_Q.copy()
    q[0], q[1] = cup_xy[0] - 0.4743, cup_xy[1] - 0.049
    q[3] = cup_z - 0.1448
    q[4], q[5], q[6], q[7] = -np.pi / 2, 0.0, -np.pi / 2, 0.0
    return q
