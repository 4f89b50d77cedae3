"""Obstacles from depth: a sparse voxel map of what the planner must avoid.

The planning scene is built from what the head camera saw, like the thesis's octomap: every
depth point becomes an occupied voxel, except the ones the planner must be allowed to reach or
models otherwise: the floor (a box of its own), the table top the object lies on (its collision
box comes from :mod:`table_plane`) and the target object itself with a margin (the cup has to
touch it). Voxels are integer keys, so building, merging and lookups are ``np.unique`` /
``np.searchsorted`` on int64 arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from top_app.perception.pointcloud import depth_to_points
from top_app.perception.table_plane import TablePlane
from top_app.robot.types import CameraFrame

_BITS = 21  # bits per axis in a packed key: +-2^20 voxels, +-15 km at 1.5 cm
_OFF = 1 << (_BITS - 1)
_MASK = (1 << _BITS) - 1


@dataclass(frozen=True)
class ExcludeBox:
    """A region to keep free: a box at ``centre`` with ``half_extents``, turned ``yaw`` (rad)
    about the map's z and grown by ``margin`` on every side (the target object's footprint)."""

    centre: np.ndarray
    half_extents: np.ndarray
    yaw: float = 0.0
    margin: float = 0.02

    def contains(self, points: np.ndarray) -> np.ndarray:
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        rel = np.asarray(points, dtype=float).reshape(-1, 3) - np.asarray(self.centre, float)
        local = np.column_stack(
            [c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1], rel[:, 2]]
        )
        return np.all(np.abs(local) <= np.asarray(self.half_extents, float) + self.margin, axis=1)


#: what ``exclude`` accepts: boxes in the map frame or boolean image masks (HxW) of the frame
Exclusion = ExcludeBox | np.ndarray


def _pack(ijk: np.ndarray) -> np.ndarray:
    ijk = ijk.astype(np.int64) + _OFF
    return (ijk[:, 0] << (2 * _BITS)) | (ijk[:, 1] << _BITS) | ijk[:, 2]


def _unpack(keys: np.ndarray) -> np.ndarray:
    return (
        np.column_stack([(keys >> (2 * _BITS)) & _MASK, (keys >> _BITS) & _MASK, keys & _MASK])
        - _OFF
    )


def keep_mask(
    points: np.ndarray,
    table: TablePlane | Sequence[TablePlane] | None = None,
    boxes: Sequence[ExcludeBox] = (),
    floor_z: float = 0.02,
    table_margin: float = 0.02,
) -> np.ndarray:
    """Which map points are obstacles: not floor (z < ``floor_z``), not part of a table (within
    ``table_margin`` above its plane or anywhere below it, over its outline grown by the same
    margin: the top, its edge and front face), and not inside an exclusion box."""
    keep = points[:, 2] >= floor_z
    tables = [table] if isinstance(table, TablePlane) else list(table or [])
    for t in tables:
        low = t.signed_distance(points) < table_margin
        keep &= ~(low & t.inside(points, margin=table_margin))
    for box in boxes:
        keep &= ~box.contains(points)
    return keep


@dataclass(frozen=True)
class VoxelMap:
    """Occupied voxels of edge ``voxel`` metres as sorted packed integer keys; voxel (i, j, k)
    spans [i, i+1) * voxel along x (and so on) in the map frame."""

    keys: np.ndarray
    voxel: float = 0.015

    @staticmethod
    def from_points(points: np.ndarray, voxel: float = 0.015, min_points: int = 1) -> VoxelMap:
        """Voxels holding at least ``min_points`` of the points (more filters speckle)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        keys, counts = np.unique(_pack(np.floor(pts / voxel)), return_counts=True)
        return VoxelMap(keys[counts >= min_points], voxel)

    @staticmethod
    def from_frame(
        frame: CameraFrame,
        table: TablePlane | Sequence[TablePlane] | None = None,
        exclude: Exclusion | Sequence[Exclusion] | None = None,
        voxel: float = 0.015,
        *,
        floor_z: float = 0.02,
        table_margin: float = 0.02,
        max_range: float = 3.0,
        stride: int = 2,
        min_points: int = 2,
    ) -> VoxelMap:
        """Voxels of one depth image, with floor, table and excluded regions removed.

        ``exclude`` is one exclusion or several: :class:`ExcludeBox` regions in the map frame,
        or boolean masks over the image (e.g. the detector's mask of the target, dilated).
        Depth beyond ``max_range`` is dropped: it is noisy and far from anything the arm does.
        """
        if isinstance(exclude, ExcludeBox | np.ndarray):
            exclude = [exclude]
        exclude = list(exclude or [])
        shape = frame.info.height, frame.info.width
        mask = np.isfinite(frame.depth) & (frame.depth <= max_range)
        for e in exclude:
            if isinstance(e, np.ndarray):
                if e.shape != shape:
                    raise ValueError(f"exclusion mask shape {e.shape} != image {shape}")
                mask &= ~e.astype(bool)
        pts = depth_to_points(frame, mask=mask, stride=stride)
        boxes = [e for e in exclude if isinstance(e, ExcludeBox)]
        pts = pts[keep_mask(pts, table, boxes, floor_z, table_margin)]
        return VoxelMap.from_points(pts, voxel, min_points)

    def __len__(self) -> int:
        return len(self.keys)

    def indices(self) -> np.ndarray:
        """(N, 3) integer voxel indices."""
        return _unpack(self.keys)

    def centres(self) -> np.ndarray:
        """(N, 3) voxel centres in the map frame: boxes of edge ``voxel`` for the planner."""
        return (self.indices() + 0.5) * self.voxel

    def occupied(self, points: np.ndarray) -> np.ndarray:
        """Whether each map point (N, 3) lies in an occupied voxel."""
        q = _pack(np.floor(np.asarray(points, dtype=float).reshape(-1, 3) / self.voxel))
        if len(self.keys) == 0:
            return np.zeros(len(q), dtype=bool)
        pos = np.clip(np.searchsorted(self.keys, q), 0, len(self.keys) - 1)
        return self.keys[pos] == q

    def merge(self, other: VoxelMap) -> VoxelMap:
        """The union of two maps (several views of one scene); voxel sizes must agree."""
        if not np.isclose(self.voxel, other.voxel):
            raise ValueError(f"voxel sizes differ: {self.voxel} vs {other.voxel}")
        return VoxelMap(np.union1d(self.keys, other.keys), self.voxel)

    def without(self, box: ExcludeBox) -> VoxelMap:
        """This map with the voxels whose centres lie in ``box`` cleared (a target seen later)."""
        return VoxelMap(self.keys[~box.contains(self.centres())], self.voxel)

    def count_in(self, box: ExcludeBox) -> int:
        """Number of occupied voxels whose centres lie in ``box``: for checks and tests."""
        return int(box.contains(self.centres()).sum())


def floor_box(
    centre_xy: Sequence[float] = (0.0, 0.0), half_size: float = 5.0, thickness: float = 0.1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre, half_extents, quaternion) of a box whose top face is the floor (z = 0): the
    floor points were dropped from the voxels, so the planner gets the floor as one box."""
    centre = np.array([centre_xy[0], centre_xy[1], -thickness / 2])
    half = np.array([half_size, half_size, thickness / 2])
    return centre, half, np.array([0.0, 0.0, 0.0, 1.0])
