"""Pick points on the top layer, scored by free space (seed 003, section 3), for a suction cup.

Seed 003's thumb goes into the gap beside a fruit; TOP's cup comes down onto an object's top,
so its candidates lie on the top: the centroid and points along both axes towards the pivots.
A candidate needs a flat, not too steep patch under the cup that covers the whole lip (else no
seal: a cup with a third of its rim over an edge touched the workpiece and sealed nothing,
random bin_d tries on seed 41's piles). Its two scores,
each between 0 and 1, follow the seed's forms:

- centre: ``exp(-SIGMA * d / r)``, d the distance to the centroid and r the half extent along
  that axis (the seed's distance ratio to the minor pivot, made the cup's: a seal near the
  centre carries the load balanced); ``SIGMA`` puts 0.2 at the pivot;
- gap: ``1 / (1 + ALPHA * exp((RHO - x) * BETA))``, x the distance from the candidate to the
  nearest cell of something else that stands ``RISE_M`` higher than the candidate (test points
  all round at once: the nearest such cell in a disc), ``RHO`` the hand's radius, ``ALPHA`` 1
  (a score of 0.5 at x = RHO), ``BETA`` the slope (0.1 to 0.9 within 7 mm of RHO).

The overall score weighs them as the seed does, ``(w_centre s_centre + w_gap s_gap) / (w_centre
+ w_gap)``, the gap twice as heavily: a hand that lands on a neighbour pushes the pile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from top_app.perception.bin.blobs import Blob
from top_app.perception.bin.height_map import HeightMap
from top_app.robot.seal_loads import CUP_RIM_RADIUS_M
from top_app.robot.tools import SUCTION, Tool

CUP_RADIUS_M = CUP_RIM_RADIUS_M  # the seal's patch (the cup is 18 mm wide)
FLAT_M = 0.004  # the patch may stray this much from its plane and still seal
#: the lip's disc, a cell wider than the lip (the height map's edges blur by one), is this much
#: the object's own seen top; the rest may be holes in the depth
COVER = 0.9
#: a plane needs this many cells (a nozzle's lip over a pushpin's head: 20 of 2 mm)
MIN_PATCH_CELLS = 8
MAX_TILT_DEG = 35.0  # steeper than this from the floor's normal, no approach is planned
SIGMA = math.log(5.0)
RHO, ALPHA, BETA = 0.035, 1.0, 300.0  # m, -, 1/m: the hand is 70 mm across at the cup
RISE_M = 0.01  # what stands less than this above the candidate does not meet the hand
SEARCH_M = RHO + 0.02  # gaps wider than this score over 0.997: not looked for further
W_CENTRE, W_GAP = 1.0, 2.0
FRACTIONS = (0.0, 0.35, 0.7)  # of the way from the centroid to each pivot


@dataclass(frozen=True)
class PickPoint:
    """A candidate on a blob's top, in the bin's frame, with its scores."""

    label: int
    xy: np.ndarray
    z: float  # height above the floor
    normal: np.ndarray  # the patch's normal, bin frame, pointing up
    score: float
    centre_score: float
    gap_score: float
    gap_m: float  # to the nearest higher cell of something else (inf: none near)

    def summary(self) -> dict:
        return {
            "label": self.label,
            "xy": [round(float(v), 4) for v in self.xy],
            "z_mm": round(1000 * self.z, 1),
            "tilt_deg": round(math.degrees(math.acos(min(1.0, float(self.normal[2])))), 1),
            "score": round(self.score, 3),
            "centre": round(self.centre_score, 3),
            "gap": round(self.gap_score, 3),
            "gap_mm": None if math.isinf(self.gap_m) else round(1000 * self.gap_m, 1),
        }


def gap_score(x: float) -> float:
    """The seed's logistic score of a gap ``x`` (m) against the hand's radius."""
    return 1.0 / (1.0 + ALPHA * math.exp(min(50.0, (RHO - x) * BETA)))


def pick_points(
    labels: np.ndarray, heights: HeightMap, found: list[Blob], tool: Tool = SUCTION
) -> list[PickPoint]:
    """Every candidate that can seal with ``tool``'s lip, best first."""
    h = heights.heights
    xy_all = _cells_xy(heights)
    lip = _Lip.of(tool, heights)
    out = []
    for blob in found:
        for xy, d, r in _candidates(blob):
            patch = _patch(xy_all, h, labels, blob.label, xy, lip)
            if patch is None:
                continue
            z, normal = patch
            if math.degrees(math.acos(min(1.0, float(normal[2])))) > MAX_TILT_DEG:
                continue
            distance = np.linalg.norm(xy_all - xy, axis=2)
            other = (distance < SEARCH_M) & (labels != blob.label) & (np.nan_to_num(h) > z + RISE_M)
            gap = float(distance[other].min()) if other.any() else math.inf
            s_gap = 1.0 if math.isinf(gap) else gap_score(gap)
            s_centre = math.exp(-SIGMA * d / max(r, 1e-6))
            score = (W_CENTRE * s_centre + W_GAP * s_gap) / (W_CENTRE + W_GAP)
            out.append(PickPoint(blob.label, xy, z, normal, score, s_centre, s_gap, gap))
    return sorted(out, key=lambda p: -p.score)


def _candidates(blob: Blob):
    """(point, distance to the centroid, half extent along that axis) along both axes."""
    yield blob.centroid, 0.0, max(blob.major_m, blob.minor_m) / 2
    for pivot in blob.pivots:
        half = float(np.linalg.norm(pivot - blob.centroid))
        for f in FRACTIONS[1:]:
            yield blob.centroid + f * (pivot - blob.centroid), f * half, half


@dataclass(frozen=True)
class _Lip:
    """The cells a tool's lip needs seen flat: a disc a cell wider than the cup's lip (the
    height map's edges blur by one), half a cell wider than a nozzle's (a pushpin's head is
    only 1.5 mm wider than it all round), less the nozzle's bore (a pin's needle stands in
    it)."""

    outer_m: float
    bore_m: float

    @classmethod
    def of(cls, tool: Tool, heights: HeightMap) -> _Lip:
        if tool.bore_radius_m <= 0.0:
            return cls(tool.rim_radius_m + heights.cell_m, 0.0)
        return cls(tool.rim_radius_m + heights.cell_m / 2, tool.bore_radius_m - heights.cell_m / 2)

    def cells(self, xy_all: np.ndarray, xy: np.ndarray) -> np.ndarray:
        r = np.linalg.norm(xy_all - np.asarray(xy, float)[:2], axis=2)
        return (r < self.outer_m) & (r >= self.bore_m)


def _patch(xy_all, h, labels, label, xy, lip: _Lip):
    """(height, normal) of the plane through the blob's cells under the ``lip`` at ``xy``;
    None where they cover less than ``COVER`` of its cells (the candidate is near the blob's
    edge or on a hole) or are not flat."""
    disc = lip.cells(xy_all, xy)
    inside = disc & (labels == label) & np.isfinite(h)
    if inside.sum() < max(MIN_PATCH_CELLS, COVER * disc.sum() / 2):
        return None
    pts = np.column_stack([xy_all[inside], h[inside]])
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre)
    normal = vt[2] if vt[2][2] > 0 else -vt[2]
    if np.abs((pts - centre) @ normal).max() > FLAT_M:
        return None
    z = float(centre[2] + (normal[:2] @ (centre[:2] - xy)) / normal[2])
    # the disc's other cells: the slices leave a top's creases and steps unlabelled, and a
    # cell there on the plane is the top; another object's, the floor, or off the plane is not
    own = (h > 0) & ((labels == label) | (labels == 0))
    if not _covered(xy_all, h, disc & own, disc.sum(), centre, normal):
        return None
    return z, normal


def seen_flat(
    heights: HeightMap, xy: np.ndarray, z: float, normal: np.ndarray, tool: Tool = SUCTION
) -> bool:
    """Whether the seen top confirms a face through (``xy``, ``z``) with ``normal`` under the
    whole lip: ``COVER`` of the lip's disc seen, and within ``FLAT_M`` of that plane (a
    registered model's pick is where its face is; a neighbour lying across the face, or the
    face's edge misplaced by the fit, shows in the depth)."""
    xy_all = _cells_xy(heights)
    disc = _Lip.of(tool, heights).cells(xy_all, xy)
    point = np.array([xy[0], xy[1], z])
    return bool(disc.any()) and _covered(xy_all, heights.heights, disc, disc.sum(), point, normal)


def _cells_xy(heights: HeightMap) -> np.ndarray:
    """(rows, cols, 2) bin-frame x, y of every cell's centre."""
    rows, cols = np.indices(heights.shape)
    return heights.to_bin(rows.ravel(), cols.ravel()).reshape(*heights.shape, 2)


def _covered(xy_all, h, cells, of: int, point, normal) -> bool:
    """Whether ``COVER`` of ``of`` cells are among ``cells`` seen within ``FLAT_M`` of the plane
    through ``point`` with ``normal``: the lip's disc on one flat face."""
    cells = cells & np.isfinite(h)
    rel = np.column_stack([xy_all[cells], h[cells]]) - np.asarray(point, float)
    on = np.abs(rel @ np.asarray(normal, float)) <= FLAT_M
    return bool(on.sum() >= COVER * of)
