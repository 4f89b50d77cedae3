"""A bolt's position, angle and head on the work table, from its region (seed 002, section 3.3).

Seed 002 finds each bolt and its head with a CNN and takes the angle from the two boxes'
centres. This is the classical method the issue allows beside it: a bolt lying on the table is
a long region, one end wider (an M5 cylinder head is 8.5 mm across, its shank 5 mm). The
region's second moments give its axis; its pixels, projected on the axis, give its two ends;
the end whose quarter of the length is wider is the head. A region whose area or length is far
from one bolt's is not one bolt (two lying close together, which the seed names as its main
failure): it is reported as such, never guessed at.

Pixel coordinates are image coordinates (x right, y down); the angle is the direction from
the head to the shank's end, in the image, counter-clockwise as seen (atan2 of -dy, dx).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from top_app.perception.work_table.on_table import pixel_footprint_m2, pixel_to_table
from top_app.perception.work_table.regions import Region

#: the share of the length at each end whose width tells head from shank
END_SHARE = 0.25
#: the widths of the two ends must differ by this share of the wider, or the head is unknown
HEAD_CONTRAST = 0.12


@dataclass(frozen=True)
class BoltPose:
    """One bolt lying on the table, in image coordinates (px, rad)."""

    centre_px: tuple[float, float]  # the middle of its length: where seed 002 grasps
    head_px: tuple[float, float]  # the head's end of the axis, a head's radius in
    angle: float  # from the head towards the shank's end, counter-clockwise as seen
    length_px: float
    head_width_px: float
    shank_width_px: float

    def summary(self) -> dict[str, Any]:
        return {
            "centre_px": [round(v, 1) for v in self.centre_px],
            "head_px": [round(v, 1) for v in self.head_px],
            "angle_deg": round(math.degrees(self.angle), 1),
            "length_px": round(self.length_px, 1),
        }


def _widths(along: np.ndarray, across: np.ndarray, lo: float, hi: float) -> float:
    """The region's width (px) over the pixels whose position along the axis is in [lo, hi]."""
    inside = (along >= lo) & (along <= hi)
    if inside.sum() < 2:
        return 0.0
    span = max(hi - lo, 1.0)
    return float(inside.sum()) / span  # pixels per unit length: the mean width there


def bolt_pose(
    region: Region, *, expected_length_px: float | None = None, tolerance: float = 0.3
) -> BoltPose | None:
    """The bolt a region shows, or None where it is not one bolt lying on its side: shorter
    or longer than ``expected_length_px`` by more than ``tolerance`` of it, or with ends too
    alike to tell the head."""
    pts = region.pixels().astype(float)
    if len(pts) < 10:
        return None
    mean = pts.mean(axis=0)
    centred = pts - mean
    cov = centred.T @ centred / len(pts)
    values, vectors = np.linalg.eigh(cov)
    axis = vectors[:, int(np.argmax(values))]
    normal = np.array([-axis[1], axis[0]])
    along, across = centred @ axis, centred @ normal
    lo, hi = float(along.min()) - 0.5, float(along.max()) + 0.5  # pixel edges, not centres
    length = hi - lo
    if expected_length_px is not None and abs(length - expected_length_px) > (
        tolerance * expected_length_px
    ):
        return None
    end = END_SHARE * length
    w_lo, w_hi = _widths(along, across, lo, lo + end), _widths(along, across, hi - end, hi)
    if abs(w_lo - w_hi) < HEAD_CONTRAST * max(w_lo, w_hi):
        return None
    head_end, tip_end = (lo, hi) if w_lo > w_hi else (hi, lo)
    head_width, shank_width = max(w_lo, w_hi), min(w_lo, w_hi)
    direction = axis if tip_end > head_end else -axis
    centre = mean + axis * (lo + hi) / 2
    head = mean + axis * head_end + direction * head_width / 2
    return BoltPose(
        (float(centre[0]), float(centre[1])),
        (float(head[0]), float(head[1])),
        math.atan2(-direction[1], direction[0]),
        float(length),
        head_width,
        shank_width,
    )


@dataclass(frozen=True)
class BoltOnTable:
    """A bolt as the magnet goes for it (map frame): its head's centre, where seed 002 puts
    the gripper's tip, the direction from head to shank's end, and its length as seen."""

    head: tuple[float, float]
    yaw: float
    length_m: float
    pose: BoltPose

    def summary(self) -> dict[str, Any]:
        return {
            "head": [round(v, 4) for v in self.head],
            "yaw_deg": round(math.degrees(self.yaw), 1),
            "length_mm": round(1e3 * self.length_m, 1),
        }


def bolt_on_table(
    frame,
    region: Region,
    table_z: float,
    length_m: float,
    head_h_m: float,
    axis_h_m: float = 0.0,
) -> BoltOnTable | None:
    """A region of a scan as one bolt lying on the table, or None (not one bolt: see
    :func:`bolt_pose`). The image's axis ends go to the plane of its axis, ``axis_h_m`` over
    the table; the head's centre lies half the model's length less half its head's height from
    their middle, towards the head."""
    px_m = math.sqrt(pixel_footprint_m2(frame, region.centroid_px, table_z))
    pose = bolt_pose(region, expected_length_px=length_m / px_m)
    if pose is None:
        return None
    c = np.asarray(pose.centre_px)
    d = np.array([math.cos(pose.angle), -math.sin(pose.angle)])  # head to tip, image x, y
    ends = np.array([c - d * pose.length_px / 2, c + d * pose.length_px / 2])
    # the axis's ends lie ``axis_h_m`` over the table (a lying bolt's axis, on its head's
    # radius): taken on the table's plane, a point that high 15 cm from the camera's axis is
    # some 2 mm too far out at the scan's height
    head_end, tip_end = pixel_to_table(frame, ends, table_z + axis_h_m)[:, :2]
    if not (np.isfinite(head_end).all() and np.isfinite(tip_end).all()):
        return None
    along = tip_end - head_end
    seen = float(np.linalg.norm(along))
    if seen < 1e-6:
        return None
    # from the middle of the region's length, not from its head's end: a region is longer
    # than its bolt at both ends alike (the edge's blur, a shadow: some 2 mm over a 25 mm
    # bolt at the scan's 1.4 mm pixels), which the middle does not see
    middle = (head_end + tip_end) / 2
    head = middle - along / seen * (length_m - head_h_m) / 2
    yaw = math.atan2(along[1], along[0])
    return BoltOnTable((float(head[0]), float(head[1])), yaw, seen, pose)
