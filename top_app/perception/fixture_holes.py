"""Seed 002's fixture seen from above by the hand camera: where each hole is, and whether it
is open, holds a seated bolt, or is covered by something else.

The fixture's marker puts its holes within a couple of millimetres (a degree of the marker's
yaw is 0.3 mm a hole's pitch), which is more than the shank's 1 mm of clearance. The holes go
through the block, so from above each open one shows the bench under it, unlike the block's
top round it: the centroid of those pixels is the hole's centre, to a fraction of a pixel.
A planar rigid fit of the seen centres to the model's corrects the located pose.

After an insertion the picture is compared with the bare fixture's, taken from the same
joint configuration (as the work table's scans are): a hole whose own pixels changed is not
open any more. A seated bolt's head (8.5 mm round over the hole's 7 mm) changes its whole
circle round the hole's centre; a bolt lying across the hole changes a band of it (its
shank's 5 mm, or its head's 5 mm side) and reaches out of the circle, one fallen in head
first only its shank's end; what lies beside a seated head but clear of it does not matter.
The robot counts a hole as filled only when it sees the head there: its count is what it
saw, not what its touch believed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.pointcloud import project
from top_app.perception.work_table.on_table import pixel_footprint_m2, pixel_to_table
from top_app.robot.types import CameraFrame, Pose

#: a pixel is not the block's top where some channel is this far from the block's colour
#: (0..255), and it has changed since the bare picture where some channel moved this far: a
#: hole seen at an angle shows its shaded walls, 15 to 30 darker than the lit top
THRESHOLD = 12
#: the window searched round a hole's predicted centre: its half side plus this
SEARCH_M = 0.004
OPEN_SHARE = 0.6  # a hole showing this share of its area (of the bench under it) is open
#: after an insertion, a hole is still open where less than this share of it changed
CHANGED_SHARE = 0.5
#: a seated head changed this share of its circle (the head's, a little inside its edge)
SEATED_SHARE = 0.9
HEAD_CIRCLE_SHARE = 0.9
#: and a ring round the head's circle (this far out of its edge) stayed as it was, but for
#: this share: a bolt lying across the hole, its head over it, reaches out through the ring
RING_M = (0.001, 0.003)
RING_SHARE = 0.08


@dataclass(frozen=True)
class HoleView:
    """One hole as the camera saw it."""

    index: int
    state: str  # "open" | "seated" | "covered"
    centre: tuple[float, float] | None  # its centre seen (map x, y): open holes only
    open_share: float  # the share of its area that showed the bench (or, after, unchanged)

    def summary(self) -> dict[str, Any]:
        centre = None if self.centre is None else [round(v, 5) for v in self.centre]
        return {"hole": self.index, "state": self.state, "centre": centre,
                "open_share": round(self.open_share, 2)}  # fmt: skip


def _pixels_per_m(frame: CameraFrame, uv: tuple[float, float], top_z: float) -> float:
    return 1.0 / math.sqrt(pixel_footprint_m2(frame, uv, top_z))


def _block_colour(rgb: np.ndarray, uv: np.ndarray, inner_px: np.ndarray) -> np.ndarray:
    """The block's top's colour: the median over rings round the holes, between each hole's
    edge and half way to the next (what lies there is the block)."""
    h, w = rgb.shape[:2]
    ys, xs = np.mgrid[0:h, 0:w]
    ring = np.zeros((h, w), bool)
    for (u, v), r in zip(uv, inner_px, strict=True):
        d = np.hypot(xs - u, ys - v)
        ring |= (d > 1.3 * r) & (d < 1.8 * r)
    return np.median(rgb[ring].reshape(-1, 3), axis=0)


def _window(shape, u: float, v: float, half: float) -> tuple[slice, slice]:
    h, w = shape[:2]
    x0, x1 = max(0, int(u - half)), min(w, math.ceil(u + half) + 1)
    y0, y1 = max(0, int(v - half)), min(h, math.ceil(v + half) + 1)
    return slice(y0, y1), slice(x0, x1)


def open_holes(
    frame: CameraFrame, holes_map: np.ndarray, hole_m: float, top_z: float
) -> list[HoleView]:
    """Each predicted hole (map N x 3, on the block's top) as seen: open, with its centre,
    where the pixels near it unlike the block's top cover ``OPEN_SHARE`` of a hole's area
    (the component nearest the prediction); covered otherwise."""
    rgb = frame.rgb.astype(np.int16)
    u, v, _ = project(np.asarray(holes_map, float), frame)
    uv = np.stack([u, v], 1)
    scale = np.array([_pixels_per_m(frame, (a, b), top_z) if np.isfinite(a) else np.nan
                      for a, b in uv])  # fmt: skip
    seen = np.isfinite(scale)
    if not seen.any():
        return [HoleView(k, "covered", None, 0.0) for k in range(len(uv))]
    colour = _block_colour(rgb, uv[seen], scale[seen] * hole_m / 2)
    unlike = (np.abs(rgb - colour).max(axis=2) > THRESHOLD).astype(np.uint8)
    views = []
    for k, ((a, b), s) in enumerate(zip(uv, scale, strict=True)):
        if not np.isfinite(s):
            views.append(HoleView(k, "covered", None, 0.0))
            continue
        rows, cols = _window(rgb.shape, a, b, s * (hole_m / 2 + SEARCH_M))
        patch = unlike[rows, cols]
        n, _, stats, centroids = cv2.connectedComponentsWithStats(patch, connectivity=8)
        best, share = None, 0.0
        if n > 1:
            local = np.array([a - cols.start, b - rows.start])
            j = 1 + int(np.argmin(np.hypot(*(centroids[1:] - local).T)))
            share = float(stats[j, cv2.CC_STAT_AREA]) / (s * hole_m) ** 2
            if share >= OPEN_SHARE:
                best = centroids[j] + [cols.start, rows.start]
        if best is None:
            views.append(HoleView(k, "covered", None, min(share, 1.0)))
            continue
        x, y = pixel_to_table(frame, np.array([best]), top_z)[0][:2]
        views.append(HoleView(k, "open", (float(x), float(y)), min(share, 1.0)))
    return views


def corrected_pose(pose: Pose, predicted_map: np.ndarray, views: list[HoleView]) -> Pose | None:
    """The fixture's pose moved and turned in the table's plane so the model's holes
    (``predicted_map``, from ``pose``) fall on the open ones seen: a least-squares rigid fit
    (Kabsch in 2-D); None with fewer than three holes seen."""
    pairs = [(predicted_map[v.index][:2], v.centre) for v in views if v.centre is not None]
    if len(pairs) < 3:
        return None
    a = np.array([p for p, _ in pairs], float)
    b = np.array([q for _, q in pairs], float)
    ca, cb = a.mean(0), b.mean(0)
    m = (a - ca).T @ (b - cb)
    angle = math.atan2(m[0, 1] - m[1, 0], m[0, 0] + m[1, 1])
    c, s = math.cos(angle), math.sin(angle)
    r2 = np.array([[c, -s], [s, c]])
    t = cb - r2 @ ca
    position = np.asarray(pose.position, float).copy()
    position[:2] = r2 @ position[:2] + t
    turned = Rotation.from_euler("z", angle) * Rotation.from_quat(pose.quaternion)
    return Pose(position, turned.as_quat())


def hole_states(
    frame: CameraFrame,
    bare_rgb: np.ndarray,
    holes_map: np.ndarray,
    hole_m: float,
    head_d_m: float,
    top_z: float,
) -> list[HoleView]:
    """Each hole after insertions, against the bare fixture's picture from the same pose:
    open (less than ``CHANGED_SHARE`` of the hole changed), seated (``SEATED_SHARE`` of the
    head's circle round the hole's centre changed: what lies beside it does not matter) or
    covered."""
    now, before = frame.rgb.astype(np.int16), np.asarray(bare_rgb).astype(np.int16)
    changed = (np.abs(now - before).max(axis=2) > THRESHOLD).astype(np.uint8)
    u, v, _ = project(np.asarray(holes_map, float), frame)
    h, w = changed.shape
    ys, xs = np.mgrid[0:h, 0:w]
    views = []
    for k, (a, b) in enumerate(zip(u, v, strict=True)):
        if not (np.isfinite(a) and np.isfinite(b)):
            views.append(HoleView(k, "covered", None, 0.0))
            continue
        s = _pixels_per_m(frame, (a, b), top_z)
        d = np.hypot(xs - a, ys - b)
        hole = (np.abs(xs - a) <= s * hole_m / 2) & (np.abs(ys - b) <= s * hole_m / 2)
        share = float(changed[hole].mean()) if hole.any() else 0.0
        if share < CHANGED_SHARE:
            views.append(HoleView(k, "open", None, 1.0 - share))
            continue
        # a seated head covers its whole circle and nothing round it; a bolt lying across the
        # hole covers a band of the circle (its shank's 5 mm, or its head's 5 mm side) and
        # reaches out through the ring, one fallen in on its head shows only its shank's end
        r = s * head_d_m / 2
        disc = d <= HEAD_CIRCLE_SHARE * r
        ring = (d >= r + s * RING_M[0]) & (d <= r + s * RING_M[1])
        head = float(changed[disc].mean()) if disc.any() else 0.0
        round_it = float(changed[ring].mean()) if ring.any() else 1.0
        seated = head >= SEATED_SHARE and round_it <= RING_SHARE
        views.append(HoleView(k, "seated" if seated else "covered", None, 1.0 - share))
    return views
