"""What a depth frame saw along its lines of sight: free space in front of the surface it
measured, and what it did not see at all (outside its image, no return). The path watch asks
it of a new point; the planning scene asks it of what an earlier frame saw, to keep what the
new frame could not see."""

from __future__ import annotations

import numpy as np

from top_app.perception.pointcloud import in_image, project
from top_app.robot.types import CameraFrame

MAX_RANGE_M = 3.0
FREE_MARGIN_M = 0.04  # in front of the reference surface by this much (plus noise) is new


def seen_free(
    points: np.ndarray, reference: CameraFrame, margin_m: float = FREE_MARGIN_M
) -> np.ndarray:
    """Which points lie where ``reference`` (the frame the plan was made from) saw free space:
    inside its image and clearly in front of the surface it measured along that pixel's ray.
    What it could not see (behind an obstacle, outside the image) is not called new: only a
    change in space the robot had seen empty stops a motion. No return counts as free to the
    sensor's range."""
    u, v, z = project(points, reference)
    inside = in_image(u, v, reference.info)
    out = np.zeros(len(points), dtype=bool)
    if not inside.any() or reference.depth is None:
        return out
    rows = np.round(v[inside]).astype(int)
    cols = np.round(u[inside]).astype(int)
    measured = reference.depth[rows, cols].astype(float)
    measured = np.where(np.isfinite(measured), measured, MAX_RANGE_M)
    zi = z[inside]
    out[inside] = zi < measured - (margin_m + 0.01 * zi**2)
    return out


def outside_view(points: np.ndarray, reference: CameraFrame) -> np.ndarray:
    """Which points the reference frame did not see at all: out of its image, behind its
    camera, or where it measured no depth."""
    u, v, z = project(points, reference)
    inside = in_image(u, v, reference.info) & (z > 0)
    out = ~inside
    if inside.any() and reference.depth is not None:
        rows = np.round(v[inside]).astype(int)
        cols = np.round(u[inside]).astype(int)
        out[inside] = ~np.isfinite(reference.depth[rows, cols])
    return out
