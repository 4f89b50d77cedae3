"""Topographical slice segmentation of a pile (seed 003, section 2.2), without a detector.

From the highest point down, the height map (a 3 x 3 median against the depth's noise, its
steps, the objects' sides and the creases between them, left out) is cut at levels ``step_m``
apart: at each level the cells at or above it form regions; a region that holds no object
yet starts a new one at its peak (down to ``depth_m`` below the top: the top layer), a region
that holds one grows that object, and a region that joins several (touching objects share
their boundary's points) is split between them by proximity, each cell to the nearest, where
each peak rises ``PROMINENCE_M`` above the join (a lesser peak is noise on a top, and its
cells go to the others). Touching objects are so kept apart as long as each has a peak of its
own (two flat tops at one height are not: the blobs' solidity tells). The blobs close each
object into its convex hull (the seed's step 7).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

STEP_M = 0.003  # between slices: a box's 28 mm side is nine of them
DEPTH_M = 0.05  # below the highest point: the top layer
MIN_CELLS = 30  # smaller regions are noise or a sliver of something below (2 mm cells: 1.2 cm2)
#: a peak must rise this far above where it meets another to be an object of its own (the
#: depth's noise at a metre is a few millimetres; a gelatin box is 28 mm thick)
PROMINENCE_M = 0.008
EDGE_M = 0.006  # a height step this large between neighbouring cells is an edge
EDGE_MEDIAN = 5


def slice_segments(
    heights: np.ndarray,
    step_m: float = STEP_M,
    depth_m: float = DEPTH_M,
    min_cells: int = MIN_CELLS,
    prominence_m: float = PROMINENCE_M,
) -> np.ndarray:
    """Labels (0: none, 1..N: objects, numbered as their peaks were met, highest first) of the
    height map's top layer."""
    valid = np.isfinite(heights) & (heights > 0)
    labels = np.zeros(heights.shape, np.int32)
    if not valid.any():
        return labels
    smooth = np.where(valid, ndimage.median_filter(np.nan_to_num(heights), size=3), -np.inf)
    top = float(smooth.max())
    h = np.where(_steps(heights, valid), -np.inf, smooth)  # edges and creases: no region's
    peaks: dict[int, float] = {}
    # objects start down to ``depth_m`` below the top and grow a prominence further, so that
    # the last ones met are whole, not the specks of their tops the noise lets through first
    last_start = top - depth_m
    for level in np.arange(top, max(last_start - prominence_m, 0.0) - 1e-9, -step_m):
        regions, n = ndimage.label(h >= level)
        for k, holds in _labels_per_region(regions, labels, n):
            region = regions == k
            if not holds:
                if level >= last_start - 1e-9:
                    peaks[len(peaks) + 1] = float(h[region].max())
                    labels[region] = len(peaks)
                continue
            # a peak that rises less than the prominence above this level is the noise on a
            # top (or a bump on it), not an object of its own: its cells are shared out again
            strong = [label for label in holds if peaks[label] - level >= prominence_m]
            if len(strong) <= 1:
                keep = strong[0] if strong else max(holds, key=lambda label: peaks[label])
                labels[region & np.isin(labels, holds)] = keep
                labels[region & (labels == 0)] = keep
            else:
                labels[region & np.isin(labels, [x for x in holds if x not in strong])] = 0
                _split_by_proximity(labels, region, strong)
    return _drop_small(labels, min_cells)


def _steps(heights: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Cells where the height changes by more than ``EDGE_M`` within their 3 x 3 neighbourhood
    (of a ``EDGE_MEDIAN`` median: the depth's noise on a flat top is no step): the sides of
    objects and the creases between two lying side by side at one height, which have no peak
    of their own to keep them apart."""
    h = np.where(valid, ndimage.median_filter(np.nan_to_num(heights), size=EDGE_MEDIAN), -np.inf)
    low = ndimage.minimum_filter(np.where(valid, h, np.inf), size=3)
    high = ndimage.maximum_filter(h, size=3)
    return valid & (high - low > EDGE_M)


def _labels_per_region(regions: np.ndarray, labels: np.ndarray, n: int):
    """(region, the object labels already in it), for each region of this slice."""
    inside = (regions > 0) & (labels > 0)
    pairs = np.unique(np.column_stack([regions[inside], labels[inside]]), axis=0)
    holds: dict[int, list[int]] = {k: [] for k in range(1, n + 1)}
    for region, label in pairs:
        holds[int(region)].append(int(label))
    return holds.items()


def _split_by_proximity(labels: np.ndarray, region: np.ndarray, holds: list[int]) -> None:
    """Give the region's unlabelled cells to the nearest of the objects it holds."""
    mine = region & np.isin(labels, holds)
    _, (ri, ci) = ndimage.distance_transform_edt(~mine, return_indices=True)
    free = region & (labels == 0)
    labels[free] = labels[ri[free], ci[free]]


def _drop_small(labels: np.ndarray, min_cells: int) -> np.ndarray:
    """Objects of fewer than ``min_cells`` cells removed, the rest numbered 1..N in order."""
    counts = np.bincount(labels.ravel())
    keep = [k for k in range(1, len(counts)) if counts[k] >= min_cells]
    out = np.zeros_like(labels)
    for new, old in enumerate(keep, start=1):
        out[labels == old] = new
    return out
