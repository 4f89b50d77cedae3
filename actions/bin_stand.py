"""Where to stand to see into a bin: nearer it when its near wall hid the floor behind it.

The head looks over the bin's near wall from the side; from the stand a mission gives (the
robot 0.45 m from the bench), the wall hid 10 cm of floor, and a packet lying there was left
in the bin as if it were empty (seed 41's random bin_a try 4). From nearer, the sight line
over the wall comes down closer to it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from actions.bin_candidates import first_rate
from actions.bin_look import HIDDEN_NEAR_M, BinLookResult
from actions.knee_look import BASE_FRONT_M
from top_app.perception.bin.height_map import hidden_behind_near_wall
from top_app.perception.table_plane import TablePlane
from top_app.planning.table_model import footprint_distance, rectangle_distance
from top_app.robot.types import Pose2D

#: a look that left more than ``HIDDEN_NEAR_M`` of the floor behind the near wall unseen is
#: taken again from as near the bin as the base can stand: its front this far from the
#: bench's edge (or the bin's wall, on the floor), a step of at least ``MIN_STEP_M``
CLOSE_GAP_M, MIN_STEP_M = 0.03, 0.05
#: a nearer look sees more of the same objects where their tops add up to this much more
MORE_TOP = 1.15


def nearer_stand(
    look: BinLookResult, here: Pose2D, tables: Sequence[TablePlane], bin_size: Sequence[float]
) -> tuple[float, Pose2D | None]:
    """(how deep the floor behind the near wall went unseen, the base pose along its heading
    from which to look again, or None where the look saw enough or the base stands about as
    near as it can)."""
    if look.heights is None or look.pose is None:
        return 0.0, None
    base_xy = np.array([here.x, here.y])
    hidden = hidden_behind_near_wall(look.heights, base_xy)
    if hidden <= HIDDEN_NEAR_M:
        return hidden, None
    bin_xy = look.pose.position[:2]
    gaps = [footprint_distance(t, base_xy) for t in tables if footprint_distance(t, bin_xy) < 0]
    half = np.asarray(bin_size, float) / 2
    gaps.append(rectangle_distance(look.pose.position, half, look.pose.heading, base_xy))
    step = min(gaps) - BASE_FRONT_M - CLOSE_GAP_M
    if step < MIN_STEP_M:
        return hidden, None
    c, s = math.cos(here.yaw), math.sin(here.yaw)
    return hidden, Pose2D(here.x + step * c, here.y + step * s, here.yaw)


def wants_a_nearer_look(look: BinLookResult, avoid: Sequence[Sequence[float]] = ()) -> bool:
    """Whether what lies behind the near wall matters to the next pick: the look has no
    point that is not a fallback (an object there may be; an empty bin is not said before
    the floor there is seen), or the first point's object is cut by the wall's shadow (its
    pick would go by the part seen). Otherwise its first point is picked from here: each
    nearer look costs about 20 s of robot time."""
    if look.heights is None:
        return False
    if not any(first_rate(c, avoid) for c in look.candidates):
        return True
    return look.candidates[0].blob.label in look.cut


def sees_more(closer: BinLookResult, first: BinLookResult) -> bool:
    """Whether the picks should go by the nearer look: it has points, and it sees more
    objects than the first, or as many with more of their tops (the part the wall's shadow
    cut off). From nearer the head's view holds less of the bin (46 % of its floor against
    70 %): it may leave far objects out, and taken alone it made an empty bin of one with a
    workpiece in it (seed 41's random bin_d try 1)."""
    if not closer.candidates:
        return False
    if not first.candidates or len(closer.objects) > len(first.objects):
        return True
    area = sum(b.area_m2 for b in first.objects)
    return (
        len(closer.objects) == len(first.objects)
        and sum(b.area_m2 for b in closer.objects) > MORE_TOP * area
    )
