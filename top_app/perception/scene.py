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
from top_app.perception.obstacles import ExcludeBox, VoxelMap, keep_mask
from top_app.perception.pointcloud import depth_to_points
from top_app.perception.table_plane import TablePlane
from top_app.perception.table_plane import find_table as fit_table
from top_app.robot.types import CameraFrame

VOXEL_M = 0.015
TARGET_MARGIN_M = 0.015  # kept free around the target's footprint
MASK_DILATE_PX = 9  # the detector's mask grown by this, for depth edge pixels
SHADOW_M = 0.08  # the unseen space behind what depth shows, taken as occupied
CUT_OFF_ROWS, CUT_OFF_UP_M = 4, 0.25  # obstacles cut off by the image's top edge go on up
CUT_OFF_RANGE_M = 1.5  # only near the robot: far walls at the top of the view are no concern


@dataclass(frozen=True)
class PerceivedScene:
    """The table the target lies on (if one was seen), obstacle voxels, and the frame's time."""

    table: TablePlane | None
    voxels: VoxelMap  # what was seen, and the hidden space taken as occupied behind it
    stamp: float
    frame: CameraFrame | None = None  # the frame it came from (what was seen free, too)
    seen: VoxelMap | None = None  # of ``voxels``, those on surfaces depth showed (None: all)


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
    shadow_m: float = SHADOW_M,
) -> PerceivedScene:
    """The planning scene's inputs from one frame. ``table`` defaults to the plane fitted to
    this frame's depth (unless ``find_table`` is False); the target (its estimate and the
    detector's mask) is left out of the voxels, and so is any region in ``exclude``; the
    unseen space ``shadow_m`` behind what depth shows is taken as occupied."""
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
        seen = VoxelMap.from_frame(frame, table, [*boxes, *masks], voxel)
        voxels = shadow_fill(seen, frame.pose.position, table, boxes, shadow_m)
        voxels = voxels.merge(cut_off_fill(frame, table, boxes, voxel))
        return PerceivedScene(table, voxels, frame.stamp, frame, seen)
    return PerceivedScene(table, voxels, frame.stamp, None if frame.dropped else frame)


def cut_off_fill(
    frame: CameraFrame,
    table: TablePlane | None,
    keep_free: list[ExcludeBox],
    voxel: float,
    rows: int = CUT_OFF_ROWS,
    up_m: float = CUT_OFF_UP_M,
) -> VoxelMap:
    """What rises out of the top of the image: an obstacle seen in its top rows may go on
    above what the camera shows (a mustard bottle taller than the head's view), so the space
    above those points, up to ``up_m``, is taken as occupied."""
    border = np.zeros(frame.depth.shape, dtype=bool)
    border[:rows] = True
    pts = depth_to_points(frame, mask=border)
    pts = pts[keep_mask(pts, table, keep_free)]
    pts = pts[np.linalg.norm(pts - frame.pose.position, axis=1) <= CUT_OFF_RANGE_M]
    if len(pts) == 0:
        return VoxelMap(np.zeros(0, dtype=np.int64), voxel)
    steps = np.arange(0.0, up_m + 1e-9, voxel)
    column = (pts[:, None, :] + np.array([0.0, 0.0, 1.0]) * steps[None, :, None]).reshape(-1, 3)
    return VoxelMap.from_points(column, voxel)


def shadow_fill(
    voxels: VoxelMap,
    eye: np.ndarray,
    table: TablePlane | None,
    keep_free: list[ExcludeBox],
    depth_m: float = SHADOW_M,
) -> VoxelMap:
    """The voxels and the space up to ``depth_m`` behind each along the camera's ray.

    Depth shows the near faces of things only: a path planned through the unseen back of the
    mustard bottle hits it. The hidden space behind each seen voxel is therefore taken as
    occupied (the octomap's unknown-is-occupied), except below the table top and in the regions
    that must stay free (the target)."""
    if len(voxels) == 0:
        return voxels
    centres = voxels.centres()
    rays = centres - np.asarray(eye, dtype=float)
    rays /= np.maximum(np.linalg.norm(rays, axis=1, keepdims=True), 1e-9)
    steps = np.arange(1, int(np.ceil(depth_m / voxels.voxel)) + 1) * voxels.voxel
    behind = (centres[:, None, :] + rays[:, None, :] * steps[None, :, None]).reshape(-1, 3)
    keep = behind[:, 2] > 0.0
    if table is not None:
        keep &= ~((table.signed_distance(behind) < voxels.voxel) & table.inside(behind, 0.02))
    for box in keep_free:
        keep &= ~box.contains(behind)
    return voxels.merge(VoxelMap.from_points(behind[keep], voxels.voxel))
