"""A close look with the hand camera: re-locate a small round object (a coin) from the hover.

Why: from the head camera, 0.5 to 1 m away, a 23 mm coin is 20 pixels wide and the depth of a
shiny coin is missing, so its first estimate can be a centimetre off, and the cup (18 mm) must
land within a few millimetres of its centre to seal. From the hover the hand camera sees the
coin 30 pixels wide, but it has no depth and the head detector, trained on head-camera views,
fires on wood grain there. So this is a dedicated close-range locator with a strong prior: the
object's size is known, and the plane it lies on is known from the first estimate, which fixes
the expected radius in pixels and, by intersecting the pixel's ray with that plane, the 3D
centre. Circles come from OpenCV's Hough transform on the lightness channel and are rated by how
much of their outline has a radial brightness edge; the best one near the prior wins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from top_app.perception.pointcloud import camera_to_map, project
from top_app.robot.types import CameraFrame

SEARCH_M = 0.03  # how far from the first estimate the object may be
MIN_SUPPORT = 0.45  # share of the outline that must show a radial edge
RADIUS_RANGE = (0.75, 1.3)  # of the expected radius in pixels
OUTLINE_SAMPLES = 48
MIN_EDGE = 2.0  # lightness change per pixel that counts as an edge (wood grain: about 1)


@dataclass(frozen=True)
class DiscFix:
    """The re-located centre of a disc's top face (map frame) and what it rests on."""

    position: np.ndarray
    pixel: tuple[float, float]
    radius_px: float
    expected_radius_px: float
    support: float  # share of the outline with a radial edge, 0..1
    candidates: int  # circles considered near the prior

    def summary(self) -> dict:
        return {
            "pixel": [round(self.pixel[0], 1), round(self.pixel[1], 1)],
            "radius_px": round(self.radius_px, 1),
            "expected_radius_px": round(self.expected_radius_px, 1),
            "support": round(self.support, 3),
            "candidates": self.candidates,
        }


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


def _support(gx: np.ndarray, gy: np.ndarray, mag: np.ndarray, c: tuple[float, float, float]):
    """Share of outline samples whose brightness gradient is strong and points along the
    radius (in or out: a coin may be lighter or darker than the table)."""
    u, v, r = c
    h, w = mag.shape
    a = np.linspace(0.0, 2 * math.pi, OUTLINE_SAMPLES, endpoint=False)
    cu, cv_ = np.cos(a), np.sin(a)
    xs = np.clip(np.round(u + r * cu).astype(int), 0, w - 1)
    ys = np.clip(np.round(v + r * cv_).astype(int), 0, h - 1)
    inside = (u + r * cu >= 0) & (u + r * cu < w) & (v + r * cv_ >= 0) & (v + r * cv_ < h)
    g = mag[ys, xs]
    radial = np.abs(gx[ys, xs] * cu + gy[ys, xs] * cv_) / np.maximum(g, 1e-6)
    strong = g > max(MIN_EDGE, float(np.percentile(mag, 90)))
    return float(np.mean(inside & strong & (radial > 0.8)))


def _fit_outline(
    gx: np.ndarray, gy: np.ndarray, mag: np.ndarray, c: tuple[float, float, float]
) -> tuple[float, float, float]:
    """Sub-pixel circle: along rays from the Hough centre, the strongest radial edge within
    30 % of the radius, then a least-squares (Kasa) circle through those points, refitted once
    without the points more than 1.5 pixels off it (a finger's edge, grain)."""
    u, v, r = c
    h, w = mag.shape
    pts = []
    radii = np.linspace(0.7 * r, 1.3 * r, 25)
    for a in np.linspace(0.0, 2 * math.pi, 2 * OUTLINE_SAMPLES, endpoint=False):
        cu, cv_ = math.cos(a), math.sin(a)
        xs, ys = u + radii * cu, v + radii * cv_
        ok = (xs >= 0) & (xs <= w - 1) & (ys >= 0) & (ys <= h - 1)
        if not ok.all():
            continue
        xi, yi = np.round(xs).astype(int), np.round(ys).astype(int)
        radial = np.abs(gx[yi, xi] * cu + gy[yi, xi] * cv_)
        k = int(np.argmax(radial))
        if radial[k] > MIN_EDGE and 0 < k < len(radii) - 1:
            pts.append((xs[k], ys[k]))
    if len(pts) < OUTLINE_SAMPLES // 2:
        return c
    xy = np.array(pts)
    for _ in range(2):
        a_mat = np.column_stack([2 * xy[:, 0], 2 * xy[:, 1], np.ones(len(xy))])
        b = (xy**2).sum(axis=1)
        (cx, cy, k0), *_ = np.linalg.lstsq(a_mat, b, rcond=None)
        radius = math.sqrt(max(k0 + cx * cx + cy * cy, 0.0))
        residual = np.abs(np.hypot(xy[:, 0] - cx, xy[:, 1] - cy) - radius)
        keep = residual < 1.5
        if keep.sum() < OUTLINE_SAMPLES // 2:
            return c
        xy = xy[keep]
    return float(cx), float(cy), float(radius)


def locate_disc(
    frame: CameraFrame,
    prior: np.ndarray,
    normal: np.ndarray,
    diameter_m: float,
    search_m: float = SEARCH_M,
    min_support: float = MIN_SUPPORT,
) -> DiscFix | None:
    """The disc of ``diameter_m`` lying on the plane through ``prior`` (the first estimate of
    its top centre) with ``normal``, as seen in ``frame`` (a camera without depth); None when
    no circle near the prior has enough outline."""
    if frame.dropped or frame.rgb is None:
        return None
    prior = np.asarray(prior, float)
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    u0, v0, z0 = (float(x[0]) for x in project(prior[None], frame))
    if not (np.isfinite(u0) and z0 > 0.02):
        return None
    fx = frame.info.fx
    expected = fx * diameter_m / 2 / z0
    window = fx * search_m / z0
    light = cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2LAB)[..., 0]
    smooth = cv2.GaussianBlur(light, (5, 5), 1.5)
    circles = cv2.HoughCircles(
        smooth,
        cv2.HOUGH_GRADIENT,
        dp=1,
        minDist=max(expected, 4.0),
        param1=40,
        param2=8,
        minRadius=max(int(RADIUS_RANGE[0] * expected), 2),
        maxRadius=math.ceil(RADIUS_RANGE[1] * expected),
    )
    if circles is None:
        return None
    near = [c for c in circles[0] if math.hypot(c[0] - u0, c[1] - v0) <= window]
    if not near:
        return None
    gx = cv2.Sobel(smooth.astype(np.float32), cv2.CV_32F, 1, 0, ksize=3) / 8.0
    gy = cv2.Sobel(smooth.astype(np.float32), cv2.CV_32F, 0, 1, ksize=3) / 8.0
    mag = np.hypot(gx, gy)
    rated = [(_support(gx, gy, mag, tuple(map(float, c))), c) for c in near]
    support, best = max(rated, key=lambda sc: (sc[0], -math.hypot(sc[1][0] - u0, sc[1][1] - v0)))
    if support < min_support:
        return None
    u, v, r = _fit_outline(gx, gy, mag, tuple(float(x) for x in best))
    if not RADIUS_RANGE[0] * expected <= r <= RADIUS_RANGE[1] * expected:
        return None
    position = ray_on_plane(frame, u, v, prior, normal)
    if position is None:
        return None
    return DiscFix(position, (u, v), r, float(expected), support, len(near))
