"""Bolts standing on their heads on the work table, from the scan's background difference.

A bolt dropped from the release height lands on its flat 8.5 mm head about as often as on its
side (the shipped fixture mission: six of eleven bolts the magnet took were standing). Seen
from the scan's height a standing bolt is its head's top and the shank's end over it: a round
speck of some 30 pixels, which the regions' speck filter (50 pixels) drops, so the robot
took the table there for bare. The magnet's field then drew the standing bolt up by the end of
its shank as the face came down on a lying neighbour (it hangs head down and is let into no
hole; it covers a twelfth of what a head does and falls off at the insertion's force).

So the scan looks for them: regions too small to be a lying bolt and about the size of a head
seen from above (``AREA_RANGE`` times the head's disc on the table), and round
(``MAX_ELONGATION``: a lying bolt's region is four times as long as it is wide, a standing
one's at most twice, the shank's end seen a little askew). Their centres are the head's
(within 3 mm in the probes: the head's disc is most of the region).
"""

from __future__ import annotations

import math

import numpy as np

from top_app.perception.work_table.on_table import on_table
from top_app.perception.work_table.regions import table_regions
from top_app.robot.types import CameraFrame

#: the smallest region (px) taken for a standing bolt: a head 8.5 mm across is some 20 px at
#: the scan's 1.4 mm pixels; the speck filter's 50 px would drop it
STANDING_MIN_AREA_PX = 8
#: a standing bolt's region's area over its head's disc on the table (1.1 to 1.6 in probes:
#: the shank's end seen a little off the axis, the closing's rim)
AREA_RANGE = (0.6, 2.2)
#: the square root of the ratio of the region's second moments (1.1 to 2.0 standing, 4 lying)
MAX_ELONGATION = 2.5


def elongation(pixels: np.ndarray) -> float:
    """How many times as long as wide a region is (its second moments' square-root ratio)."""
    if len(pixels) < 3:
        return 1.0
    values = np.linalg.eigvalsh(np.cov(pixels.astype(float).T))
    return float(math.sqrt(values[-1] / max(values[0], 1e-6)))


def standing_bolts(
    frame: CameraFrame,
    bare_rgb: np.ndarray,
    table_z: float,
    head_d_m: float,
    around: tuple[float, float],
    radius_m: float,
) -> tuple[dict, ...]:
    """The bolts standing on their heads within ``radius_m`` of ``around`` (map x, y): each
    one's head centre on the table (``centre``, map) and its region's area (mm^2)."""
    disc = math.pi * (head_d_m / 2) ** 2
    lo, hi = AREA_RANGE[0] * disc, AREA_RANGE[1] * disc
    found = []
    regions = table_regions(bare_rgb, frame.rgb, min_area_px=STANDING_MIN_AREA_PX)
    for t in on_table(frame, regions, table_z):
        if math.dist(t.centre, around) > radius_m or not lo <= t.area_m2 <= hi:
            continue
        if elongation(t.region.pixels()) > MAX_ELONGATION:
            continue
        found.append({"centre": [round(v, 4) for v in t.centre],
                      "area_mm2": round(1e6 * t.area_m2, 1)})  # fmt: skip
    return tuple(found)
