"""A pick point from the registered model: where the object's pose says the cup can hold it.

Seed 001 computes its pick pose from the object's registered pose. The slices' pick points
lie on the region the camera saw highest, and for a part whose top steps that is not where
the cup should go: the workpiece's boss is its highest face, 18 mm beside its centre of mass,
and the workpiece peeled off the cup on every lift from it. The model knows its faces: on
each that faces up (and is not covered by another of the model's boxes), the cup's rim with
a margin inside it, the point nearest the centre of mass is the one whose seal carries the
least peel. The centre of mass is the model's origin (the plate's centre for the workpiece).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from top_app.perception.registration.model_cloud import Box
from top_app.robot.seal_loads import CUP_RIM_RADIUS_M

GRID_M = 0.002
MARGIN_M = 0.003  # the rim this far inside the face's edges
MAX_TILT_DEG = 35.0  # a face steeper than this does not face up
RIM_SAMPLES = 16
_ANGLES = np.linspace(0.0, 2 * math.pi, RIM_SAMPLES, endpoint=False)


def _inside(box: Box, points: np.ndarray, grow: float = 0.0) -> np.ndarray:
    half = np.asarray(box.size) / 2 + grow
    return (np.abs(points - np.asarray(box.centre)) <= half).all(axis=1)


def _face_points(box: Box, sign: float) -> tuple[np.ndarray, np.ndarray]:
    """The grid on the box's +z (``sign`` 1) or -z face, model frame, and its normal."""
    sx, sy, sz = box.size
    nx, ny = int(sx / 2 / GRID_M), int(sy / 2 / GRID_M)  # centred: the face's middle on it
    gx, gy = np.meshgrid(np.arange(-nx, nx + 1) * GRID_M, np.arange(-ny, ny + 1) * GRID_M)
    pts = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, sign * sz / 2)])
    return pts + np.asarray(box.centre), np.array([0.0, 0.0, sign])


def _seals(box: Box, others: Sequence[Box], centres: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Which cup centres on ``box``'s face have the whole rim (and margin) on the face, none
    of it under another box of the model."""
    r = CUP_RIM_RADIUS_M + MARGIN_M
    ring = np.column_stack([r * np.cos(_ANGLES), r * np.sin(_ANGLES), np.zeros(RIM_SAMPLES)])
    ok = np.ones(len(centres), dtype=bool)
    half = np.asarray(box.size)[:2] / 2
    for offset in (*ring, np.zeros(3)):
        p = centres + offset
        ok &= (np.abs(p[:, :2] - np.asarray(box.centre)[:2]) <= half).all(axis=1)
        probe = p + normal * 0.001  # just above the face: inside another box means covered
        for other in others:
            ok &= ~_inside(other, probe)
    return ok


def model_pick(pose: np.ndarray, boxes: Sequence[Box]) -> tuple[np.ndarray, np.ndarray] | None:
    """(point, normal) in the pose's frame (the bin's) of the best pick on the model posed at
    ``pose`` (4 x 4), or None where no upward face takes the cup."""
    rot, origin = pose[:3, :3], pose[:3, 3]
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    min_up = math.cos(math.radians(MAX_TILT_DEG))
    for k, box in enumerate(boxes):
        others = [b for j, b in enumerate(boxes) if j != k]
        for sign in (1.0, -1.0):
            points, normal = _face_points(box, sign)
            up = rot @ normal
            if up[2] < min_up:
                continue
            points = points[_seals(box, others, points, normal)]
            if not len(points):
                continue
            # the lever of the weight about the cup's axis: the distance off the axis
            off = points - points @ np.outer(normal, normal)
            lever = np.linalg.norm(off, axis=1)
            i = int(np.argmin(lever))
            if best is None or lever[i] < best[0]:
                best = (float(lever[i]), rot @ points[i] + origin, up)
    return None if best is None else (best[1], best[2])
