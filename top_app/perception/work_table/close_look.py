"""A closer look at one bolt on the work table: the scan's 1.4 mm pixels put a bolt's head
some 1.5 mm off either way, a third of the head, and a face that catches the head off its
centre holds the bolt off its axis by as much (seed 002: bolts not centred under the gripper
go next to the hole).

The close picture has no bare picture of its own, but the table is a plane: the bare scan's
picture, mapped through the homography the plane induces between the two camera poses, is
what the close camera would see of the bare table. Its difference with the close picture is
the bolt, at the close picture's finer pixels; :func:`bolt_on_table` reads it as the scan's
regions are read.
"""

from __future__ import annotations

import cv2
import numpy as np

from top_app.perception.pointcloud import project
from top_app.perception.work_table.bolts import BoltOnTable, bolt_on_table
from top_app.perception.work_table.on_table import on_table, pixel_to_table
from top_app.perception.work_table.regions import table_regions
from top_app.robot.types import CameraFrame

NEAR_M = 0.006  # the close look's bolt: its head within this of the scan's


def bare_seen_from(bare: CameraFrame, frame: CameraFrame, table_z: float) -> np.ndarray:
    """The bare scan's picture as ``frame``'s camera would see the table's plane."""
    h, w = frame.rgb.shape[:2]
    corners = np.array([[0, 0], [w - 1, 0], [w - 1, h - 1], [0, h - 1]], float)
    on_plane = pixel_to_table(frame, corners, table_z)
    u, v, _ = project(on_plane, bare)
    if not (np.isfinite(u).all() and np.isfinite(v).all()):
        raise ValueError("the close look's view is not on the table's plane")
    homography = cv2.getPerspectiveTransform(
        corners.astype(np.float32), np.stack([u, v], 1).astype(np.float32)
    )
    return cv2.warpPerspective(bare.rgb, homography, (w, h), flags=cv2.INTER_LINEAR |
                               cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_REPLICATE)  # fmt: skip


def closer_bolt(
    bare: CameraFrame,
    frame: CameraFrame,
    table_z: float,
    head: tuple[float, float],
    length_m: float,
    head_h_m: float,
    axis_h_m: float = 0.0,
) -> BoltOnTable | None:
    """The bolt whose head the scan put at ``head`` (map x, y), read again from the close
    picture ``frame``; None where no region there is one bolt."""
    background = bare_seen_from(bare, frame, table_z)
    regions = on_table(frame, table_regions(background, frame.rgb), table_z)
    found = [bolt_on_table(frame, r.region, table_z, length_m, head_h_m, axis_h_m)
             for r in regions]  # fmt: skip
    near = [b for b in found if b is not None and np.hypot(*np.subtract(b.head, head)) <= NEAR_M]
    if not near:
        return None
    return min(near, key=lambda b: float(np.hypot(*np.subtract(b.head, head))))
