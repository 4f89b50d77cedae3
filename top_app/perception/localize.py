"""Where a detected object is: position, yaw and surface normal in the map frame.

The thesis took the depth at the centre pixel of the bounding box; TOP uses every depth pixel
inside the mask. It fits a plane to them (robust to the edge pixels that see the table behind),
projects all mask pixels onto that plane, and takes the centre and the long side's direction
from their minimum-area rectangle, so a partly occluded card or a tilted table still yields a
good estimate. Shiny objects (coins) return almost no depth: their mask is then intersected
with the table plane raised by the object's known thickness.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from top_app.perception.detector.infer import Detection
from top_app.perception.pointcloud import camera_to_map, depth_to_points
from top_app.robot.types import CameraFrame

#: the robot's object models, per detector class: (long side, short side, thickness) in m and
#: mass in kg, like a CAD model and a datasheet; seed 001's bin objects after TOP's three (the
#: workpiece's thickness is plate and boss; a pushpin's size is its head's)
_MODELS: dict[str, tuple[float, float, float, float]] = {
    "card": (0.086, 0.054, 0.0008, 0.005),
    "box": (0.085, 0.073, 0.028, 0.097),
    "coin": (0.0232, 0.0232, 0.0023, 0.0075),
    "sauce_ketchup": (0.070, 0.045, 0.005, 0.012),
    "sauce_egg": (0.062, 0.050, 0.005, 0.011),
    "sauce_pepper": (0.056, 0.040, 0.004, 0.008),
    "cracker_saltine": (0.100, 0.062, 0.026, 0.100),
    "cracker_cheese": (0.092, 0.068, 0.024, 0.095),
    "cracker_wheat": (0.104, 0.056, 0.028, 0.105),
    "workpiece": (0.080, 0.050, 0.014, 0.084),
    "pushpin": (0.010, 0.010, 0.003, 0.0006),
}
#: nominal thickness (m) of each detector class
THICKNESS = {k: v[2] for k, v in _MODELS.items()}
#: their masses (kg): what the seal must carry
MASS_KG = {k: v[3] for k, v in _MODELS.items()}
#: the round ones among them, by diameter: what the hand camera's disc locator looks for
DIAMETER = {"coin": 0.0232, "pushpin": 0.010}
#: the rectangular top faces (long, short side): what its rectangle locator looks for
FOOTPRINT = {k: v[:2] for k, v in _MODELS.items() if k not in DIAMETER}
#: the area each class covers lying flat (m2)
FOOTPRINT_M2 = {
    **{k: a * b for k, (a, b) in FOOTPRINT.items()},
    **{k: math.pi * d * d / 4 for k, d in DIAMETER.items()},
}
MIN_DEPTH_POINTS = 25
FLAT_PRIOR_DEG = 6.0
SLICED_DEG = 20.0
PATCH_CELL_M = 0.005  # the top face's points are joined into patches on a grid this fine
PATCH_SIZE_SLACK = 1.15  # patches together may be this much larger than the object's size
FLAT_SHARE = 0.3  # a plane near the table's with this share of a steeper fit's support wins


@dataclass(frozen=True)
class ObjectEstimate:
    label: str
    position: np.ndarray  # centre of the top surface, map frame
    normal: np.ndarray  # unit normal of the top surface, pointing up
    yaw: float  # direction of the long side in the map's x-y plane, radians in (-pi/2, pi/2]
    extent: tuple[float, float]  # length and width of the visible top surface (m)
    depth_points: int
    method: str  # "depth" or "table_plane"
    score: float

    def to_dict(self) -> dict:
        return {
            "label": self.label,
            "x": float(self.position[0]),
            "y": float(self.position[1]),
            "z": float(self.position[2]),
            "yaw_deg": math.degrees(self.yaw),
            "normal": [float(v) for v in self.normal],
            "extent_m": list(self.extent),
            "depth_points": self.depth_points,
            "method": self.method,
            "score": self.score,
        }

    @property
    def seen_share(self) -> float | None:
        """The share of its class's known top area that the estimate spans (None where the
        class has no rectangular top): well under 1, something hid the rest, and the centre
        is the part's."""
        size = FOOTPRINT.get(self.label)
        if size is None or self.extent is None:
            return None
        return float(self.extent[0]) * float(self.extent[1]) / (size[0] * size[1])


def nominal_size(label: str) -> float | None:
    """The class's largest top-face dimension (m), where the class's shape is known."""
    if label in DIAMETER:
        return DIAMETER[label]
    return max(FOOTPRINT[label]) if label in FOOTPRINT else None


def depth_tolerance(distance: float, fx: float, baseline: float = 0.075) -> float:
    """How far a depth point on a plane may stray from it: three sigma of structured-light
    noise plus one disparity step (1/8 pixel), both growing with the square of distance."""
    return 0.002 + 3 * (0.0012 + 0.0019 * (distance - 0.4) ** 2) + distance**2 / (fx * baseline * 8)


def fit_plane(
    points: np.ndarray,
    inlier_m: float = 0.003,
    min_up: float = 0.7,
    hypotheses: int = 80,
    seed: int = 0,
    up: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """The top surface among the mask's points: (centre, unit normal pointing up, support).

    A mask also covers the sides of a box and edge pixels that see the table behind, so the
    plane is chosen by RANSAC among roughly upward-facing planes (``normal @ up >= min_up``,
    ``up`` the map's z unless given: 0.7 admits tables tilted by up to 45 degrees), then refit
    by least squares on its inliers.
    """
    up = np.array([0.0, 0.0, 1.0]) if up is None else np.asarray(up, float)
    rng = np.random.default_rng(seed)
    best, best_count = None, -1
    for _ in range(hypotheses):
        a, b, c = points[rng.choice(len(points), 3, replace=False)]
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        if norm < 1e-9:
            continue
        n = n / norm if n @ up >= 0 else -n / norm
        if n @ up < min_up:
            continue
        count = int((np.abs((points - a) @ n) < inlier_m).sum())
        if count > best_count:
            best, best_count = (a, n), count
    if best is None:
        best = (points.mean(axis=0), np.array([0.0, 0.0, 1.0]))
    keep = np.abs((points - best[0]) @ best[1]) < inlier_m
    sel = points[keep] if keep.sum() >= 3 else points
    centre = sel.mean(axis=0)
    normal = np.linalg.svd(sel - centre, full_matrices=False)[2][-1]
    normal = normal if normal[2] >= 0 else -normal
    return centre, normal / np.linalg.norm(normal), int(keep.sum())


def _rays(frame: CameraFrame, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    info = frame.info  # OpenCV convention: pixel (row, col) is centred at (u, v) = (col, row)
    d = np.column_stack(
        [(cols - info.cx) / info.fx, (rows - info.cy) / info.fy, np.ones(len(rows))]
    )
    return camera_to_map(d, frame) - frame.pose.position  # directions in the map frame


def _on_plane(frame: CameraFrame, mask: np.ndarray, centre: np.ndarray, normal: np.ndarray):
    rows, cols = np.nonzero(mask)
    dirs = _rays(frame, rows.astype(float), cols.astype(float))
    origin = frame.pose.position
    denom = dirs @ normal
    ok = np.abs(denom) > 1e-6
    t = ((centre - origin) @ normal) / np.where(ok, denom, 1.0)
    ok &= t > 0
    return origin + dirs[ok] * t[ok, None]


def _top_face_pixels(
    frame: CameraFrame,
    mask: np.ndarray,
    centre: np.ndarray,
    normal: np.ndarray,
    inlier_m: float = 0.004,
) -> np.ndarray:
    """Mask pixels whose depth lies on the fitted top plane, projected exactly onto it."""
    points = depth_to_points(frame, mask)
    on = points[np.abs((points - centre) @ normal) < inlier_m]
    return on - np.outer((on - centre) @ normal, normal)


def _plane_axes(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """In-plane axes: ``a`` is the map x axis projected on the plane, ``b`` completes it."""
    ref = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a = ref - (ref @ normal) * normal
    a /= np.linalg.norm(a)
    return a, np.cross(normal, a)


def _densest_level(heights: np.ndarray, band: float) -> float:
    """The height most points share within ``band`` (a tie: the higher one)."""
    levels = np.arange(heights.min(), heights.max() + 1e-4, 0.001)
    counts = (np.abs(heights[None, :] - levels[:, None]) < band).sum(axis=1)
    best = levels[int(np.argmax(counts + 1e-3 * np.arange(len(levels))))]
    return float(np.median(heights[np.abs(heights - best) < band]))


def _lying_flat(
    points: np.ndarray,
    centre: np.ndarray,
    normal: np.ndarray,
    table: tuple[np.ndarray, np.ndarray],
    inlier_m: float,
    support: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """A top face within ``FLAT_PRIOR_DEG`` of the table's normal is taken as parallel to it:
    tiny flat objects lie flat, and the table's plane, fitted to thousands of points, gives a
    better normal than a few hundred on a card (a box's top came out 3 degrees off). Up to
    ``SLICED_DEG`` the fit is taken for a slice through the top and the side below it: far
    away, the depth tolerance spans a box's top seen at a grazing angle and its side, and a
    plane through both came out 10 to 16 degrees off; the top is then the level most of the
    slice's points share (a side spreads its points over its height)."""
    t_normal = np.asarray(table[1], float) / np.linalg.norm(table[1])
    angle = math.degrees(math.acos(float(np.clip(normal @ t_normal, -1.0, 1.0))))
    if angle > SLICED_DEG:
        # a box's top and the side of its neighbour in one mask came out 27 degrees off: a
        # plane near the table's normal with a fair share of the points is the top instead
        c2, n2, support2 = fit_plane(
            points, inlier_m, math.cos(math.radians(SLICED_DEG)), up=t_normal
        )
        angle2 = math.degrees(math.acos(float(np.clip(n2 @ t_normal, -1.0, 1.0))))
        if support is None:
            support = int((np.abs((points - centre) @ normal) < inlier_m).sum())
        if support2 < FLAT_SHARE * support or angle2 > SLICED_DEG:
            # no flat top stands out either. A top leaning this far could not be sealed on
            # (the cup seals on faces up to 20 degrees off its axis), so nothing is lost by
            # taking it flat, its top at the level most of its upper third share (a flat
            # object's top is its highest part; a side spreads below it); what it won: a box
            # seen from its side fit 25 degrees off the table, and three picks touched its
            # edge at that angle without a seal (wild seed 233 try 18)
            heights = points @ t_normal
            upper = heights[heights >= np.percentile(heights, 200 / 3)]
            level = _densest_level(upper, max(0.002, inlier_m / 4))
            return centre + (level - float(centre @ t_normal)) * t_normal, t_normal
        centre, normal, angle = c2, n2, angle2
    near = np.abs((points - centre) @ normal) < inlier_m
    if not near.any():
        return centre, t_normal
    heights = points[near] @ t_normal
    if angle <= FLAT_PRIOR_DEG:
        level = float(np.median(heights))
    else:
        level = _densest_level(heights, max(0.002, inlier_m / 4))
    return centre + (level - float(centre @ t_normal)) * t_normal, t_normal


def _own_patches(local: np.ndarray, label: str) -> np.ndarray:
    """The points of the top face that belong to the object (plane coordinates, m): its
    largest connected patch, and the others that keep the whole within the object's known
    size. A mask that spills onto a neighbour brings points of its sides at the top's height,
    which stretched a box's rectangle 5.6 cm towards a spam can 4 cm away; a card lying
    across a box splits the box's top into two strips, both its own."""
    if label in FOOTPRINT:
        size = FOOTPRINT[label]
    elif label in DIAMETER:
        size = (DIAMETER[label], DIAMETER[label])
    else:
        return local
    cells = np.floor(local / PATCH_CELL_M).astype(np.int64)
    cells -= cells.min(axis=0)
    extent = cells.max(axis=0) + 1
    if extent.max() > 400:  # far larger than any object: nothing to separate at this scale
        return local
    grid = np.zeros((int(extent[0]), int(extent[1])), np.uint8)
    grid[cells[:, 0], cells[:, 1]] = 1
    joined = cv2.dilate(grid, np.ones((3, 3), np.uint8))  # a one-cell gap is no gap
    count, labels = cv2.connectedComponents(joined, connectivity=8)
    if count <= 2:
        return local
    of_point = labels[cells[:, 0], cells[:, 1]]
    order = np.argsort(-np.bincount(of_point, minlength=count)[1:]) + 1
    limit = np.array(sorted(size, reverse=True)) * PATCH_SIZE_SLACK + PATCH_CELL_M
    keep = of_point == order[0]
    for patch in order[1:]:
        both = keep | (of_point == patch)
        (_, _), (w, h), _ = cv2.minAreaRect(local[both])
        if max(w, h) <= limit[0] and min(w, h) <= limit[1]:
            keep = both
    return local[keep]


def localize(
    detection: Detection, frame: CameraFrame, table: tuple[np.ndarray, np.ndarray] | None = None
) -> ObjectEstimate | None:
    """Estimate from the mask's depth; ``table`` = (point, normal) of the table plane, used
    when the object gives too little depth. None when neither is possible."""
    mask = detection.mask
    core = cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    points = depth_to_points(frame, core if core.sum() >= MIN_DEPTH_POINTS else mask)
    method = "depth"
    if len(points) >= MIN_DEPTH_POINTS:
        inlier = depth_tolerance(
            float(np.median(np.linalg.norm(points - frame.pose.position, axis=1))), frame.info.fx
        )
        centre, normal, support = fit_plane(points, inlier)
        if table is not None:
            centre, normal = _lying_flat(points, centre, normal, table, inlier, support)
    elif table is not None:
        normal = np.asarray(table[1], float) / np.linalg.norm(table[1])
        centre = np.asarray(table[0], float) + normal * THICKNESS.get(detection.label, 0.0)
        method, support = "table_plane", len(points)
    else:
        return None
    if method == "depth":  # the top face only: side faces would stretch the rectangle
        on_plane = _top_face_pixels(frame, mask, centre, normal, inlier)
    else:
        on_plane = _on_plane(frame, mask, centre, normal)
    if len(on_plane) < 3:
        return None
    a, b = _plane_axes(normal)
    local = np.column_stack([(on_plane - centre) @ a, (on_plane - centre) @ b]).astype(np.float32)
    if method == "depth":
        local = _own_patches(local, detection.label)
    (cx, cy), (w, h), angle = cv2.minAreaRect(local)
    position = centre + cx * a + cy * b
    long_axis = math.radians(angle) if w >= h else math.radians(angle + 90.0)
    direction = math.cos(long_axis) * a + math.sin(long_axis) * b
    yaw = math.atan2(direction[1], direction[0])
    if detection.label in DIAMETER:  # a disc has no long side: across the view, every look
        yaw = frame.pose.heading
    yaw = (yaw + math.pi / 2) % math.pi - math.pi / 2  # a side has no sign
    return ObjectEstimate(
        detection.label,
        position,
        normal,
        yaw,
        (max(w, h), min(w, h)),
        support,
        method,
        detection.score,
    )
