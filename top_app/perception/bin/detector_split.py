"""The detector's instances cut a slice region that holds several objects (seed 001's
segmentation by the detector, on top of seed 003's slices).

Slices part objects by height; boxes lying flat side by side on the bin's floor have one
height, so their tops came out as one region (a 220 cm2 blob of three gelatin boxes, whose
middle pick point sealed across the seam and lost the box on the lift, three times in a
row: random bin tries). The detector sees the seams the depth cannot. Its masks are its
class's pixels inside each instance's box, so two boxes side by side share theirs; its
centres are sharp (2.4 mm on the held-out set). Each instance's centre, through the depth,
is a seed on the height map; a region that holds two or more seeds is split between them,
each cell to the nearest seed, whatever its shape (two boxes end to end made one 170 x 85 mm
rectangle). An instance whose image box lies inside another's is not a seed of its own (the
detector took a box's printed label for a card), nor one within ``MIN_APART_M`` of another.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import ndimage

from top_app.perception.bin.height_map import HeightMap
from top_app.perception.detector.infer import Detection
from top_app.perception.pointcloud import depth_to_points
from top_app.robot.types import CameraFrame

#: an instance whose image box lies this much inside another's is a part of that object
INSIDE_SHARE = 0.7
CENTRE_PX = 3  # the depth around an instance's centre, this many pixels each way
#: seeds nearer than this are one object seen twice (a coin's top is 23 mm across)
MIN_APART_M = 0.02


def _inside(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """The share of image box ``a`` that lies inside ``b``."""
    w = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    h = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    area = max((a[2] - a[0]) * (a[3] - a[1]), 1e-9)
    return w * h / area


def wholes(detections: Sequence[Detection]) -> list[Detection]:
    """The instances less those whose image box lies mostly inside a larger one's."""
    by_size = sorted(detections, key=lambda d: -(d.box[2] - d.box[0]) * (d.box[3] - d.box[1]))
    kept: list[Detection] = []
    for det in by_size:
        if all(_inside(det.box, k.box) < INSIDE_SHARE for k in kept):
            kept.append(det)
    return kept


def seed_cell(detection: Detection, frame: CameraFrame, heights: HeightMap) -> tuple | None:
    """(row, col) of the height map's cell under the instance's centre, None where the depth
    there is missing or falls outside the bin."""
    if frame.depth is None:
        return None
    h, w = frame.depth.shape
    u, v = (round(c) for c in detection.centre)
    window = np.zeros((h, w), bool)
    window[max(v - CENTRE_PX, 0) : v + CENTRE_PX + 1, max(u - CENTRE_PX, 0) : u + CENTRE_PX + 1] = (
        True
    )
    points = depth_to_points(frame, window)
    if len(points) == 0:
        return None
    rows, cols, inside = heights.cells(heights.view.local(np.median(points, axis=0)[None]))
    return (int(rows[0]), int(cols[0])) if inside[0] else None


def _seeds(
    labels: np.ndarray, detections: Sequence[Detection], frame: CameraFrame, heights: HeightMap
) -> dict[int, list[tuple[int, int]]]:
    """Per region, the seed cells of the instances whose centres lie on it."""
    out: dict[int, list[tuple[int, int]]] = {}
    apart = MIN_APART_M / heights.cell_m
    for det in wholes(detections):
        cell = seed_cell(det, frame, heights)
        if cell is None or labels[cell] == 0:
            continue
        region = out.setdefault(int(labels[cell]), [])
        if all(np.hypot(cell[0] - r, cell[1] - c) >= apart for r, c in region):
            region.append(cell)
    return out


def split_by_detections(
    labels: np.ndarray,
    heights: HeightMap,
    frame: CameraFrame,
    detections: Sequence[Detection],
) -> np.ndarray:
    """``labels`` with each region that holds two or more instances' seeds split between
    them (the new parts numbered after the existing labels)."""
    seeds = {k: v for k, v in _seeds(labels, detections, frame, heights).items() if len(v) > 1}
    if not seeds:
        return labels
    out = labels.copy()
    next_label = int(labels.max()) + 1
    for label, cells in seeds.items():
        distances = []
        for cell in cells:
            away = np.ones(labels.shape, bool)
            away[cell] = False
            distances.append(ndimage.distance_transform_edt(away))
        owner = np.argmin(distances, axis=0)
        region = labels == label
        for i in range(1, len(cells)):
            out[region & (owner == i)] = next_label
            next_label += 1
    return out


def instances(
    labels: np.ndarray,
    heights: HeightMap,
    frame: CameraFrame,
    detections: Sequence[Detection],
) -> dict[int, Detection]:
    """The detector's instance of each region its centre lies on (the best-scoring one's
    where several do)."""
    out: dict[int, Detection] = {}
    for det in sorted(wholes(detections), key=lambda d: -d.score):
        cell = seed_cell(det, frame, heights)
        if cell is not None and labels[cell] > 0:
            out.setdefault(int(labels[cell]), det)
    return out


def classes(
    labels: np.ndarray,
    heights: HeightMap,
    frame: CameraFrame,
    detections: Sequence[Detection],
) -> dict[int, str]:
    """The detector's class of each region an instance's centre lies on."""
    return {k: d.label for k, d in instances(labels, heights, frame, detections).items()}


#: a class this thin lies within the depth's noise of what it lies on: the slices do not see it
THIN_M = 0.006
MIN_THIN_M2 = 4e-4  # a thin instance's mask covers at least this of the floor (the blobs')
#: or, of a class smaller than that (a pushpin's 10 mm head), this share of its footprint
MIN_FOOTPRINT_SHARE = 0.4


#: a small object's cells stand this far over the floor (the depth's noise on it is 1 mm)
SMALL_OVER_FLOOR_M = 0.0015
#: and are one flat top where this share of them lies within ``SMALL_FLAT_M`` of their median
SMALL_FLAT_SHARE, SMALL_FLAT_M = 0.6, 0.002


def _small_top(
    raised: np.ndarray, cells: np.ndarray, area_m2: float, cell_m: float, free: np.ndarray
) -> np.ndarray | None:
    """The cells of a small object under a mask (those over the floor); where most of them
    lie at one height, its top: the disc of its footprint's area round their centre, set to
    that height in ``raised``. A pushpin lying head down shows its head 3 mm over the floor,
    its edge mixed with the floor (a mask's cells are ragged at 2 mm), and its needle as a
    spike or two of 11 mm, which a nozzle's bore takes. One on its side shows its head
    tilted, 4 to 11 mm: left as seen, no flat top."""
    head = cells & (raised > SMALL_OVER_FLOOR_M)
    if not head.any():
        return None
    level = float(np.median(raised[head]))
    if np.mean(np.abs(raised[head] - level) > SMALL_FLAT_M) > 1.0 - SMALL_FLAT_SHARE:
        return head
    rows, cols = np.nonzero(head)
    r, c = np.indices(raised.shape)
    radius = np.sqrt(area_m2 / np.pi) / cell_m
    disc = (r - rows.mean()) ** 2 + (c - cols.mean()) ** 2 <= radius**2
    head = disc & free & np.isfinite(raised)  # no other region's cells
    raised[head] = level
    return head


def thin_objects(
    labels: np.ndarray,
    heights: HeightMap,
    frame: CameraFrame,
    detections: Sequence[Detection],
    thickness: dict[str, float],
    footprint_m2: dict[str, float] | None = None,
) -> tuple[np.ndarray, HeightMap]:
    """``labels`` and ``heights`` with a region of its own for each instance of a class
    thinner than ``THIN_M`` (``thickness``, the robot's object models) whose centre lies on
    no region: the cells under its mask that no region holds, at the class's thickness over
    the floor (or the highest of them, where the depth saw more). A sauce packet 4 mm thick
    lying flat on the floor was no region of the slices, and the bin was taken for empty
    with it in it (fresh random bin_a try 2 of seed 61); the table find leans on the
    detector for a card so, too. A class smaller than the blobs' least area
    (``footprint_m2``: a pushpin's head) needs a share of its own footprint: the slices see
    no pins at all."""
    if frame.depth is None:
        return labels, heights
    out, raised = labels.copy(), heights.heights.copy()
    next_label = int(labels.max()) + 1
    for det in wholes(detections):
        thin = thickness.get(det.label)
        cell = seed_cell(det, frame, heights)
        if thin is None or thin > THIN_M or cell is None or out[cell] != 0 or det.mask is None:
            continue
        points = depth_to_points(frame, det.mask)
        if len(points) == 0:
            continue
        rows, cols, inside = heights.cells(heights.view.local(points))
        cells = np.zeros(labels.shape, bool)
        cells[rows[inside], cols[inside]] = True
        cells &= (out == 0) & np.isfinite(raised)
        area = None if footprint_m2 is None else footprint_m2.get(det.label)
        if area is not None and area < MIN_THIN_M2:
            head = _small_top(raised, cells, area, heights.cell_m, out == 0)
            if head is None or head.sum() * heights.cell_m**2 < MIN_FOOTPRINT_SHARE * area:
                continue
            out[head] = next_label  # its heights as seen, or one flat top (``_small_top``)
            next_label += 1
            continue
        if not cells[cell] or cells.sum() * heights.cell_m**2 < MIN_THIN_M2:
            continue
        out[cells] = next_label
        raised[cells] = max(float(np.nanmax(raised[cells])), thin)
        next_label += 1
    return out, HeightMap(raised, heights.cell_m, heights.view)
