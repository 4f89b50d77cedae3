"""The planning scene: collision geometry made only of what the robot perceived.

A worker keeps one :class:`PlanningScene` (one pybullet collision client with the robot model)
for its whole life and refreshes the perceived obstacles before each goal: the floor, every
table seen (remembered), the obstacle voxels of the last look, the storage box once located
(remembered), and the object held on the cup while it is carried. Nothing here reads the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from top_app.perception.line_of_sight import seen_free
from top_app.perception.obstacles import ExcludeBox, VoxelMap
from top_app.perception.scene import PerceivedScene
from top_app.perception.table_plane import TablePlane, merge_tables, same_table
from top_app.planning.collision import CollisionWorld
from top_app.planning.table_model import table_boxes
from top_app.robot.types import CameraFrame, Pose

TABLE, VOXELS, BOX = "table", "voxels", "storage_box"
#: the hidden space behind what depth showed, taken as occupied: a separate obstacle, so that a
#: goal inside it (a drop point beyond the box's unseen back) can be judged without it
HIDDEN = "voxels_hidden"
SELF_GROW_M = 0.04  # depth this close to the robot's own links is the robot
PERCEIVED = (TABLE, VOXELS, BOX)
BIN_PREFIX = "bin:"  # a located bin's parts: ``bin:NAME#k``


@dataclass(frozen=True)
class StorageBoxModel:
    """The robot's knowledge of its storage box, like a CAD model: outer size (length along
    the box's x, width, height), wall thickness and the marker on its front (-x) wall."""

    size: tuple[float, float, float]
    marker_id: int
    marker_side_m: float
    wall_m: float = 0.01

    def walls(self, pose: Pose) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(centre, half extents, quaternion) of the bottom and the four walls, map frame;
        ``pose`` is the box centre (at half height) from the marker."""
        lx, ly, h = self.size
        w = self.wall_m
        hx, hy, hz = lx / 2, ly / 2, h / 2
        local = [
            ((0.0, 0.0, -hz + w / 2), (hx, hy, w / 2)),
            ((hx - w / 2, 0.0, 0.0), (w / 2, hy, hz)),
            ((-hx + w / 2, 0.0, 0.0), (w / 2, hy, hz)),
            ((0.0, hy - w / 2, 0.0), (hx, w / 2, hz)),
            ((0.0, -hy + w / 2, 0.0), (hx, w / 2, hz)),
        ]
        out = []
        for c, half in local:
            centre = pose.transform_points(np.array([c]))[0]
            out.append((centre, np.array(half), pose.quaternion.copy()))
        return out

    def rim_height(self, pose: Pose) -> float:
        return float(pose.position[2] + self.size[2] / 2)


@dataclass(frozen=True)
class HeldObject:
    """What the cup carries, as the planner sees it: a box of the object's size hanging below
    the cup (its top face on the rim), its long side along the hand's long side turned by
    ``turn`` (rad, about the cup axis), its centre ``offset`` (cup frame x, y) off the axis
    where the cup held it off the centre."""

    length: float
    width: float
    thickness: float
    offset: tuple[float, float] = (0.0, 0.0)
    turn: float = 0.0
    mass_kg: float = 0.0  # from the robot's object model: what the seal carries

    def half_extents(self) -> tuple[float, float, float]:
        # cup frame: z out of the cup, y along the hand's long side
        return (self.width / 2, self.length / 2, self.thickness / 2)

    def pose_in_cup(self) -> tuple[tuple[float, float, float], tuple[float, ...]]:
        half = self.turn / 2
        quat = (0.0, 0.0, math.sin(half), math.cos(half))
        return ((self.offset[0], self.offset[1], self.thickness / 2 + 0.001), quat)


def _table_name(i: int) -> str:
    """The obstacle of the ``i``-th remembered table (the last one seen is ``TABLE``)."""
    return TABLE if i == 0 else f"{TABLE}_{i + 1}"


def _not_seen_free(voxels: VoxelMap, frame: CameraFrame) -> VoxelMap:
    """``voxels`` less those where ``frame`` saw free space."""
    return VoxelMap(voxels.keys[~seen_free(voxels.centres(), frame)], voxels.voxel)


def inside_boxes(points: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Which points (N, 3) lie in at least one axis-aligned box of ``boxes`` (M, 2, 3)."""
    if len(points) == 0 or len(boxes) == 0:
        return np.zeros(len(points), dtype=bool)
    lo, hi = boxes[:, 0], boxes[:, 1]
    out = np.zeros(len(points), dtype=bool)
    near = ((points >= lo.min(0)) & (points <= hi.max(0))).all(axis=1)
    if near.any():
        pts = points[near]
        out[near] = ((pts[:, None, :] >= lo[None]) & (pts[:, None, :] <= hi[None])).all(2).any(1)
    return out


class PlanningScene:
    """A :class:`CollisionWorld` with a floor, refilled from perception before each goal.

    Tables are remembered for the whole run: every table top seen joins ``tables`` (a new view
    of one already known widens its outline), so a drive plans round the table a pick was
    made at even when the head now looks elsewhere. ``table`` is the one seen last (the one
    the target lies on while a pick plans): its top is the obstacle named ``TABLE``, which a
    descent onto it leaves out; the others are ``table_2``, ``table_3``, ... Voxels are those
    of the last look, or of several looks gathered with ``accumulate``."""

    def __init__(self, padding: float = 0.01, urdf: Path | None = None) -> None:
        # the robot as it is, with the tool on its hand (``urdf``; the cup's by default)
        self.world = CollisionWorld(padding=padding, urdf=None if urdf is None else str(urdf))
        self.world.add_floor()
        self.box_pose: Pose | None = None
        #: the bins located so far, by name: their model and pose (from the marker)
        self.bins: dict[str, tuple[StorageBoxModel, Pose]] = {}
        self._box_model: StorageBoxModel | None = None
        self.tables: list[TablePlane] = []  # the last one seen first
        self.voxels: VoxelMap | None = None
        self.seen_voxels: VoxelMap | None = None  # of ``voxels``, those depth showed
        self.hidden: VoxelMap | None = None  # of ``voxels``, the unseen space behind the rest
        self.frame: CameraFrame | None = None  # the frame the scene was last built from
        self.frame_q: np.ndarray | None = None  # the robot's configuration at that frame
        self.held: HeldObject | None = None  # what hangs on the cup, as the planner sees it
        self.seen_from: np.ndarray | None = None  # base x, y when the scene was last seen
        #: the obstacles perception put in, by what they are (a table's top and legs, the
        #: box's walls): the scene keeps the parts of each, never parses a name for them
        self._parts: dict[str, list[str]] = {}

    @property
    def table(self) -> TablePlane | None:
        return self.tables[0] if self.tables else None

    def clear(self) -> None:
        """Forget every perceived obstacle (the floor stays)."""
        self._remove_perceived()
        self.box_pose, self.voxels, self.seen_voxels, self.frame = None, None, None, None
        self.hidden = None
        self.bins = {}
        self.frame_q = None
        self.tables = []

    def _remove_perceived(self) -> None:
        for base in list(self._parts):
            self._remove(base)

    def _add_box(self, base: str, name: str, centre, half, quat) -> None:
        """A part, named ``name``, of the obstacle ``base``."""
        self.world.add_box(name, centre, half, quat)
        self._parts.setdefault(base, []).append(name)

    def _add_voxels(self, name: str, voxels: VoxelMap) -> None:
        self.world.add_voxel_map(name, voxels)
        self._parts[name] = [name]

    def _remove(self, base: str) -> None:
        for name in self._parts.pop(base, []):
            self.world.remove(name)

    def remember(self, table: TablePlane) -> None:
        """``table`` becomes the last one seen, merged with its earlier views if any."""
        rest = []
        for known in self.tables:
            if same_table(known, table):
                table = merge_tables(known, table)
            else:
                rest.append(known)
        self.tables = [table, *rest]

    def update(
        self,
        perceived: PerceivedScene,
        q: np.ndarray | None = None,
        accumulate: bool = False,
        keep_near_robot: bool = False,
        keep_unseen: bool = False,
    ) -> None:
        """The voxels of ``perceived`` (added to the ones kept if ``accumulate``), less those
        on the robot itself at ``q`` (its configuration when the frame was taken); its table
        joins the remembered ones, and the storage box, once located, stays too.

        ``keep_near_robot``: the voxels seen before that lie where this frame cannot tell
        the robot from what touches it (within ``SELF_GROW_M`` of its links' boxes) stay. A
        hand lifted beside a can takes the can's near side for itself; the frame from before
        the reach saw the can whole, and a fold planned without it sweeps the palm across
        its top.

        ``keep_unseen``: the voxels kept before stay unless this frame saw free space there
        (a look at where the fold will sweep, just ahead of the base, showed none of a bottle
        the find's frame had seen 20 cm from the target, and the fold swept the held box into
        it: wild seed 157 try 10)."""
        box, model = self.box_pose, self._box_model
        before = self.seen_voxels
        if perceived.table is not None:
            self.remember(perceived.table)
        voxels = self._off_robot(perceived.voxels, q)
        seen = voxels if perceived.seen is None else self._off_robot(perceived.seen, q)
        if keep_near_robot and q is not None and before is not None and len(before):
            near = inside_boxes(before.centres(), self.world.link_boxes(q, SELF_GROW_M))
            if near.any():
                kept = VoxelMap(before.keys[near], before.voxel)
                voxels, seen = voxels.merge(kept), seen.merge(kept)
        if keep_unseen and perceived.frame is not None and self.voxels is not None:
            old_all, old_seen = self.voxels, before
            # less what the robot's body now fills: there it has been, so nothing stands
            if len(old_all):
                voxels = voxels.merge(self._off_robot(_not_seen_free(old_all, perceived.frame), q))
            if old_seen is not None and len(old_seen):
                seen = seen.merge(self._off_robot(_not_seen_free(old_seen, perceived.frame), q))
        if accumulate and self.voxels is not None and len(self.voxels):
            voxels = self.voxels.merge(voxels) if len(voxels) else self.voxels
            if self.seen_voxels is not None:
                seen = self.seen_voxels.merge(seen) if len(seen) else self.seen_voxels
        self._remove_perceived()
        self.box_pose = None
        self.voxels, self.seen_voxels, self.frame = voxels, seen, perceived.frame
        self.frame_q = None if q is None else np.asarray(q, float).copy()
        self.seen_from = None if q is None else np.asarray(q[:2], float).copy()
        for i, table in enumerate(self.tables):
            name = _table_name(i)
            for k, (centre, half, quat) in enumerate(table_boxes(table)):
                self._add_box(name, name if k == 0 else f"{name}#{k}", centre, half, quat)
        if len(seen):
            self._add_voxels(VOXELS, seen)
        hidden = VoxelMap(np.setdiff1d(voxels.keys, seen.keys), voxels.voxel)
        self.hidden = hidden
        if len(hidden):
            self._add_voxels(HIDDEN, hidden)
        if box is not None and model is not None:
            self.set_storage_box(model, box)
        for name, (bin_model, pose) in list(self.bins.items()):
            self.set_bin(name, bin_model, pose)

    @contextmanager
    def hidden_cleared(self, points: Sequence[np.ndarray], radius: float) -> Iterator[None]:
        """For its duration, the hidden space less its columns within ``radius`` of each of
        ``points`` (x, y first): a drive whose start or goal stands in the unseen space behind
        what was seen (a drop point beyond the box) plans with the rest of it still in the way,
        the unseen back of a person beside the way among it (wild seed 151 try 7: with all of
        it left out, the way went round behind a person, and the arm met them at 59 N)."""
        hidden = self.hidden
        if hidden is None or not len(hidden):
            yield
            return
        xy = hidden.centres()[:, :2]
        near = np.zeros(len(xy), dtype=bool)
        for point in points:
            near |= np.linalg.norm(xy - np.asarray(point, float)[:2], axis=1) < radius
        if not near.any():
            yield
            return
        self._remove(HIDDEN)
        if not near.all():
            self._add_voxels(HIDDEN, VoxelMap(hidden.keys[~near], hidden.voxel))
        try:
            yield
        finally:
            self._remove(HIDDEN)
            self._add_voxels(HIDDEN, hidden)

    def _off_robot(self, voxels: VoxelMap, q: np.ndarray | None) -> VoxelMap:
        """``voxels`` less those on the robot itself at ``q``."""
        if q is None or not len(voxels):
            return voxels
        on_robot = inside_boxes(voxels.centres(), self.world.link_boxes(q, SELF_GROW_M))
        return VoxelMap(voxels.keys[~on_robot], voxels.voxel)

    def set_storage_box(self, model: StorageBoxModel, pose: Pose) -> None:
        """The storage box at ``pose`` (from its marker): bottom and walls, ``storage_box#k``."""
        self._remove(BOX)
        for k, (centre, half, quat) in enumerate(model.walls(pose)):
            self._add_box(BOX, f"{BOX}#{k}", centre, half, quat)
        self.box_pose, self._box_model = pose, model

    def set_bin(self, name: str, model: StorageBoxModel, pose: Pose) -> None:
        """A bin at ``pose`` (from its marker), floor and walls ``bin:NAME#k``: kept like the
        storage box through every later update, so every motion plans round its walls. A
        fixture (:class:`~top_app.planning.fixture_model.FixtureModel`: its block and post
        for walls) is kept the same way."""
        base = f"{BIN_PREFIX}{name}"
        self._remove(base)
        for k, (centre, half, quat) in enumerate(model.walls(pose)):
            self._add_box(base, f"{base}#{k}", centre, half, quat)
        self.bins[name] = (model, pose)

    def known_regions(self) -> list[ExcludeBox]:
        """Regions modelled other than by voxels (the storage box, the bins), for the path
        watch."""
        known = list(self.bins.values())
        if self.box_pose is not None and self._box_model is not None:
            known.append((self._box_model, self.box_pose))
        return [
            ExcludeBox(pose.position, np.array(model.size) / 2, pose.heading, 0.03)
            for model, pose in known
        ]

    def table_parts(self) -> set[str]:
        """The obstacle names of every remembered table's top and legs."""
        return {n for i in range(len(self.tables)) for n in self.names(_table_name(i))}

    def names(self, base: str) -> list[str]:
        """Every obstacle name belonging to ``base`` (the storage box has several parts)."""
        return list(self._parts.get(base, []))

    def attach(self, held: HeldObject) -> None:
        self.world.attach_box(held.half_extents(), held.pose_in_cup())
        self.held = held

    def detach(self) -> None:
        self.world.detach()
        self.held = None

    def close(self) -> None:
        self.world.close()
