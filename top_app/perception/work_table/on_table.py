"""The work table's regions in the map: from a camera frame's pixels to the table's plane.

The seed's camera looks straight down at the table from a fixed height, so a part's area in
pixels is the same anywhere in the picture. The robot's hand camera is put the same way (the
scan pose), but its height follows the table's and the arm's reach; areas are therefore kept
in square metres on the table, so one single-part area serves every scan height. Each pixel's
ray is cut with the table's plane (``z = table_z``, level); a region's area is its pixel count
times the footprint of a pixel at its centroid (exact for a camera square to the table).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from top_app.perception.work_table.regions import Region
from top_app.robot.types import CameraFrame


@dataclass(frozen=True)
class TableRegion:
    """A region as the robot plans with it: its centre on the table (map x, y), its area on
    the table (m^2) and the pixel region it came from."""

    centre: tuple[float, float]
    area_m2: float
    region: Region
    #: its pixels' convex hull on the table (map x, y), for whoever checks what lies in it
    outline: tuple[tuple[float, float], ...] = ()

    def summary(self) -> dict[str, Any]:
        return {
            "centre": [round(v, 4) for v in self.centre],
            "area_cm2": round(1e4 * self.area_m2, 2),
            "area_px": self.region.area_px,
            "outline": [[round(x, 4), round(y, 4)] for x, y in self.outline],
        }


def pixel_to_table(frame: CameraFrame, uv: np.ndarray, table_z: float) -> np.ndarray:
    """Map points (N, 3) where the rays of pixels ``uv`` (N, 2: x, y) meet the level table
    top at ``table_z``; NaN where a ray does not reach it (it points up or along it)."""
    info = frame.info
    uv = np.atleast_2d(np.asarray(uv, float))
    rays = np.stack(
        [(uv[:, 0] - info.cx) / info.fx, (uv[:, 1] - info.cy) / info.fy, np.ones(len(uv))], 1
    )
    world = rays @ frame.pose.rotation.as_matrix().T
    origin = np.asarray(frame.pose.position, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (table_z - origin[2]) / world[:, 2]
    t = np.where(t > 0, t, np.nan)
    return origin + world * t[:, None]


def pixel_footprint_m2(frame: CameraFrame, uv: tuple[float, float], table_z: float) -> float:
    """The table area one pixel at ``uv`` covers (m^2)."""
    u, v = uv
    corners = pixel_to_table(frame, np.array([[u, v], [u + 1, v], [u, v + 1]]), table_z)
    a, b = corners[1] - corners[0], corners[2] - corners[0]
    return float(np.linalg.norm(np.cross(a, b)))


def on_table(frame: CameraFrame, regions: list[Region], table_z: float) -> list[TableRegion]:
    """The regions of a scan on the table: centres and areas in the map; a region whose
    centre's ray misses the table is left out."""
    out = []
    for region in regions:
        centre = pixel_to_table(frame, np.array([region.centroid_px]), table_z)[0]
        if not np.isfinite(centre).all():
            continue
        area = region.area_px * pixel_footprint_m2(frame, region.centroid_px, table_z)
        hull = cv2.convexHull(region.pixels().astype(np.float32)).reshape(-1, 2)
        ring = pixel_to_table(frame, hull, table_z)[:, :2]
        outline = tuple((float(x), float(y)) for x, y in ring[np.isfinite(ring).all(axis=1)])
        out.append(TableRegion((float(centre[0]), float(centre[1])), area, region, outline))
    return out
