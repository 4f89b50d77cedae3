"""Watching the path ahead in depth while the arm or the base moves.

The planning scene is a snapshot; a person who walks in afterwards is not in it. While a
motion runs, this monitor takes a small head depth image every ``period_s`` of robot time and
looks for points the snapshot does not explain (not floor, not the table, not a known voxel,
not the target, not the robot itself) inside the volume the robot will still sweep. Enough of
them stop the motion. The swept volume is conservative: the axis-aligned boxes of every
collision link (and the held object) at samples of the remaining trajectory, grown by a margin.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from top_app.perception.obstacles import ExcludeBox, VoxelMap
from top_app.perception.pointcloud import depth_to_points
from top_app.perception.table_plane import TablePlane
from top_app.planning.collision import CollisionWorld
from top_app.planning.scene import inside_boxes
from top_app.robot.interface import Robot
from top_app.robot.types import JointTrajectory

SAMPLE_S = 0.1  # trajectory sampling for the swept volume
SWEEP_GROW_M = 0.03  # margin around the links' boxes ahead
SELF_GROW_M = 0.05  # points this close to the robot's boxes now are the robot itself
FLOOR_Z = 0.03
TABLE_MARGIN_M = 0.025
MAX_RANGE_M = 3.0


def dilate(voxels: VoxelMap, cells: int = 1) -> VoxelMap:
    """The map grown by ``cells`` voxels in every direction (known obstacles seen again from
    another angle land next to their voxels, not in them)."""
    if len(voxels) == 0:
        return voxels
    idx = voxels.indices()
    r = np.arange(-cells, cells + 1)
    offsets = np.stack(np.meshgrid(r, r, r, indexing="ij"), axis=-1).reshape(-1, 3)
    grown = (idx[:, None, :] + offsets[None]).reshape(-1, 3)
    return VoxelMap.from_points((grown + 0.5) * voxels.voxel, voxels.voxel)


@dataclass
class PathWatch:
    """A motion monitor (see :data:`top_app.robot.interface.Monitor`) for one trajectory.

    ``full_at(t)`` gives the full configuration (CONTROLLED order) at trajectory time ``t``;
    the monitor is started with :meth:`start` just before the motion."""

    world: CollisionWorld
    trajectory: JointTrajectory
    head: np.ndarray  # the head joints, held during the motion
    known: VoxelMap | None = None
    tables: Sequence[TablePlane] = ()
    exclude: Sequence[ExcludeBox] = ()
    period_s: float = 0.1
    resolution: tuple[int, int] = (160, 120)
    min_points: int = 12
    _times: np.ndarray = field(init=False)
    _boxes: list[np.ndarray] = field(init=False)
    _known: VoxelMap | None = field(init=False, default=None)
    _t0: float = field(init=False, default=0.0)
    _next: float = field(init=False, default=0.0)
    checks: int = field(init=False, default=0)
    seen: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        duration = self.trajectory.duration
        n = max(2, int(np.ceil(duration / SAMPLE_S)) + 1)
        self._times = np.linspace(0.0, duration, n)
        self._boxes = [
            self.world.link_boxes(self.full_at(float(t)), SWEEP_GROW_M) for t in self._times
        ]
        self._known = dilate(self.known) if self.known is not None else None

    def full_at(self, t: float) -> np.ndarray:
        return np.concatenate([self.trajectory.sample(t), self.head])

    def start(self, now: float) -> PathWatch:
        self._t0, self._next = now, now
        return self

    def _unexplained(self, points: np.ndarray, q_now: np.ndarray) -> np.ndarray:
        keep = points[:, 2] >= FLOOR_Z
        for t in self.tables:  # the top and everything under its rectangle (legs, sides)
            low = t.signed_distance(points) < TABLE_MARGIN_M
            local = t.to_plane(points)[:, :2]
            under = (np.abs(local) <= t.size / 2 + TABLE_MARGIN_M).all(axis=1)
            keep &= ~(low & under)
        for box in self.exclude:
            keep &= ~box.contains(points)
        pts = points[keep]
        if self._known is not None and len(pts):
            pts = pts[~self._known.occupied(pts)]
        if len(pts):
            pts = pts[~inside_boxes(pts, self.world.link_boxes(q_now, SELF_GROW_M))]
        return pts

    def __call__(self, robot: Robot) -> str | None:
        now = robot.now()
        if now < self._next:
            return None
        self._next = now + self.period_s
        frame = robot.head_rgbd(self.resolution)
        if frame.dropped or frame.depth is None:
            return None
        self.checks += 1
        depth = np.where(frame.depth <= MAX_RANGE_M, frame.depth, np.nan).astype(np.float32)
        pts = depth_to_points(replace(frame, depth=depth))
        q_now = robot.joint_state().positions.astype(float)
        pts = self._unexplained(pts, q_now)
        if len(pts) < self.min_points:
            return None
        elapsed = now - self._t0
        ahead = [b for t, b in zip(self._times, self._boxes, strict=True) if t >= elapsed - 1e-9]
        if not ahead:
            return None
        hits = int(inside_boxes(pts, np.concatenate(ahead)).sum())
        self.seen = max(self.seen, hits)
        if hits >= self.min_points:
            return f"obstacle on the path: {hits} new depth points in the volume still to sweep"
        return None
