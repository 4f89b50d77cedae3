"""Blob analysis of the segmented top layer (seed 003, section 2.3).

Each object is a silhouette on the bin's floor, closed into its convex hull: its area,
centroid, major and minor axes (from the second moments: the lines of least and most turning
moment) and its four pivot points,
where the axes leave the silhouette, found by tracing from the centroid outwards as the seed
does. Its top height (a high percentile of its cells, robust to a stray point) says how high
it lies: what the highest-first order sorts by.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from top_app.perception.bin.height_map import HeightMap
from top_app.perception.bin.top_face import cut_by_the_unseen, rectangle, seen_edges_rectangle

TOP_PERCENTILE = 90.0
#: the cells within this of a blob's top are its top face (a box's sides, seen at an angle,
#: lie lower: a box by the bin's near wall came out 103 x 80 mm with them, 34 degrees off)
TOP_BAND_M = 0.006


@dataclass(frozen=True)
class Blob:
    """One object of the top layer, in the bin's frame (m, rad)."""

    label: int
    area_m2: float
    centroid: np.ndarray  # (x, y)
    angle: float  # of the major axis, from the bin's x
    major_m: float  # the silhouette's extent along the major axis, pivot to pivot
    minor_m: float
    pivots: np.ndarray  # (4, 2): major +, major -, minor +, minor -
    top_m: float  # height of its top above the floor
    #: its area over its convex hull's (before the hull filled it): well under 1, it may be
    #: two objects at one height that touch (slices keep only peaks apart)
    solidity: float
    cells: np.ndarray  # (N, 2) rows, columns of its cells
    #: the top face's rectangle (long and short side), where the top is one: the size of the
    #: object as it will hang on the cup (the silhouette takes in the sides the head sees)
    face_m: tuple[float, float] | None = None

    @property
    def major_axis(self) -> np.ndarray:
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    @property
    def minor_axis(self) -> np.ndarray:
        return np.array([-math.sin(self.angle), math.cos(self.angle)])

    def summary(self) -> dict:
        return {
            "label": self.label,
            "area_cm2": round(1e4 * self.area_m2, 2),
            "centroid": [round(float(v), 4) for v in self.centroid],
            "angle_deg": round(math.degrees(self.angle), 1),
            "major_mm": round(1000 * self.major_m, 1),
            "minor_mm": round(1000 * self.minor_m, 1),
            "top_mm": round(1000 * self.top_m, 1),
            "solidity": round(self.solidity, 3),
        }


def blobs(labels: np.ndarray, heights: HeightMap, min_area_m2: float = 0.0) -> list[Blob]:
    """The blobs of ``labels`` (on ``heights``' grid), those under ``min_area_m2`` left out."""
    out = []
    cell = heights.cell_m
    fillable = np.isnan(heights.heights) | (np.nan_to_num(heights.heights) > 0)
    for k in range(1, int(labels.max()) + 1):
        own = labels == k
        mask = _hull(own, (labels == 0) & fillable)
        rows, cols = np.nonzero(mask)
        area = len(rows) * cell * cell
        if len(rows) < 3 or area < min_area_m2:
            continue
        xy = heights.to_bin(rows, cols)
        centroid = xy.mean(axis=0)
        z_own = heights.heights[own]
        top = float(np.percentile(z_own[np.isfinite(z_own)], TOP_PERCENTILE)) if own.any() else 0
        face = own & (np.nan_to_num(heights.heights, nan=-1.0) >= top - TOP_BAND_M)
        face_rows, face_cols = np.nonzero(face)
        rect = None
        if len(face_rows) >= 3:  # the top face alone: the sides the head sees widen the blob
            if cut_by_the_unseen(face, heights.heights):
                rect = seen_edges_rectangle(face, heights.heights, heights.to_bin, cell)
            else:
                rect = rectangle(heights.to_bin(face_rows, face_cols), cell)
        angle = None if rect is None else rect[0]
        if angle is None:
            cov = np.cov((xy - centroid).T)
            values, vectors = np.linalg.eigh(cov)
            major = vectors[:, int(np.argmax(values))]
            angle = math.atan2(float(major[1]), float(major[0]))
        angle = (angle + math.pi / 2) % math.pi - math.pi / 2  # an axis has no sign
        major = np.array([math.cos(angle), math.sin(angle)])
        pivots = np.array(
            [_trace(mask, heights, centroid, d) for d in (major, -major)]
            + [_trace(mask, heights, centroid, d) for d in (_perp(major), -_perp(major))]
        )
        z = heights.heights[own]  # its own cells: the hull reaches into edges and holes
        z = z[np.isfinite(z)]
        out.append(
            Blob(
                label=k,
                area_m2=area,
                centroid=centroid,
                angle=angle,
                major_m=float(np.linalg.norm(pivots[0] - pivots[1])),
                minor_m=float(np.linalg.norm(pivots[2] - pivots[3])),
                pivots=pivots,
                top_m=float(np.percentile(z, TOP_PERCENTILE)) if len(z) else 0.0,
                solidity=float(own.sum() / len(rows)),
                face_m=None if rect is None else (float(rect[1]), float(rect[2])),
                cells=np.column_stack([rows, cols]),
            )
        )
    return out


def _hull(own: np.ndarray, free: np.ndarray) -> np.ndarray:
    """The object's cells and the ``free`` ones (no other object's, not the floor: holes of
    missing depth) inside their convex hull: the seed's step 7."""
    points = np.column_stack(np.nonzero(own)[::-1]).astype(np.int32)
    if len(points) < 3:
        return own
    hull = np.zeros(own.shape, np.uint8)
    cv2.fillConvexPoly(hull, cv2.convexHull(points), 1)
    return own | ((hull > 0) & free)


def _perp(v: np.ndarray) -> np.ndarray:
    return np.array([-v[1], v[0]])


def _trace(mask: np.ndarray, heights: HeightMap, start: np.ndarray, direction: np.ndarray):
    """The last point inside ``mask`` along the ray from ``start`` (bin frame), in half-cell
    steps: where the axis meets the silhouette's perimeter (a pivot point)."""
    length, width, _ = heights.view.inner
    cell = heights.cell_m
    step = 0.5 * cell
    last = np.asarray(start, float)
    for k in range(1, 2 * max(mask.shape) + 2):
        p = start + k * step * direction
        c = int((p[0] + length / 2) / cell)
        r = int((p[1] + width / 2) / cell)
        if not (0 <= r < mask.shape[0] and 0 <= c < mask.shape[1]) or not mask[r, c]:
            break
        last = p
    return last
