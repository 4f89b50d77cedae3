"""What one head RGB-D frame says about the space around the arm: the planning scene's inputs.

The planner must avoid what the robot saw, never what the simulator knows: the table under the
objects (a plane fitted to depth), everything else above the floor and the table as voxels, and
nothing where the target lies (the cup has to touch it). This is the perception half of the
planning scene; :mod:`top_app.planning.scene` turns it into collision geometry.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from top_app.perception.localize import THICKNESS, ObjectEstimate
from top_app.perception.obstacles import ExcludeBox, VoxelMap
from top_app.perception.table_plane import TablePlane
from top_app.perception.table_plane import find_table as fit_table
from top_app.robot.types import CameraFrame

VOXEL_M = 0.015
TARGET_MARGIN_M = 0.015  # kept free around the target's footprint
MASK_DILATE_PX = 9  # the detector's mask grown by this, for depth edge pixels


@dataclass(frozen=True)
class PerceivedScene:
    """The table the target lies on (if one was seen), obstacle voxels, and the frame's time."""

    table: TablePlane | None
    voxels: VoxelMap
    stamp: float
    frame: CameraFrame | None = None  # the frame it came from (what was seen free, too)

    def merge(self, other: PerceivedScene) -> PerceivedScene:
        """Two looks at one scene: the later table (if any) and the union of the voxels."""
        return PerceivedScene(
            other.table or self.table, self.voxels.merge(other.voxels), other.stamp, other.frame
        )


def target_exclusion(estimate: ObjectEstimate, margin: float = TARGET_MARGIN_M) -> ExcludeBox:
    """The region of the target itself: its top face's footprint down to the table."""
    length, width = estimate.extent
    thickness = THICKNESS.get(estimate.label, 0.03)
    top = np.asarray(estimate.position, float)
    centre = top - np.array([0.0, 0.0, thickness / 2])
    half = np.array([length / 2, width / 2, thickness / 2 + 0.01])
    return ExcludeBox(centre, half, float(estimate.yaw), margin)


def perceive_scene(
    frame: CameraFrame,
    *,
    table: TablePlane | None = None,
    target: ObjectEstimate | None = None,
    target_mask: np.ndarray | None = None,
    exclude: list[ExcludeBox] | None = None,
    voxel: float = VOXEL_M,
    find_table: bool = True,
) -> PerceivedScene:
    """The planning scene's inputs from one frame. ``table`` defaults to the plane fitted to
    this frame's depth (unless ``find_table`` is False); the target (its estimate and the
    detector's mask) is left out of the voxels, and so is any region in ``exclude``."""
    if table is None and find_table and not frame.dropped:
        table = fit_table(frame)
    boxes = list(exclude or [])
    masks: list[np.ndarray] = []
    if target is not None:
        boxes.append(target_exclusion(target))
    if target_mask is not None:
        kernel = np.ones((MASK_DILATE_PX, MASK_DILATE_PX), np.uint8)
        masks.append(cv2.dilate(target_mask.astype(np.uint8), kernel).astype(bool))
    if frame.dropped or frame.depth is None:
        voxels = VoxelMap(np.zeros(0, dtype=np.int64), voxel)
    else:
        voxels = VoxelMap.from_frame(frame, table, [*boxes, *masks], voxel)
    return PerceivedScene(table, voxels, frame.stamp, None if frame.dropped else frame)
