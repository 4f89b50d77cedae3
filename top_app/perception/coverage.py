"""How much of a table top the head camera has seen closely enough to find a coin on it.

A find that says ``not_found`` must have looked at the whole top, not at the part the first
view happened to hold. The top is gridded in its own plane (``CELL_M`` cells, anchored in the
frame of the first view of it); each look marks the cells it shows:

- ``seen``: in the image, not hidden, and close enough that a coin there would span at least
  ``COIN_PX`` pixels across and ``COIN_MINOR_PX`` along its foreshortened side;
- ``far``: in the image but too far or too oblique for that;
- ``hidden``: something stands in front of it (an object on the top, the robot's arm).

The outline of the top grows with every view of the same table; cells in a ring of
``FRONTIER_M`` outside it that no image has shown yet are the frontier, where the top may go
on beyond what was seen. Turning the head helps only with cells no image has shown; far and
hidden cells need another base pose, which :meth:`TopCoverage.standpoint` suggests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from top_app.perception.pointcloud import in_image, project
from top_app.perception.table_plane import TablePlane, find_table, merge_tables, same_table
from top_app.robot.types import CameraFrame, Pose2D

CELL_M = 0.03
COIN_M = 0.023  # the smallest object the detector knows
COIN_PX = 9.0  # a coin this many pixels across (head camera, 640 wide) is found
COIN_MINOR_PX = 2.0  # ... and at least this many along its foreshortened side
BORDER_PX = 6  # cells this near the image border are not counted as seen
CUT_PX = 30  # top cells this near an image's border: the top may go on beyond it
HIDDEN_M = 0.02  # depth this much short of the plane: something stands in front
FRONTIER_M = 0.12
STAND_OFF_M = 0.5  # a suggested base pose stands this far out from the table's edge
CONE_RAD = math.radians(18.0)  # a look covers the cells within this angle of its aim


@dataclass
class TopCoverage:
    """The cells of one table top and what the looks so far showed of them."""

    table: TablePlane
    anchor: TablePlane
    seen: set[tuple[int, int]] = field(default_factory=set)
    far: set[tuple[int, int]] = field(default_factory=set)
    hidden: set[tuple[int, int]] = field(default_factory=set)
    viewed: set[tuple[int, int]] = field(default_factory=set)  # in some image at all
    cut: set[tuple[int, int]] = field(default_factory=set)  # top cells at an image's border
    clear: set[tuple[int, int]] = field(default_factory=set)  # ... and well inside one
    aimed: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)  # (eye, aim)

    @classmethod
    def start(
        cls, frame: CameraFrame, table: TablePlane | None, min_size_m: float = 0.25
    ) -> TopCoverage | None:
        """Coverage of ``table``, the top found in ``frame`` (None where there is none),
        that frame marked."""
        if table is None or min(table.size) < min_size_m:
            return None
        coverage = cls(table, table)
        coverage._mark(frame)
        return coverage

    # -- the grid ---------------------------------------------------------------------------

    def _centres(self, keys: np.ndarray) -> np.ndarray:
        """Map points of the cells ``keys`` (N, 2), on the anchor plane."""
        local = np.column_stack([(keys + 0.5) * CELL_M, np.zeros(len(keys))])
        return self.anchor.frame.transform_points(local)

    def _grid(self, grow_m: float) -> tuple[np.ndarray, np.ndarray]:
        """(keys, centres) of the cells over the table's outline grown by ``grow_m``."""
        corners = self.anchor.to_plane(self.table.corners())[:, :2]
        lo = np.floor((corners.min(axis=0) - grow_m) / CELL_M).astype(int)
        hi = np.ceil((corners.max(axis=0) + grow_m) / CELL_M).astype(int)
        ii, jj = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
        keys = np.column_stack([ii.ravel(), jj.ravel()])
        centres = self._centres(keys)
        keep = self.table.inside(centres, margin=grow_m)
        return keys[keep], centres[keep]

    def _top(self) -> tuple[np.ndarray, np.ndarray]:
        return self._grid(-CELL_M / 2)

    def _frontier(self) -> tuple[np.ndarray, np.ndarray]:
        keys, centres = self._grid(FRONTIER_M)
        outside = ~self.table.inside(centres, margin=0.0)
        reach = math.ceil(FRONTIER_M / CELL_M)
        near = range(-reach, reach + 1)
        cut = self.cut - self.clear

        def open_edge(key: tuple[int, int]) -> bool:
            """Unseen, and beside a part of the top that an image's border cut."""
            if key in self.viewed:
                return False
            return any((key[0] + a, key[1] + b) in cut for a in near for b in near)

        keep = outside & np.array([open_edge(tuple(k)) for k in keys], bool)
        return keys[keep], centres[keep]

    # -- looks ------------------------------------------------------------------------------

    def mark(self, frame: CameraFrame) -> None:
        """Add what ``frame`` shows: the top's outline grown by it, its cells marked."""
        if frame.dropped:
            return
        other = find_table(frame)
        if other is not None and same_table(self.table, other):
            self.table = merge_tables(self.table, other)
        self._mark(frame)

    def _mark(self, frame: CameraFrame) -> None:
        keys, centres = self._grid(FRONTIER_M)
        if not len(keys):
            return
        u, v, z = project(centres, frame)
        info = frame.info
        inside = in_image(u, v, info)
        inside &= (u >= BORDER_PX) & (u <= info.width - 1 - BORDER_PX)
        inside &= (v >= BORDER_PX) & (v <= info.height - 1 - BORDER_PX)
        inside &= z > info.near
        eye = np.asarray(frame.pose.position, float)
        ray = centres - eye
        distance = np.linalg.norm(ray, axis=1)
        cos = np.abs(ray @ self.table.normal) / np.maximum(distance, 1e-9)
        across = info.fx * COIN_M / np.maximum(distance, 1e-9)
        close = (across >= COIN_PX) & (across * cos >= COIN_MINOR_PX)
        depth = np.full(len(keys), np.nan)
        if frame.depth is not None and inside.any():
            rows = np.clip(np.round(v[inside]).astype(int), 0, info.height - 1)
            cols = np.clip(np.round(u[inside]).astype(int), 0, info.width - 1)
            depth[inside] = frame.depth[rows, cols]
        with np.errstate(invalid="ignore"):
            hidden = inside & ~(depth > z - HIDDEN_M)  # NaN depth: nothing returned, unseen
        top = self.table.inside(centres, margin=-CELL_M / 2)
        with np.errstate(invalid="ignore"):
            edge = np.minimum(np.minimum(u, info.width - 1 - u), np.minimum(v, info.height - 1 - v))
            at_border = top & in_image(u, v, info) & (edge < CUT_PX)
            well_inside = top & in_image(u, v, info) & (edge >= CUT_PX)
        for k, key in enumerate(map(tuple, keys)):
            if at_border[k]:
                self.cut.add(key)
            elif well_inside[k]:
                self.clear.add(key)
            if not inside[k]:
                continue
            self.viewed.add(key)
            if not top[k] or key in self.seen:
                continue
            if hidden[k]:
                self.hidden.add(key)
            elif close[k]:
                self.seen.add(key)
                self.far.discard(key)
                self.hidden.discard(key)
            else:
                self.far.add(key)

    # -- what is left -----------------------------------------------------------------------

    def unseen(self) -> tuple[np.ndarray, np.ndarray]:
        """(keys, centres) of the top's cells not yet seen closely enough."""
        keys, centres = self._top()
        left = np.array([tuple(k) not in self.seen for k in keys], bool)
        return (keys[left], centres[left]) if len(keys) else (keys, centres)

    def unseen_m2(self) -> float:
        return len(self.unseen()[0]) * CELL_M**2

    def fraction_seen(self) -> float:
        keys, _ = self._top()
        return 1.0 if not len(keys) else sum(tuple(k) in self.seen for k in keys) / len(keys)

    def head_targets(self) -> np.ndarray:
        """Centres of the cells a turn of the head may still show: top cells and frontier
        cells no image has held, less those a look already aimed near."""
        keys, centres = self.unseen()
        fresh = np.array([tuple(k) not in self.viewed for k in keys], bool)
        points = [centres[fresh] if len(keys) else centres, self._frontier()[1]]
        points = np.vstack([p.reshape(-1, 3) for p in points])
        for eye, aim in self.aimed:  # a look aimed there did not show it: beyond the head's reach
            rays = points - eye
            rays /= np.linalg.norm(rays, axis=1, keepdims=True)
            axis = (aim - eye) / np.linalg.norm(aim - eye)
            points = points[rays @ axis < math.cos(CONE_RAD / 2)]
        return points

    def next_aim(self, eye: np.ndarray, min_cells: int = 6) -> np.ndarray | None:
        """Where to aim the next look: the head target whose cone holds the most targets, or
        None where fewer than ``min_cells`` are left for any look to show."""
        targets = self.head_targets()
        if len(targets) < min_cells:
            return None
        rays = targets - eye
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        candidates = rays[:: max(1, len(rays) // 300)]
        held = (candidates @ rays.T) > math.cos(CONE_RAD)
        counts = held.sum(axis=1)
        best = int(np.argmax(counts))
        if counts[best] < min_cells:
            return None
        aim = targets[held[best]].mean(axis=0)  # the middle of what that look will hold
        self.aimed.append((np.asarray(eye, float), aim))
        return aim

    def standpoint(self, base: Pose2D, min_m2: float = 0.002) -> tuple[Pose2D, np.ndarray] | None:
        """A base pose facing the top's largest unseen part from the nearest side of the
        table, ``STAND_OFF_M`` out from its edge, and the middle of that part (to look at);
        None where (almost) all of it was seen. Of a long table seen in its middle, the two
        ends are apart: the mean of both is the middle already seen."""
        keys, centres = self.unseen()
        if len(centres) * CELL_M**2 < min_m2:
            return None
        target = _middle_of_largest(keys, centres)
        local = self.table.to_plane(target[None])[0, :2]
        half = self.table.size / 2
        sides = [  # (distance to the side, outward unit vector in the table frame)
            (half[0] - local[0], np.array([1.0, 0.0])),
            (half[0] + local[0], np.array([-1.0, 0.0])),
            (half[1] - local[1], np.array([0.0, 1.0])),
            (half[1] + local[1], np.array([0.0, -1.0])),
        ]
        gap, out = min(sides, key=lambda s: s[0])
        foot = local + out * (gap + STAND_OFF_M)
        stand = self.table.frame.transform_points(np.array([[*foot, 0.0]]))[0]
        if math.hypot(stand[0] - base.x, stand[1] - base.y) < 0.15:
            return None  # standing there already
        yaw = math.atan2(target[1] - stand[1], target[0] - stand[0])
        return Pose2D(float(stand[0]), float(stand[1]), yaw), target


def _middle_of_largest(keys: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """The cell nearest the middle of the largest 8-connected region of the cells ``keys``
    (N, 2) with ``centres`` (N, 3): a point of that region even where it is bent or a ring."""
    lo = keys.min(axis=0)
    grid = np.zeros(tuple(keys.max(axis=0) - lo + 1), dtype=bool)
    grid[tuple((keys - lo).T)] = True
    labels, count = ndimage.label(grid, structure=np.ones((3, 3), dtype=int))
    of_cell = labels[tuple((keys - lo).T)]
    largest = np.argmax(np.bincount(of_cell, minlength=count + 1)[1:]) + 1
    region = centres[of_cell == largest]
    middle = region.mean(axis=0)
    return region[np.argmin(np.linalg.norm(region - middle, axis=1))]
