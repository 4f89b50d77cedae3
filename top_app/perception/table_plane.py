"""Table tops from depth: RANSAC planes, their visible outline and a collision box to the floor.

The thesis's table_plane_extractor: the planner needs the table as an obstacle, but the camera
sees only the top (and not all of it), never the legs under it. So the top is found as the
dominant, roughly horizontal plane between ``min_height`` and ``max_height``, and the table is
modelled as a box from that top down to the floor, less the knee space under its edges that
depth showed free (:mod:`knee_space`). Tilted tops (the thesis tilted one by 10
degrees) are accepted up to ``max_tilt_deg``; walls and the floor are not tables.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from top_app.perception import knee_space
from top_app.perception.pointcloud import (
    camera_to_map,
    pixels_of_points,
    points_in_camera,
    surface_normals,
)
from top_app.robot.types import CameraFrame, Pose

UP = np.array([0.0, 0.0, 1.0])
#: the floor-plan cell in which a top's inliers must connect (a far top's points lie a few
#: centimetres apart along the view; a gap of a cell is bridged)
CLUSTER_CELL_M = 0.05


def plane_frame(normal: np.ndarray, origin: np.ndarray, x_hint: np.ndarray | None = None) -> Pose:
    """A frame with its origin on the plane and z along ``normal``; x is ``x_hint`` (map x by
    default) projected onto the plane, so frames of nearly level planes barely rotate in yaw."""
    z = np.asarray(normal, dtype=float)
    z = z / np.linalg.norm(z)
    hint = np.array([1.0, 0.0, 0.0]) if x_hint is None else np.asarray(x_hint, dtype=float)
    x = hint - (hint @ z) * z
    if np.linalg.norm(x) < 1e-6:  # hint along the normal: any perpendicular will do
        x = np.cross(z, [0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    m = np.eye(4)
    m[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    m[:3, 3] = origin
    return Pose.from_matrix(m)


@dataclass(frozen=True)
class TablePlane:
    """A table top: the plane ``normal . p = offset`` (normal up, unit) and its visible outline.

    ``frame`` has its origin at the centre of ``size`` (the minimum-area rectangle around the
    inliers, lying in the plane), x and y along the rectangle's sides, z the normal. ``hull`` is
    the convex hull of the inliers in that frame's (x, y). Only what the camera saw is in it.
    ``knee``: the floor-plan columns under its edges that depth showed free
    (:mod:`knee_space`), sorted keys.
    """

    normal: np.ndarray
    offset: float
    frame: Pose
    size: np.ndarray  # (2,) rectangle extents along frame x, y
    hull: np.ndarray  # (K, 2) convex hull in frame coordinates, counter-clockwise
    inliers: int
    rms: float  # residual of the least-squares fit, metres
    knee: np.ndarray = field(default_factory=lambda: knee_space.EMPTY, compare=False)

    @property
    def centre(self) -> np.ndarray:
        return self.frame.position

    @property
    def area(self) -> float:
        """Area of the visible outline, m^2."""
        return float(cv2.contourArea(self.hull.astype(np.float32)))

    @property
    def tilt_deg(self) -> float:
        return math.degrees(math.acos(float(np.clip(self.normal @ UP, -1.0, 1.0))))

    def height_at(self, xy: np.ndarray) -> np.ndarray | float:
        """Height of the plane above map (x, y)."""
        xy = np.asarray(xy, dtype=float)
        n = self.normal
        z = (self.offset - xy[..., 0] * n[0] - xy[..., 1] * n[1]) / n[2]
        return float(z) if z.ndim == 0 else z

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of map points above (positive) or below the plane."""
        return np.asarray(points, dtype=float).reshape(-1, 3) @ self.normal - self.offset

    def to_plane(self, points: np.ndarray) -> np.ndarray:
        """Map points (N, 3) into the table frame (x, y in the plane, z above it)."""
        r = self.frame.rotation.as_matrix()
        return (np.asarray(points, dtype=float).reshape(-1, 3) - self.frame.position) @ r

    def polygon(self) -> np.ndarray:
        """The visible outline (hull) as (K, 3) map points on the plane."""
        local = np.column_stack([self.hull, np.zeros(len(self.hull))])
        return self.frame.transform_points(local)

    def corners(self) -> np.ndarray:
        """The rectangle's four corners (4, 3) in the map frame, counter-clockwise."""
        hx, hy = self.size / 2
        local = np.array([[-hx, -hy, 0], [hx, -hy, 0], [hx, hy, 0], [-hx, hy, 0]], dtype=float)
        return self.frame.transform_points(local)

    def inside(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Which map points lie over the hull (grown by ``margin``), seen along the normal."""
        return inside_convex(self.to_plane(points)[:, :2], self.hull, margin)

    def collision_box(
        self, floor_z: float = 0.0, margin: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(centre, half_extents, quaternion) of a box from the top down to the floor.

        The box lies in the table frame (its top face is the plane, its sides the rectangle's,
        grown by ``margin``) and reaches down along the normal until every bottom corner is at
        or below ``floor_z``: the legs stay inside it even when the top is tilted.
        """
        size = self.size + 2 * margin
        drop = float(np.max(self.corners()[:, 2]) - floor_z)
        depth = drop / max(float(self.normal @ UP), 1e-3) + margin
        half = np.array([size[0] / 2, size[1] / 2, depth / 2])
        centre = self.frame.transform_points(np.array([[0.0, 0.0, -depth / 2]]))[0]
        return centre, half, self.frame.quaternion.copy()


def inside_convex(xy: np.ndarray, hull: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Which 2-D points lie in a counter-clockwise convex polygon grown by ``margin``."""
    a, b = hull, np.roll(hull, -1, axis=0)
    edge = b - a
    length = np.maximum(np.linalg.norm(edge, axis=1), 1e-12)
    rel = xy[:, None, :] - a[None, :, :]
    cross = (edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]) / length
    return np.all(cross >= -margin, axis=1)


def _ransac(
    pts: np.ndarray, rng: np.random.Generator, iters: int, threshold: float, cos_max_tilt: float
) -> tuple[np.ndarray, float] | None:
    """Best (normal, offset) among ``iters`` random triples whose normal is within the tilt;
    scored by inlier count on a subsample, all hypotheses at once."""
    tri = pts[rng.integers(0, len(pts), size=(iters, 3))]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    n *= np.sign(n[:, 2:3] + 1e-12)  # up; degenerate triples (n = 0) fail the tilt test
    keep = n[:, 2] >= cos_max_tilt
    n, tri = n[keep], tri[keep]
    if len(n) == 0:
        return None
    d = np.einsum("ij,ij->i", n, tri[:, 0])
    sample = pts if len(pts) <= 4000 else pts[rng.choice(len(pts), 4000, replace=False)]
    counts = (np.abs(sample @ n.T - d) < threshold).sum(axis=0)
    best = int(np.argmax(counts))
    return n[best], float(d[best])


def _fit(pts: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Least-squares plane (normal up, offset, rms) through points, by SVD."""
    c = pts.mean(axis=0)
    _, s, vt = np.linalg.svd(pts - c, full_matrices=False)
    n = vt[2] * (1.0 if vt[2][2] >= 0 else -1.0)
    return n, float(n @ c), float(s[2] / math.sqrt(len(pts)))


def _largest_blob(rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Which pixels belong to the largest 8-connected patch of inlier pixels: one table, not
    two coplanar ones, and not a stray coplanar patch elsewhere in the room. Connectivity is
    taken in the (strided) image, where point spacing does not grow with distance."""
    grid = np.zeros(shape, np.uint8)
    grid[rows, cols] = 1
    grid = cv2.morphologyEx(grid, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    return _in_largest_component(grid, rows, cols)


def _in_largest_component(grid: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Which of the cells (``rows``, ``cols``) lie in the largest 8-connected component of
    the binary ``grid``."""
    _, labels = cv2.connectedComponents(grid, connectivity=8)
    lab = labels[rows, cols]
    counts = np.bincount(lab, minlength=2)
    counts[0] = 0
    return lab == int(np.argmax(counts))


def _largest_cluster(pts: np.ndarray, cell: float = CLUSTER_CELL_M) -> np.ndarray:
    """Which points belong to the largest patch connected on the floor plan (cells of
    ``cell`` metres, gaps up to a cell bridged). Pixels next to each other in the image can be
    metres apart in depth: a tilted top's plane, carried on, meets a person's arm behind the
    table, and one image blob made a 2.6 m top of the two (wild seed 149 try 18)."""
    ij = np.floor(pts[:, :2] / cell).astype(np.int64)
    ij -= ij.min(axis=0)
    shape = tuple(int(v) + 1 for v in ij.max(axis=0))
    grid = np.zeros(shape, np.uint8)
    grid[ij[:, 0], ij[:, 1]] = 1
    grid = cv2.dilate(grid, np.ones((3, 3), np.uint8))
    return _in_largest_component(grid, ij[:, 0], ij[:, 1])


def _table_from_inliers(
    pts: np.ndarray, normal: np.ndarray, offset: float, rms: float
) -> TablePlane:
    """Outline and frame of a fitted plane from its inliers."""
    proj = pts - np.outer(pts @ normal - offset, normal)
    base = plane_frame(normal, proj.mean(axis=0))
    r = base.rotation.as_matrix()
    xy = ((proj - base.position) @ r)[:, :2].astype(np.float32)
    (cx, cy), (w, h), angle = cv2.minAreaRect(xy)
    a = math.radians(angle)
    axes = np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
    ext = np.array([w, h])
    # the rectangle side closest to the map's x (projected) becomes the table frame's x
    if abs(axes[1, 0]) > abs(axes[0, 0]):
        axes, ext = axes[::-1], ext[::-1]
    if axes[0, 0] < 0:
        axes[0] = -axes[0]
    axes[1] = [-axes[0, 1], axes[0, 0]]  # right-handed with the normal
    x_map = r[:, :2] @ axes[0]
    origin = base.position + r[:, :2] @ np.array([cx, cy])
    frame = plane_frame(normal, origin, x_map)
    local = ((proj - origin) @ frame.rotation.as_matrix())[:, :2]
    hull = cv2.convexHull(local.astype(np.float32)).reshape(-1, 2)
    if cv2.contourArea(hull, oriented=True) < 0:  # keep it counter-clockwise
        hull = hull[::-1]
    hull = hull.astype(float)
    return TablePlane(normal, offset, frame, ext.astype(float), hull, len(pts), rms)


def find_tables(
    frame: CameraFrame,
    *,
    min_height: float = 0.3,
    max_height: float = 1.2,
    max_tilt_deg: float = 25.0,
    threshold: float = 0.012,
    normal_tolerance_deg: float = 30.0,
    iterations: int = 300,
    min_area: float = 0.03,
    max_tables: int = 4,
    stride: int = 2,
    seed: int = 0,
) -> list[TablePlane]:
    """Every table top in view, largest (most inliers) first.

    Planes are taken one at a time: RANSAC (seeded, so a frame always gives the same answer),
    a least-squares refit on its inliers (twice, re-selecting inliers), the largest connected
    patch of them, then its points are removed and the search repeats. Inliers must also face
    along the plane's normal (within ``normal_tolerance_deg``, from the depth image's local
    normals): the top edge of the table's front face lies within the distance threshold and
    would otherwise tilt the fit towards the camera. A patch under ``min_area`` m^2 ends the
    search.
    """
    pts = camera_to_map(points_in_camera(frame, stride=stride), frame)
    rows, cols = pixels_of_points(frame, stride=stride)
    rows, cols = rows // stride, cols // stride
    normals = surface_normals(frame, stride)[rows, cols]
    cos_tilt = math.cos(math.radians(max_tilt_deg))
    cos_face = math.cos(math.radians(normal_tolerance_deg))
    with np.errstate(invalid="ignore"):  # NaN normals (holes, borders) stay candidates
        level = ~(normals[:, 2] < math.cos(math.radians(max_tilt_deg + normal_tolerance_deg)))
    keep = (pts[:, 2] >= min_height) & (pts[:, 2] <= max_height) & level
    pts, rows, cols, normals = pts[keep], rows[keep], cols[keep], normals[keep]
    grid_shape = (-(-frame.info.height // stride), -(-frame.info.width // stride))
    rng = np.random.default_rng(seed)
    tables: list[TablePlane] = []

    def inliers(n: np.ndarray, d: float) -> np.ndarray:
        with np.errstate(invalid="ignore"):
            facing = ~(normals @ n < cos_face)
        return (np.abs(pts @ n - d) < threshold) & facing

    while len(tables) < max_tables and len(pts) >= 50:
        hyp = _ransac(pts, rng, iterations, threshold, cos_tilt)
        if hyp is None:
            break
        n, d = hyp
        for _ in range(2):
            sel = inliers(n, d)
            if sel.sum() < 3:
                break
            n, d, _ = _fit(pts[sel])
        sel = inliers(n, d)
        if n[2] < cos_tilt or sel.sum() < 50:
            break
        idx = np.flatnonzero(sel)
        idx = idx[_largest_blob(rows[idx], cols[idx], grid_shape)]
        idx = idx[_largest_cluster(pts[idx])]
        if len(idx) < 3:  # the inliers scattered into specks: no top (random bin try crashed)
            break
        n, d, rms = _fit(pts[idx])
        table = _table_from_inliers(pts[idx], n, d, rms)
        pts, rows, cols, normals = (np.delete(a, idx, axis=0) for a in (pts, rows, cols, normals))
        if n[2] < cos_tilt:
            # the blob is a strip (a top's front edge seen edge on): its own fit turns about
            # the strip's line to any tilt (72 degrees, wild seed 127 try 13), it is no top
            continue
        if table.area < min_area:
            break
        tables.append(table)
    return tables


def find_table(frame: CameraFrame, **kwargs) -> TablePlane | None:
    """The dominant table top in view (see :func:`find_tables` for the keywords), or None."""
    tables = find_tables(frame, max_tables=1, **kwargs)
    return tables[0] if tables else None


def same_table(
    a: TablePlane,
    b: TablePlane,
    angle_deg: float = 3.0,
    gap_m: float = 0.01,
    fit_angle_deg: float = 20.0,
    fit_gap_m: float = 0.03,
) -> bool:
    """Whether two fitted planes are one table top seen twice: parallel, at the same height,
    and with outlines that touch; or, where one outline's centre lies over the other, planes
    within ``fit_angle_deg`` and ``fit_gap_m`` there (a tilted top seen in part, or with a box
    on it, can fit 8 degrees off, and the near strip of a high tilted counter seen grazing
    from 1.3 m 18 degrees off: kept apart, the two would stand in each other's way, that
    strip over the real top blocked every descent onto a coin 10 cm in (wild seed 227 try
    11), and two real tables do not overlap at one height)."""
    angle = math.degrees(math.acos(float(np.clip(a.normal @ b.normal, -1.0, 1.0))))
    touching = bool(a.inside(b.polygon(), margin=0.05).any() or b.inside(a.polygon(), 0.05).any())
    if angle <= angle_deg and abs(float(a.signed_distance(b.centre)[0])) <= gap_m and touching:
        return True
    if angle > fit_angle_deg:
        return False
    for one, other in ((a, b), (b, a)):
        centre = other.polygon().mean(axis=0)
        if one.inside(centre[None])[0] and abs(float(one.signed_distance(centre)[0])) <= fit_gap_m:
            return True
    return False


def merge_tables(a: TablePlane, b: TablePlane) -> TablePlane:
    """One table from two views of it (see :func:`same_table`): the plane of the view with
    more of the top in it (the later one if they are alike), the outline around both, so a
    part hidden behind the arm in one view is still known, and the knee space either showed."""
    plane = a if a.inliers > 2 * b.inliers else b
    points = np.vstack([a.polygon(), b.polygon()])
    merged = _table_from_inliers(points, plane.normal, plane.offset, plane.rms)
    return TablePlane(
        merged.normal,
        merged.offset,
        merged.frame,
        merged.size,
        merged.hull,
        a.inliers + b.inliers,
        plane.rms,
        knee_space.union(a.knee, b.knee),
    )
