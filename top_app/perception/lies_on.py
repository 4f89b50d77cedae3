"""Detections that lie on a larger object's top are taken for its print, not for objects.

The detector scores a card's chip or hologram disc as a coin at 0.5 now and then when the
card is far (12 x 8 pixels at a metre): the find took it, the close look chased discs in the
card's print and the pick sealed on the card (wild seed 197 try 6). A small object lying on
another object's top cannot be told from the print on it by depth (a coin stands 2 mm above
a card, under the depth's noise at that range), so the simpler reading wins: a detection
whose centre lies inside a larger detection's outline, scored no higher than it, is part of
that object. A coin the detector is surer of than of the card under it is still taken, and
only a class that covers a small part of the other's top can be its print: a card lying on
the gelatin box (the thesis's Figure 5.4a) covers most of it and is a card.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from top_app.perception.detector.infer import Detection
from top_app.perception.localize import DIAMETER, FOOTPRINT

#: the other class's top is at least this many times the small one's (coin on card: 11)
LARGER_BY = 4.0


def top_area(label: str) -> float | None:
    """The class's top face (m^2) as the object models know it; None for an unknown class."""
    if label in DIAMETER:
        return math.pi * (DIAMETER[label] / 2) ** 2
    if label in FOOTPRINT:
        return FOOTPRINT[label][0] * FOOTPRINT[label][1]
    return None


def _outline(d: Detection) -> np.ndarray | None:
    """The convex outline of ``d``'s mask (the print the small detection claims is missing
    from the mask, so the mask alone has a hole there); None for a mask under 3 pixels."""
    ys, xs = np.nonzero(d.mask)
    if len(xs) < 3:
        return None
    return cv2.convexHull(np.stack([xs, ys], axis=1).astype(np.float32))


def lies_on(small: Detection, other: Detection) -> bool:
    """True where ``small`` is, by the rule above, part of ``other``'s top."""
    if other.label == small.label or other.score < small.score:
        return False
    small_top, other_top = top_area(small.label), top_area(other.label)
    if small_top is None or other_top is None or other_top < LARGER_BY * small_top:
        return False
    outline = _outline(other)
    if outline is None:
        return False
    cx, cy = small.centre
    return cv2.pointPolygonTest(outline, (float(cx), float(cy)), False) >= 0


def carrier(small: Detection, detections: list[Detection]) -> Detection | None:
    """The detection ``small`` lies on, or None where it lies on none."""
    return next((d for d in detections if d is not small and lies_on(small, d)), None)
