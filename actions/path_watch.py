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

from top_app.perception.line_of_sight import MAX_RANGE_M, outside_view, seen_free
from top_app.perception.obstacles import ExcludeBox, VoxelMap
from top_app.perception.pointcloud import depth_to_points
from top_app.perception.table_plane import TablePlane
from top_app.planning.collision import CollisionWorld
from top_app.planning.scene import inside_boxes
from top_app.robot.interface import Robot
from top_app.robot.types import CameraFrame, JointTrajectory, Stop, StopCause

SAMPLE_S = 0.1  # trajectory sampling for the swept volume
SWEEP_GROW_M = 0.03  # margin around the links' boxes ahead
SELF_GROW_M = 0.05  # points this close to the robot's boxes now are the robot itself
FLOOR_Z = 0.03
TABLE_MARGIN_M = 0.025
SHADOW_M, SHADOW_SAMPLES = 0.3, 6  # an unseen body may reach this far behind what is seen
LINE_SAMPLES = 24  # samples along a line of sight, for the robot's own body in the way
OWN_CLEARANCE_M = 0.03  # the end of a line of sight that may touch the robot's own boxes


def behind_robot(points: np.ndarray, eye: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Which points the robot's own body (``boxes``, where it was) hid from the camera at
    ``eye``: the line of sight passes through one of its links first. A hand close under the
    head is nearer than the sensor's range and returns no depth, so its no return is no view
    of the table behind it, not free space."""
    eye = np.asarray(eye, dtype=float)
    holds_eye = ((eye >= boxes[:, 0]) & (eye <= boxes[:, 1])).all(axis=1)
    boxes = boxes[~holds_eye]  # not the head the camera sits in: every line starts there
    if not len(points) or not len(boxes):
        return np.zeros(len(points), dtype=bool)
    rays = points - eye
    length = np.linalg.norm(rays, axis=1, keepdims=True)
    rays /= np.maximum(length, 1e-9)
    hit = np.zeros(len(points), dtype=bool)
    for t in np.linspace(0.0, 1.0, LINE_SAMPLES):  # up to ``OWN_CLEARANCE_M`` short of each
        hit |= inside_boxes(eye + rays * np.maximum(t * length - OWN_CLEARANCE_M, 0.0), boxes)
    return hit


def shadowed(points: np.ndarray, eye: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Which new points, or the space up to ``SHADOW_M`` behind them along the camera's ray,
    lie in ``boxes``: depth shows a body's near surface only, the rest of it is unseen."""
    rays = points - np.asarray(eye, dtype=float)
    rays /= np.maximum(np.linalg.norm(rays, axis=1, keepdims=True), 1e-9)
    hit = np.zeros(len(points), dtype=bool)
    for depth in np.linspace(0.0, SHADOW_M, SHADOW_SAMPLES):
        hit |= inside_boxes(points + rays * depth, boxes)
    return hit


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
    reference: CameraFrame | None = None  # the frame the plan was made from
    #: the robot's configuration when ``reference`` was taken: what its own body hid then
    #: is unseen, not free
    reference_q: np.ndarray | None = None
    period_s: float = 0.1
    resolution: tuple[int, int] = (160, 120)
    min_points: int = 20
    #: how far something seen may come towards the path before the next look and the stop
    #: (a person walking at 0.8 m/s for one period and a bit)
    approach_m: float = 0.1
    #: a new point this close to a known voxel is that obstacle seen again (a drive sees a
    #: can's top at a grazing angle: each look shows a few centimetres more of it)
    known_margin_m: float = 0.015
    #: points where the reference frame did not look count as new too: a drive goes where
    #: no look has been, and what stands there is in the way all the same
    unseen_is_new: bool = False
    _times: np.ndarray = field(init=False)
    _boxes: list[np.ndarray] = field(init=False)
    _known: VoxelMap | None = field(init=False, default=None)
    _reference_body: np.ndarray = field(init=False)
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
        known = self.known
        if known is not None and self.known_margin_m > known.voxel:
            known = VoxelMap.from_points(known.centres(), self.known_margin_m)  # coarser cells
        self._known = dilate(known) if known is not None else None
        q_ref = self.reference_q
        self._reference_body = (
            np.zeros((0, 2, 3)) if q_ref is None else self.world.link_boxes(q_ref, SELF_GROW_M)
        )

    def full_at(self, t: float) -> np.ndarray:
        return np.concatenate([self.trajectory.sample(t), self.head])

    def swept(self, elapsed: float, grow: float = 0.0) -> np.ndarray:
        """(M, 2, 3) boxes the robot will still sweep ``elapsed`` seconds into the motion,
        grown by ``grow`` beyond the links' own boxes."""
        ahead = [b for t, b in zip(self._times, self._boxes, strict=True) if t >= elapsed - 1e-9]
        if not ahead:
            return np.zeros((0, 2, 3))
        boxes = np.concatenate(ahead).copy()
        boxes[:, 0] += SWEEP_GROW_M - grow
        boxes[:, 1] -= SWEEP_GROW_M - grow
        return boxes

    @property
    def started_at(self) -> float:
        return self._t0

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
        if len(pts) and self.reference is not None:
            new = seen_free(pts, self.reference)
            if self.unseen_is_new:
                new |= outside_view(pts, self.reference)
            pts = pts[new]
            if len(pts):
                pts = pts[~behind_robot(pts, self.reference.pose.position, self._reference_body)]
        return pts

    def __call__(self, robot: Robot) -> Stop | None:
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
        ahead = self.swept(now - self._t0, SWEEP_GROW_M + self.approach_m)
        if len(ahead) == 0:
            return None
        hits = int(shadowed(pts, frame.pose.position, ahead).sum())
        self.seen = max(self.seen, hits)
        if hits >= self.min_points:
            return Stop(StopCause.OBSTACLE, f"{hits} new depth points in the volume still to sweep")
        return None
