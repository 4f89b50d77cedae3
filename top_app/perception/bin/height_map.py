"""The pile as a height map over the bin's floor: what the slices and the blobs work on.

Why a grid in the bin's own frame: the slices of seed 003 are contours of equal height above
the floor, and the blobs are 2-D shapes in the floor's plane; in the camera's image a tilted
view would shear both. Each cell keeps the highest point that falls in it (the top surface is
what the hand meets); cells no point fell in are NaN (a shadow, a shiny spot, the walls' hidden
strip).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from top_app.perception.pointcloud import depth_to_points
from top_app.robot.types import CameraFrame, Pose

CELL_M = 0.002  # fine enough for a coin's 23 mm (11 cells across), coarse enough to fill
WALL_MARGIN_M = 0.008  # points this near the walls are the walls' (depth noise), not the pile's
FILL_CELLS = 2.0  # gaps this narrow between depth points are closed (see _fill_gaps)
FLOOR_MARGIN_M = 0.003  # points this little above the floor are the floor (a card is 0.8 mm)
EDGE_CELLS = 2  # an object's region may begin this many cells in from its top's seen edge


@dataclass(frozen=True)
class BinView:
    """The bin as the robot knows it: ``floor`` the pose of its inner floor's centre (z up,
    x along its length), ``inner`` its inside length, width and wall height (m)."""

    floor: Pose
    inner: tuple[float, float, float]

    def local(self, points: np.ndarray) -> np.ndarray:
        """Map-frame points (N, 3) in the floor's frame."""
        return (np.asarray(points, float) - self.floor.position) @ self.floor.rotation.as_matrix()


@dataclass(frozen=True)
class HeightMap:
    """Height above the bin's floor (m) per cell, rows along the bin's y, columns along its x;
    cell (0, 0) at the inner corner (-length/2, -width/2). 0 is the floor seen, NaN a cell no
    depth point fell in."""

    heights: np.ndarray
    cell_m: float
    view: BinView

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape  # type: ignore[return-value]

    def to_bin(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """(N, 2) bin-frame x, y of cell centres."""
        length, width, _ = self.view.inner
        x = -length / 2 + (np.asarray(cols, float) + 0.5) * self.cell_m
        y = -width / 2 + (np.asarray(rows, float) + 0.5) * self.cell_m
        return np.column_stack([x, y])

    def cells(self, local: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rows, columns, inside) of the cells floor-frame points (N, 3) fall in: clipped to
        the grid, ``inside`` where they were on it."""
        length, width, _ = self.view.inner
        cols = np.floor((local[:, 0] + length / 2) / self.cell_m).astype(int)
        rows = np.floor((local[:, 1] + width / 2) / self.cell_m).astype(int)
        n_rows, n_cols = self.shape
        inside = (rows >= 0) & (rows < n_rows) & (cols >= 0) & (cols < n_cols)
        return np.clip(rows, 0, n_rows - 1), np.clip(cols, 0, n_cols - 1), inside

    def to_map(self, xy: np.ndarray, z: np.ndarray | float = 0.0) -> np.ndarray:
        """Bin-frame (x, y) at height ``z`` above the floor into the map frame."""
        xy = np.atleast_2d(np.asarray(xy, float))
        z = np.broadcast_to(np.asarray(z, float), (len(xy),))
        return self.view.floor.transform_points(np.column_stack([xy, z]))


def height_map(frame: CameraFrame, view: BinView, cell_m: float = CELL_M) -> HeightMap:
    """The frame's depth points inside the bin, binned onto the floor's grid (highest per cell)."""
    length, width, depth = view.inner
    rows, cols = round(width / cell_m), round(length / cell_m)
    heights = np.full((rows, cols), np.nan)
    if frame.depth is None or frame.dropped:
        return HeightMap(heights, cell_m, view)
    points = depth_to_points(frame)
    local = view.local(points)
    inside = (
        (np.abs(local[:, 0]) < length / 2 - WALL_MARGIN_M)
        & (np.abs(local[:, 1]) < width / 2 - WALL_MARGIN_M)
        & (local[:, 2] > -FLOOR_MARGIN_M)
        & (local[:, 2] < depth + 0.1)  # above the walls: the robot's own hand, not the pile
    )
    local = local[inside]
    c = np.clip(((local[:, 0] + length / 2) / cell_m).astype(int), 0, cols - 1)
    r = np.clip(((local[:, 1] + width / 2) / cell_m).astype(int), 0, rows - 1)
    flat = np.full(rows * cols, -np.inf)
    np.maximum.at(flat, r * cols + c, local[:, 2])
    heights = np.where(np.isfinite(flat), flat, np.nan).reshape(rows, cols)
    heights[heights < FLOOR_MARGIN_M] = 0.0  # the floor, seen
    return HeightMap(_fill_gaps(heights), cell_m, view)


def _fill_gaps(heights: np.ndarray, reach: float = FILL_CELLS) -> np.ndarray:
    """Cells no point fell in, within ``reach`` cells of one that has a height, get the nearest
    one's: at a slant view the pixels' footprints are sparser than the grid, and the gaps
    would cut each top into specks; wider holes (shadows) stay unseen."""
    missing = np.isnan(heights)
    if not missing.any() or missing.all():
        return heights
    distance, (ri, ci) = ndimage.distance_transform_edt(missing, return_indices=True)
    out = heights.copy()
    fill = missing & (distance <= reach)
    out[fill] = heights[ri[fill], ci[fill]]
    return out


def _from_near_wall(heights: HeightMap, eye_xy: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """``grid`` (one value per cell) as lines of cells across the wall nearest ``eye_xy``
    (map), each running from that wall inwards."""
    local = heights.view.local(np.array([[eye_xy[0], eye_xy[1], 0.0]]))[0, :2]
    length, width, _ = heights.view.inner
    axis = int(np.argmax(np.abs(local) / (np.array([length, width]) / 2)))
    lines = grid if axis == 0 else grid.T  # rows along y, columns along x: each along ``axis``
    return lines[:, ::-1] if local[axis] > 0 else lines


def _first_seen(heights: HeightMap, eye_xy: np.ndarray) -> np.ndarray:
    """Per line from the near wall inwards, the index of its first cell seen (the line's
    length where none is)."""
    lines = _from_near_wall(heights, eye_xy, np.isfinite(heights.heights))
    return np.where(lines.any(axis=1), lines.argmax(axis=1), lines.shape[1])


def hidden_behind_near_wall(heights: HeightMap, eye_xy: np.ndarray) -> float:
    """How deep (m) the floor behind the wall nearest ``eye_xy`` (map) went unseen: per line
    of cells across that wall, the distance from the wall to the first cell seen, the median
    of them. A wall hides what lies behind it from a head that looks over it from the side
    (10 cm of floor from the bin's stand: a packet lying there was left in the bin)."""
    first = _first_seen(heights, eye_xy)
    return float(np.median(first) * heights.cell_m) if first.size else 0.0


def cut_by_near_wall(
    heights: HeightMap, labels: np.ndarray, eye_xy: np.ndarray, hidden_m: float
) -> set[int]:
    """The objects (``labels``' regions) whose seen top begins where the near wall's shadow
    ends at that top's height, on lines whose floor the shadow hid more than ``hidden_m`` of:
    the rest of each may lie in the shadow (a cracker box seen 69 x 35 mm of its 100 x 62,
    picked at the seen part's centre, peeled off on every lift: fresh random bin_c try 4 of
    seed 53). The sight line over the wall comes down towards the floor, so at a top ``h``
    over the floor of a wall ``H`` high the shadow is ``(1 - h / H)`` of the floor's; a top
    that begins beyond that begins there (a box lying 10 cm in, seen whole, is not cut)."""
    first = _first_seen(heights, eye_xy)
    lines = _from_near_wall(heights, eye_xy, labels)
    tops = _from_near_wall(heights, eye_xy, heights.heights)
    rows = np.flatnonzero((first * heights.cell_m > hidden_m) & (first < lines.shape[1]))
    if not len(rows):
        return set()
    on_floor = tops[rows, first[rows]] <= FLOOR_MARGIN_M
    floor_shadow = np.median(first[rows][on_floor] if on_floor.any() else first[rows])
    wall = heights.view.inner[2]
    h = np.clip(tops[rows, first[rows]], 0.0, wall)
    grazed = first[rows] <= floor_shadow * (1.0 - h / wall) + EDGE_CELLS
    rows = rows[grazed]
    # the slices' regions may begin a cell or two in from a top's seen edge
    cols = np.minimum(first[rows, None] + np.arange(EDGE_CELLS + 1), lines.shape[1] - 1)
    return {int(v) for v in lines[rows[:, None], cols].ravel() if v > 0}
