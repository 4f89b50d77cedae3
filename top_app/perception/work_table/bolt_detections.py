"""Bolts on the work table from the bolt detector's boxes (seed 002, section 3.3, its CNN way).

Seed 002's YOLO finds each bolt and each bolt's head; the position is the head's box centre
and the angle the direction from the head's box centre to the bolt's box centre. Here
TinyTOP trained on work-table renders (``models/detector_bolts/``, classes ``bolt`` and
``bolt_head``) gives those boxes on a hand-camera frame, and this turns them into the same
:class:`BoltOnTable` records the classical method (``bolts.bolt_on_table``) gives, so the robot
can use either. A bolt box holding no head's centre or two (bolts lying across or beside each
other: the seed's hard case), or whose size on the table, or head-to-centre distance, is far
from one bolt's, is not one bolt and is counted as refused, never guessed at.

Only the camera frame and the detector's output are used: no simulator truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from top_app.perception.detector.infer import Detection
from top_app.perception.work_table.bolts import BoltOnTable, BoltPose
from top_app.perception.work_table.on_table import pixel_to_table
from top_app.robot.types import CameraFrame

BOLT, HEAD = "bolt", "bolt_head"
#: a head's centre counts as inside a bolt box this far (px) outside its edges too
GROW_PX = 1.5
#: the bolt box's diagonal on the table, over the bolt's length: one bolt is 1.05 to 1.35
#: (its length and its head's width, at any turn); two end to end, or a box cut short, not
DIAGONAL_SHARE = (0.8, 1.6)
#: the head-to-centre distance on the table, over the one a bolt has (half its length less
#: half the head's height): a box centre pulled off by a neighbour falls outside
CENTRE_SHARE = (0.55, 1.5)
#: the axis from the frame: the bolt box grown by this (px) holds the bolt and a table border
AXIS_PAD_PX = 3
#: a pixel is the bolt's where some channel is this far from the border's median colour, or
#: further than the border's own spread allows (its 95th percentile, times AXIS_SPREAD)
AXIS_MIN_DIFF, AXIS_SPREAD = 25.0, 1.5
#: the frame's axis is used only within this of the two centres' direction (degrees): off by
#: more, a neighbour or a shadow is in the box, and the centres' direction stands
AXIS_AGREE_DEG = 35.0


@dataclass(frozen=True)
class BoltFinding:
    """What a frame's detections came to: the single bolts, and the bolt boxes refused."""

    bolts: tuple[BoltOnTable, ...]
    refused: int


def _inside(point: tuple[float, float], box: tuple[float, float, float, float]) -> bool:
    x, y = point
    return box[0] - GROW_PX <= x <= box[2] + GROW_PX and box[1] - GROW_PX <= y <= box[3] + GROW_PX


def _shank_width_px(bolt: Detection, head: Detection, length_px: float) -> float:
    """The bolt's mean width as its mask shows it, the head's box left out (px)."""
    x0, y0, x1, y1 = (round(v) for v in head.box)
    mask = bolt.mask.copy()
    mask[max(y0, 0) : max(y1, 0), max(x0, 0) : max(x1, 0)] = False
    return float(mask.sum()) / max(length_px, 1.0)


def frame_axis(rgb: np.ndarray, bolt: Detection, head: Detection) -> tuple[float, float] | None:
    """The bolt's axis in the image (a unit vector from head towards shank), from the frame's
    own pixels in its box: the pixels unlike the box's border (the table around the bolt),
    their largest connected part, its second moments. The two boxes' centres are 7 px apart
    at the scan's height, so a box a pixel off turns their direction by 8 degrees; the
    bolt's whole silhouette fixes its axis better. None where no clear axis is there."""
    h, w = rgb.shape[:2]
    x0, y0 = (max(int(v) - AXIS_PAD_PX, 0) for v in bolt.box[:2])
    x1 = min(math.ceil(bolt.box[2]) + AXIS_PAD_PX, w)
    y1 = min(math.ceil(bolt.box[3]) + AXIS_PAD_PX, h)
    if x1 - x0 < 4 or y1 - y0 < 4:
        return None
    crop = rgb[y0:y1, x0:x1, :3].astype(np.float32)
    border = np.concatenate([crop[0], crop[-1], crop[:, 0], crop[:, -1]])
    background = np.median(border, axis=0)
    spread = float(np.percentile(np.abs(border - background).max(axis=1), 95))
    fg = np.abs(crop - background).max(axis=2) > max(AXIS_MIN_DIFF, AXIS_SPREAD * spread)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(fg.astype(np.uint8), connectivity=8)
    if n < 2:
        return None
    biggest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    ys, xs = np.nonzero(labels == biggest)
    if len(xs) < 8:
        return None
    pts = np.stack([xs, ys], axis=1).astype(float)
    centred = pts - pts.mean(axis=0)
    values, vectors = np.linalg.eigh(centred.T @ centred / len(pts))
    if values[1] < 2.0 * max(values[0], 1e-9):
        return None  # a blob, not a rod
    axis = vectors[:, 1]
    towards = np.subtract(bolt.centre, head.centre)
    if np.dot(axis, towards) < 0:
        axis = -axis
    cos = float(np.dot(axis, towards)) / max(float(np.linalg.norm(towards)), 1e-9)
    if cos < math.cos(math.radians(AXIS_AGREE_DEG)):
        return None
    return float(axis[0]), float(axis[1])


def one_bolt(
    frame: CameraFrame,
    bolt: Detection,
    head: Detection,
    table_z: float,
    length_m: float,
    head_h_m: float,
    axis_height_m: float,
    axis_px: tuple[float, float] | None = None,
) -> BoltOnTable | None:
    """The bolt a bolt box and its one head show, or None where its size on the table is
    not one bolt's. Both centres are cut with the plane of a lying bolt's axis
    (``table_z + axis_height_m``): a bolt's middle is that high, not on the table. The angle
    is seed 002's, head centre to bolt centre, unless ``axis_px`` gives the image axis."""
    x0, y0, x1, y1 = bolt.box
    uv = np.array([head.centre, bolt.centre, (x0, y0), (x1, y1)])
    points = pixel_to_table(frame, uv, table_z + axis_height_m)[:, :2]
    if not np.isfinite(points).all():
        return None
    head_xy, centre_xy, corner_a, corner_b = points
    along = centre_xy - head_xy
    gap = float(np.linalg.norm(along))
    expected_gap = length_m / 2 - head_h_m / 2
    diagonal = float(np.linalg.norm(corner_b - corner_a))
    if not (CENTRE_SHARE[0] * expected_gap <= gap <= CENTRE_SHARE[1] * expected_gap):
        return None
    if not (DIAGONAL_SHARE[0] * length_m <= diagonal <= DIAGONAL_SHARE[1] * length_m):
        return None
    if axis_px is not None:  # the frame's axis from the head's centre, on the same plane
        ahead = np.add(head.centre, np.multiply(axis_px, 5.0))
        aimed = pixel_to_table(frame, np.array([ahead]), table_z + axis_height_m)[0, :2]
        if np.isfinite(aimed).all():
            along = aimed - head_xy
    du, dv = bolt.centre[0] - head.centre[0], bolt.centre[1] - head.centre[1]
    length_px = 2 * math.hypot(du, dv) * length_m / max(2 * expected_gap, 1e-9)
    au, av = axis_px if axis_px is not None else (du, dv)
    hx0, hy0, hx1, hy1 = head.box
    pose = BoltPose(
        bolt.centre,
        head.centre,
        math.atan2(-av, au),
        length_px,
        float(min(hx1 - hx0, hy1 - hy0)),
        _shank_width_px(bolt, head, length_px),
    )
    yaw = math.atan2(along[1], along[0])
    seen = 2 * gap + head_h_m  # head's top to the shank's tip, from the two centres
    return BoltOnTable((float(head_xy[0]), float(head_xy[1])), yaw, seen, pose)


def bolts_from_detections(
    frame: CameraFrame,
    detections: list[Detection],
    table_z: float,
    length_m: float,
    head_h_m: float,
    axis_height_m: float,
    threshold: float = 0.5,
    refine_axis: bool = True,
) -> BoltFinding:
    """Each bolt box (score at least ``threshold``) holding exactly one head's centre as one
    bolt lying on the table (map frame); the rest refused (see the module's notes). With
    ``refine_axis`` the angle is the bolt's silhouette axis in the frame (:func:`frame_axis`)
    where it has one agreeing with the centres, else seed 002's centre-to-centre angle."""
    bolts = [d for d in detections if d.label == BOLT and d.score >= threshold]
    heads = [d for d in detections if d.label == HEAD and d.score >= threshold]
    found: list[BoltOnTable] = []
    refused = 0
    for bolt in bolts:
        inside = [h for h in heads if _inside(h.centre, bolt.box)]
        single = None
        if len(inside) == 1:
            axis = frame_axis(frame.rgb, bolt, inside[0]) if refine_axis else None
            single = one_bolt(frame, bolt, inside[0], table_z, length_m, head_h_m,
                              axis_height_m, axis)  # fmt: skip
        if single is None:
            refused += 1
        else:
            found.append(single)
    return BoltFinding(tuple(found), refused)
