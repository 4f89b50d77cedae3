"""The direction and size of a blob's top face where it is a rectangle (a box, a card, a
packet): what the placement turns the object by when its orientation is required.

Seen whole, the smallest enclosing rectangle of the face's cells gives it. Seen in part (the
bin's near wall hides a strip of the floor behind it from the head: a box lying there showed
two thirds of its top, cut along the wall's shadow, and its axes came out 40 degrees off),
the cut is not an edge of the object: only the face's boundary cells that border cells seen
lower (the floor, a neighbour's side) are. Those lie on the rectangle's four sides, so the
direction is the one in which most of them lie on the extreme lines of their projections
(rotating calipers over the edges that were seen), and the long side is the face's longer
extent along the two directions.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from scipy import ndimage

#: a silhouette that fills this share of its smallest enclosing rectangle is a rectangle
RECTANGULAR = 0.85
#: at least this share of the seen edges must lie on the four sides
ON_SIDES = 0.8
STEP_DEG = 1.0  # the directions tried, in 0 to 90 degrees
MIN_EDGE_CELLS = 12


def rectangle(xy: np.ndarray, cell: float) -> tuple[float, float, float] | None:
    """(direction of the longer side, its length, the shorter side's) of the cells' smallest
    enclosing rectangle where they fill it (``RECTANGULAR``); None for other shapes."""
    rect = cv2.minAreaRect(xy.astype(np.float32))
    (w, h), deg = rect[1], rect[2]
    if w * h <= 0 or len(xy) * cell * cell / (w * h) < RECTANGULAR:
        return None
    angle = math.radians(deg)
    return (angle, w, h) if w >= h else (angle + math.pi / 2, h, w)


def cut_by_the_unseen(face: np.ndarray, heights: np.ndarray) -> bool:
    """Whether the face borders cells no depth point fell in (it may go on under them)."""
    return bool((ndimage.binary_dilation(face) & np.isnan(heights) & ~face).any())


def seen_edges_rectangle(
    face: np.ndarray, heights: np.ndarray, to_bin, cell: float
) -> tuple[float, float, float] | None:
    """(direction of the longer side, its visible length, the other's) from the face's
    boundary cells that border seen cells outside it; None where they are too few or no
    direction puts ``ON_SIDES`` of them on the rectangle's sides."""
    outside_seen = np.isfinite(heights) & ~face
    edge = face & ndimage.binary_dilation(outside_seen)
    rows, cols = np.nonzero(edge)
    if len(rows) < MIN_EDGE_CELLS:
        return None
    pts = to_bin(rows, cols)
    frows, fcols = np.nonzero(face)
    all_pts = to_bin(frows, fcols)
    best: tuple[float, float] | None = None
    for deg in np.arange(0.0, 90.0, STEP_DEG):
        t = math.radians(float(deg))
        u, v = np.array([math.cos(t), math.sin(t)]), np.array([-math.sin(t), math.cos(t)])
        on = _on_two_lines(pts @ u, cell) | _on_two_lines(pts @ v, cell)
        share = float(on.mean())
        if best is None or share > best[0]:
            best = (share, t)
    assert best is not None
    share, t = best
    if share < ON_SIDES:
        return None
    u, v = np.array([math.cos(t), math.sin(t)]), np.array([-math.sin(t), math.cos(t)])
    ext_u = float(np.ptp(np.percentile(all_pts @ u, (1, 99))))
    ext_v = float(np.ptp(np.percentile(all_pts @ v, (1, 99))))
    return (t, ext_u, ext_v) if ext_u >= ext_v else (t + math.pi / 2, ext_v, ext_u)


def _on_two_lines(p: np.ndarray, cell: float) -> np.ndarray:
    """Which projections lie on the two most crowded lines across this axis (a rectangle's
    two sides; the cut, not an edge, crowds none of them as its points are few and spread)."""
    k = np.round(p / cell).astype(int)
    k -= k.min()
    counts = np.bincount(k)
    smooth = np.convolve(counts, np.ones(3, int), mode="same")
    first = int(np.argmax(smooth))
    rest = smooth.copy()
    rest[max(0, first - 3) : first + 4] = 0
    second = int(np.argmax(rest))
    return (np.abs(k - first) <= 1) | ((np.abs(k - second) <= 1) & (rest[second] > 0))
