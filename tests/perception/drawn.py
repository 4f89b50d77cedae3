"""Drawn hand-camera pictures for the close look's locators: a grainy table seen straight down
by the hand camera, with the face to find drawn at a known place."""

from __future__ import annotations

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from top_app.robot.types import CameraFrame, CameraInfo, Pose

INFO = CameraInfo(320, 240, 210.0, 210.0, 160.0, 120.0, near=0.01, far=2.0)
UP = np.array([0.0, 0.0, 1.0])


def grain(rng: np.random.Generator) -> np.ndarray:
    """Wood-like streaks: noise blurred far more along the rows than across them."""
    noise = rng.normal(0, 18, (240, 320)).astype(np.float32)
    return cv2.GaussianBlur(noise, (0, 0), sigmaX=9.0, sigmaY=1.5)


def wood(rng: np.random.Generator) -> np.ndarray:
    g = grain(rng)
    return np.clip(np.stack([150 + g, 105 + g, 70 + g], -1), 0, 255).astype(np.uint8)


def looking_down(height: float) -> Pose:
    """A camera ``height`` above the origin looking straight down (optical z = -map z)."""
    quat = Rotation.from_euler("x", 180, degrees=True).as_quat()
    return Pose(np.array([0.0, 0.0, height]), quat)


def pixel(point: np.ndarray, z: float) -> tuple[float, float]:
    """Where a point of the table (map x, y) appears: optical x = map x, optical y = -map y."""
    return INFO.fx * point[0] / z + INFO.cx, INFO.fy * -point[1] / z + INFO.cy


def corners(centre: np.ndarray, yaw_deg: float, size: tuple[float, float]) -> np.ndarray:
    """A rectangle's corners on the table (map x, y)."""
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    half = np.array(size) / 2
    local = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * half
    return centre[:2] + local @ np.array([[c, s], [-s, c]])


def fill(image: np.ndarray, points: np.ndarray, z: float, colour) -> None:
    """Fill a polygon of table points, anti-aliased to a sixteenth of a pixel."""
    px = np.array([pixel(p, z) for p in points]) * 16
    cv2.fillConvexPoly(image, np.round(px).astype(np.int32), colour, cv2.LINE_AA, shift=4)


def frame(image: np.ndarray, z: float) -> CameraFrame:
    return CameraFrame(image, None, INFO, looking_down(z), 0.0)
