"""Which objects of the pile a higher one touches (seed 001's "least covered" first).

Seen from above, an object that lies partly under a neighbour, or has one leaning on its edge,
borders a higher one; lifted first, it carries the neighbour's weight and the friction
between them, and the seal opens (fresh seed 103's random bin_c try 0: two boxes lying flat
under a standing and a leaning one pulled 4.7 to 7 N off a 3 N seal, three lifts in a row).
A neighbour merely standing beside it borders it in the same way; the height map cannot tell
the two apart, and either way seed 001's order takes the higher one first.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from top_app.perception.bin.blobs import Blob

#: a neighbour whose top stands this much higher may lie on the object (a box's 26 mm
#: lying flat beside another: the slices put them in one layer, 12 mm apart at most)
COVER_M = 0.015
#: regions this near each other touch (the slices' cut between two objects is a cell or two)
TOUCH_M = 0.006


def covered_by(
    found: Sequence[Blob], shape: tuple[int, int], cell_m: float
) -> dict[int, tuple[int, ...]]:
    """For each blob's label the labels of the blobs ``COVER_M`` higher that touch it (within
    ``TOUCH_M``), on a grid of ``shape`` with cells of ``cell_m``."""
    reach = max(1, round(TOUCH_M / cell_m))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * reach + 1, 2 * reach + 1))
    masks = {}
    for b in found:
        mask = np.zeros(shape, np.uint8)
        mask[b.cells[:, 0], b.cells[:, 1]] = 1
        masks[b.label] = mask
    out: dict[int, tuple[int, ...]] = {}
    for b in found:
        grown = cv2.dilate(masks[b.label], kernel).astype(bool)
        out[b.label] = tuple(
            other.label
            for other in found
            if other.top_m >= b.top_m + COVER_M and bool(masks[other.label][grown].any())
        )
    return out
