"""Highest first (seed 001, section III-C): pick the uppermost object of the pile.

Objects lower in a pile are covered by others, and a hand going for them meets those or lifts
them along; so each object's surface centre point is taken from the point cloud, the points
within ``RADIUS_M`` of it sampled (against the depth noise of one pixel), and the objects
sorted by the sample's median height above the bin's floor, highest first. The seed's camera
looked straight down, so the smallest depth was the highest; the robot's head looks in at an
angle, so the height is measured in the bin's frame.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from top_app.perception.bin.height_map import BinView
from top_app.perception.pointcloud import depth_to_points
from top_app.robot.types import CameraFrame

RADIUS_M = 0.01


def surface_height(
    frame: CameraFrame, view: BinView, pixel: tuple[float, float], radius_m: float = RADIUS_M
) -> float | None:
    """Median height above the bin's floor of the points within ``radius_m`` of the surface
    point at ``pixel`` (column, row); None where that pixel has no depth."""
    if frame.depth is None:
        return None
    u, v = round(pixel[0]), round(pixel[1])
    h, w = frame.depth.shape
    if not (0 <= v < h and 0 <= u < w) or not np.isfinite(frame.depth[v, u]):
        return None
    z = float(frame.depth[v, u])
    reach = int(np.ceil(radius_m * frame.info.fx / z)) + 1  # the disc's size in pixels
    window = np.zeros((h, w), bool)
    window[max(0, v - reach) : v + reach + 1, max(0, u - reach) : u + reach + 1] = True
    points = depth_to_points(frame, window)
    centre = depth_to_points(frame, _one(h, w, v, u))[0]
    near = points[np.linalg.norm(points - centre, axis=1) <= radius_m]
    local = (near - view.floor.position) @ view.floor.rotation.as_matrix()
    return float(np.median(local[:, 2]))


def highest_first(
    frame: CameraFrame, view: BinView, pixels: Sequence[tuple[float, float]]
) -> list[tuple[int, float]]:
    """(index into ``pixels``, height) of the objects whose centre has depth, highest first."""
    heights = [(i, surface_height(frame, view, px)) for i, px in enumerate(pixels)]
    known = [(i, z) for i, z in heights if z is not None]
    return sorted(known, key=lambda item: -item[1])


def _one(h: int, w: int, v: int, u: int) -> np.ndarray:
    mask = np.zeros((h, w), bool)
    mask[v, u] = True
    return mask
