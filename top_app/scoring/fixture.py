"""Scoring seed 002's fixture: which holes hold a bolt as the fixture means it to, from
ground truth only (where each bolt is, from the simulator).

A hole is filled when a bolt stands in it head up: its axis within ``UPRIGHT_DEG`` of the
block's, its shank's axis within half a hole of the hole's centre, and its head's underside
resting on the block's top (within ``SEATED_M``). A bolt leaning on an edge or lying on the
block fills nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.sim.ground_truth import GroundTruth
from top_app.sim.steel_parts import BOLT_HEAD_H_MM

UPRIGHT_DEG = 10.0
SEATED_M = 0.003
HEAD_UNDERSIDE_M = -BOLT_HEAD_H_MM / 2000  # below the bolt's origin (the head's centre)


def filled_holes(truth: GroundTruth, fixture: str, bolts: Sequence[str]) -> dict[int, str]:
    """Each filled hole (its index, row by row from the near side) and the bolt in it."""
    body = truth.sim.bodies[fixture]
    spec, frame = body.spec, body.info["frame"]
    top = spec.block_size()[2]
    holes = np.asarray(spec.hole_centres(), float)
    inverse = frame.rotation.inv()
    filled: dict[int, str] = {}
    for name in bolts:
        position, quat = truth.pose(name)
        local = inverse.apply(np.asarray(position, float) - frame.position)
        axis = (inverse * Rotation.from_quat(quat)).apply([0.0, 0.0, 1.0])
        if axis[2] < math.cos(math.radians(UPRIGHT_DEG)):
            continue
        seat = local + HEAD_UNDERSIDE_M * axis  # the head's underside, on the axis
        if abs(seat[2] - top) > SEATED_M:
            continue
        d = np.hypot(*(holes - seat[:2]).T)
        k = int(np.argmin(d))
        if d[k] <= spec.hole_m / 2 and k not in filled:
            filled[k] = name
    return filled
