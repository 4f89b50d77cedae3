"""The close look's disc locator: re-locate a small round object (a coin) from the hover.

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

from top_app.perception.close_look.plane import ray_on_plane
from top_app.perception.pointcloud import project
from top_app.robot.types import CameraFrame

SEARCH_M = 0.03  # how far from the first estimate the object may be
MIN_SUPPORT = 0.45  # share of the outline that must show a radial edge
#: or, for a faint outline (an embossed coin's rim), a body that stands out from the ring
#: around it by this many of the ring's standard deviations per channel (wood grain: under 2)
MIN_CONTRAST = 3.0
RADIUS_RANGE = (0.75, 1.3)  # of the expected radius in pixels
#: the circle finder's edge threshold (Canny's upper one), then a softer one where that finds
#: no circle near the estimate: the outline must still pass the support or contrast check
CANNY_HIGH = (40, 28)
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


class _Edges:
    """The lightness gradient of one image, and how much of a circle's outline it supports."""

    def __init__(self, smooth: np.ndarray) -> None:
        image = smooth.astype(np.float32)
        self.gx = cv2.Sobel(image, cv2.CV_32F, 1, 0, ksize=3) / 8.0
        self.gy = cv2.Sobel(image, cv2.CV_32F, 0, 1, ksize=3) / 8.0
        self.mag = np.hypot(self.gx, self.gy)
        self.strong = max(MIN_EDGE, float(np.percentile(self.mag, 90)))
        a = np.linspace(0.0, 2 * math.pi, OUTLINE_SAMPLES, endpoint=False)
        self.cos, self.sin = np.cos(a), np.sin(a)

    def support(self, circles: np.ndarray) -> np.ndarray:
        """Per circle (rows u, v, r): the share of its outline samples whose gradient is strong
        and points along the radius (in or out: a coin may be lighter or darker than the
        table). Samples outside the image count as unsupported."""
        c = np.atleast_2d(circles)
        h, w = self.mag.shape
        x = c[:, :1] + c[:, 2:] * self.cos
        y = c[:, 1:2] + c[:, 2:] * self.sin
        inside = (x >= 0) & (x <= w - 1) & (y >= 0) & (y <= h - 1)
        xi = np.clip(np.round(x).astype(int), 0, w - 1)
        yi = np.clip(np.round(y).astype(int), 0, h - 1)
        g = self.mag[yi, xi]
        radial = np.abs(self.gx[yi, xi] * self.cos + self.gy[yi, xi] * self.sin)
        ok = inside & (g > self.strong) & (radial > 0.8 * np.maximum(g, 1e-6))
        return ok.mean(axis=1)

    def best_near(self, circle: tuple[float, float, float], expected: float) -> np.ndarray:
        """The best-supported circle within 4 pixels and 15 % of the expected radius of
        ``circle``: Hough's peaks and radii are coarse, an embossed coin's relief misleads."""
        du = np.arange(-4.0, 4.5, 1.0)
        radii = expected * np.arange(0.85, 1.16, 0.05)
        uu, vv, rr = np.meshgrid(circle[0] + du, circle[1] + du, radii, indexing="ij")
        grid = np.column_stack([uu.ravel(), vv.ravel(), rr.ravel()])
        support = self.support(grid)
        return grid[support >= support.max() - 1e-9].mean(axis=0)  # the middle of a tie

    def climb(self, circle: tuple[float, float, float], expected: float) -> np.ndarray:
        """:meth:`best_near` repeated from its own answer (a peak up to 12 pixels off)."""
        best = np.asarray(circle, float)
        for _ in range(3):
            step = self.best_near((best[0], best[1], best[2]), expected)
            if np.allclose(step[:2], best[:2]):
                break
            best = step
        return best


def _standing_out(rgb: np.ndarray, circle: np.ndarray, expected: float) -> np.ndarray:
    """The disc of the expected radius near ``circle`` whose body stands out most from the
    ring around it: a coarse search within 8 pixels, then a fine one around its best."""
    best = np.array([circle[0], circle[1], expected])
    for span, step in ((8, 2), (2, 1)):
        offsets = range(-span, span + 1, step)
        grid = [best + np.array([du, dv, 0.0]) for du in offsets for dv in offsets]
        best = max(grid, key=lambda c: _contrast(rgb, c))
    return best


def _contrast(rgb: np.ndarray, circle: np.ndarray) -> float:
    """How far the disc's inner part differs in colour (Lab) from a ring around it, each
    channel in the ring's standard deviations: a coin stands out, a circle in wood grain
    does not."""
    u, v, r = (float(x) for x in circle)
    h, w = rgb.shape[:2]
    x0, x1 = max(int(u - 1.8 * r), 0), min(int(u + 1.8 * r) + 1, w)
    y0, y1 = max(int(v - 1.8 * r), 0), min(int(v + 1.8 * r) + 1, h)
    lab = cv2.cvtColor(np.ascontiguousarray(rgb[y0:y1, x0:x1]), cv2.COLOR_RGB2LAB)
    yy, xx = np.mgrid[y0:y1, x0:x1]
    d = np.hypot(xx - u, yy - v)
    inner, ring = lab[d < 0.7 * r].astype(float), lab[(d > 1.2 * r) & (d < 1.7 * r)].astype(float)
    if len(inner) < 10 or len(ring) < 10:
        return 0.0
    # per channel: a brass coin on wood differs most in b* (yellow), while the grain's
    # lightness swings would drown that in a plain colour distance
    return float(np.linalg.norm((inner.mean(0) - ring.mean(0)) / (ring.std(0) + 1.0)))


def _fit_outline(
    edges: _Edges, c: tuple[float, float, float], expected: float
) -> tuple[float, float, float]:
    """Sub-pixel circle: along rays from the Hough centre, the strongest radial edge near the
    ``expected`` radius (weighted towards it, so an embossed coin's inner relief ring loses to
    its rim), then a least-squares (Kasa) circle through those points, refitted once without
    the points more than 1.5 pixels off it (a finger's edge, grain)."""
    u, v, _ = c
    gx, gy = edges.gx, edges.gy
    h, w = edges.mag.shape
    pts = []
    radii = np.linspace(RADIUS_RANGE[0] * expected, RADIUS_RANGE[1] * expected, 25)
    prefer = np.exp(-(((radii - expected) / (0.15 * expected)) ** 2))
    for a in np.linspace(0.0, 2 * math.pi, 2 * OUTLINE_SAMPLES, endpoint=False):
        cu, cv_ = math.cos(a), math.sin(a)
        xs, ys = u + radii * cu, v + radii * cv_
        ok = (xs >= 0) & (xs <= w - 1) & (ys >= 0) & (ys <= h - 1)
        if not ok.all():
            continue
        xi, yi = np.round(xs).astype(int), np.round(ys).astype(int)
        radial = np.abs(gx[yi, xi] * cu + gy[yi, xi] * cv_)
        k = int(np.argmax(radial * prefer))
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
    near: list[np.ndarray] = []
    for canny in CANNY_HIGH:  # a smooth coin on wood has a faint outline: look again, softer
        circles = cv2.HoughCircles(
            smooth,
            cv2.HOUGH_GRADIENT,
            dp=1,
            minDist=max(expected / 2, 3.0),
            param1=canny,
            param2=8,
            minRadius=max(int(RADIUS_RANGE[0] * expected), 2),
            maxRadius=math.ceil(RADIUS_RANGE[1] * expected),
        )
        if circles is not None:
            near = [c for c in circles[0] if math.hypot(c[0] - u0, c[1] - v0) <= window]
        if near:
            break
    if not near:
        return None
    edges = _Edges(smooth)
    best = np.array([edges.climb(tuple(float(x) for x in c), expected) for c in near])
    rated = edges.support(best)
    k = int(np.argmax(rated - 1e-4 * np.hypot(best[:, 0] - u0, best[:, 1] - v0)))
    circle, support = best[k], float(rated[k])
    if support < min_support:  # a faint outline (an embossed rim): is there a disc's body?
        circle = _standing_out(frame.rgb, circle, expected)
        support = float(edges.support(circle)[0])
        if _contrast(frame.rgb, circle) < MIN_CONTRAST:
            return None
    # sub-pixel: a least-squares fit to the outline, kept where it agrees
    u, v, r = (float(x) for x in circle)
    fit = _fit_outline(edges, (u, v, r), expected)
    in_range = RADIUS_RANGE[0] * expected <= fit[2] <= RADIUS_RANGE[1] * expected
    if in_range and math.hypot(fit[0] - u, fit[1] - v) < 2.0:
        u, v, r = fit
    position = ray_on_plane(frame, u, v, prior, normal)
    if position is None:
        return None
    return DiscFix(position, (u, v), r, float(expected), support, len(near))
