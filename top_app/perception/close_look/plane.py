"""The object's plane, which the close look takes as known: the hand camera has no depth, so
a pixel becomes a point by meeting the plane of the first estimate's top face."""

from __future__ import annotations

import numpy as np

from top_app.perception.pointcloud import camera_to_map
from top_app.robot.types import CameraFrame


def ray_on_plane(
    frame: CameraFrame, u: float, v: float, point: np.ndarray, normal: np.ndarray
) -> np.ndarray | None:
    """Where pixel (u, v)'s ray meets the plane through ``point`` with ``normal``."""
    info = frame.info
    direction = np.array([[(u - info.cx) / info.fx, (v - info.cy) / info.fy, 1.0]])
    d = camera_to_map(direction, frame)[0] - frame.pose.position
    denom = float(d @ normal)
    if abs(denom) < 1e-9:
        return None
    t = float((point - frame.pose.position) @ normal) / denom
    return frame.pose.position + t * d if t > 0 else None


def plane_axes(normal: np.ndarray, yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """In-plane axes: ``a`` along ``yaw`` (map x-y), tilted into the plane; ``b`` = n x a."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    ref = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    a = ref - (ref @ n) * n
    a /= np.linalg.norm(a)
    return a, np.cross(n, a)
