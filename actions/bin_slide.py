"""Whether a pick should slide its object towards the bin's middle, or tip it over, before
lifting it.

The HSR's arm comes in over the bin's near wall, and the cup cannot reach a point much
closer than 9 cm to it at a pile's floor (docs/bin-picking.md): a cracker box lying there was
sealed 16-39 mm off its centre of mass, where the cup could reach, and peeled off on every
lift (fresh random bin_c try 4 of seed 53); the look had seen only the part of its top the
wall's shadow left (69 x 35 mm of 100 x 62), so even its centre was not known. A person
would slide it out first. Sealed where the cup reaches, the object's weight rests on what it
lies on, and a slide loads the seal with the friction alone (about half its weight against a
lip that holds 2.4 N sideways); let go in the middle, it is looked at again whole and picked
at its centre. An object standing on its end or side is tipped over the same way: sealed at
its narrow top, the top turned about its foot's edge until it falls, let go, picked lying flat.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from actions.bin_candidates import Candidate, missed_before, narrow
from actions.bin_look import BinLookResult

#: a pick point this far from its object's top's centre, where its centre of mass is not
#: known, may hold a heavy object off the cup's axis (a 100 g box at 12 mm takes 3/4 of the
#: hold; the lift's accelerations come on top)
OFF_CENTRE_M = 0.012
#: lighter objects hold off their centre (a 12 g packet at its end takes a tenth of the hold)
LIGHT_KG = 0.03
SLIDE_M = 0.06  # the longest slide: about what the cup cannot reach at the near wall
#: a slide shorter than this is not worth the let-go and the look after it; an object this
#: near the bin's middle is off-centre for another reason (a neighbour)
MIN_SLIDE_M = 0.02
#: an object whose narrow top stands at least this many times its width above the bin's floor
#: stands on its end or side: held at that top, its weight hangs centimetres under the cup, a
#: lift that drags its foot or a lean against the wall peels it off (a cracker box, 100 mm on
#: end, failed three lifts in a row, seed 73's random bin_c try 1); tipped over, it lies flat
TALL_RATIO = 1.5
#: how far the sealed top is turned about the foot's edge: past where the weight tips it over
#: (a 26 mm foot under a 100 mm box tips beyond 15 degrees), short of the arm's reach
TIP_RAD = math.radians(35.0)


@dataclass(frozen=True)
class Tip:
    """Tip a standing object over: the sealed top turned by ``angle`` about the line through
    ``pivot`` (its foot's edge, map frame) along ``axis``, then let go."""

    pivot: tuple[float, float, float]
    axis: tuple[float, float, float]
    angle: float


def tip_for(
    c: Candidate, look: BinLookResult, avoid: Sequence[Sequence[float]] = ()
) -> tuple[Tip, ...]:
    """How to tip ``c``'s object over across its narrow side, where it stands (a narrow top
    ``TALL_RATIO`` times its width above the floor), is not known to be light and a pick of
    it missed before (its top's centre in ``avoid``): towards the bin's middle first, then
    the other way (the arm may have room for one only); none for any other object. Its foot
    is taken to stand on the bin's floor under the top. A standing box that lifts cleanly is
    picked as it stands: tipped first in a crowded pile, a box fell against its neighbours
    and every pick after it missed (fresh seed 83's random bin_box try 2: none placed, four
    of five without the tip)."""
    if look.pose is None or not narrow(c) or (c.mass_kg is not None and c.mass_kg < LIGHT_KG):
        return ()
    if not missed_before(c, avoid):
        return ()
    width, height = min(c.size[:2]), float(c.size[2])
    if height < TALL_RATIO * width:
        return ()
    across = np.array([-math.sin(c.yaw), math.cos(c.yaw), 0.0])  # the top's minor axis
    centre = np.asarray(c.centre, float)
    if across[:2] @ (np.asarray(look.pose.position, float)[:2] - centre[:2]) < 0:
        across = -across
    tips = []
    for way in (across, -across):
        pivot = centre + way * width / 2 - np.array([0.0, 0.0, height])
        axis = np.cross([0.0, 0.0, 1.0], way)
        tips.append(Tip(tuple(map(float, pivot)), tuple(map(float, axis)), TIP_RAD))
    return tuple(tips)


def slide_for(c: Candidate, look: BinLookResult) -> np.ndarray | None:
    """The map-frame (x, y) slide that takes ``c``'s object towards the bin's middle before
    it is lifted, or None. Slid are objects not known to be light: where the seal at ``c``
    would not hold the weight at the object's known centre of mass (``Candidate.holds``), or,
    that not known, where ``c`` lies off the top's centre; and where the near wall's shadow
    cut the object's top (its centre is not known either)."""
    if look.pose is None:
        return None
    if c.mass_kg is not None and c.mass_kg < LIGHT_KG:
        return None
    centre = np.asarray(c.com if c.com is not None else c.centre, float)
    if c.com is not None:
        off_centre = not c.holds()
    else:
        off_centre = float(np.linalg.norm(np.asarray(c.point)[:2] - centre[:2])) > OFF_CENTRE_M
    if not off_centre and c.blob.label not in look.cut:
        return None
    towards = np.asarray(look.pose.position, float)[:2] - centre[:2]
    distance = float(np.linalg.norm(towards))
    if distance < MIN_SLIDE_M:
        return None
    return towards / distance * min(SLIDE_M, distance)
