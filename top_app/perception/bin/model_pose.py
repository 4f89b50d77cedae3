"""Each object's pose in the bin from its model (seed 001's CAD-based pose estimation).

The blob's top face gives a yaw, but a gelatin box's 85 x 73 mm top is nearly square (its
long side came out a quarter turn off) and a top cut by a neighbour or the near wall's shadow
misleads the rectangle. The object's own points, cut from the bin's cloud by its region,
registered against a cloud sampled from its model (``top_app.perception.registration``:
the visible faces only, hypotheses from the top face, ICP by small-gicp), give its centre and
yaw from everything the camera saw of it, sides included. A fit the mismatch filter rejects
(too few points near the model: another class, or an object half hidden) is not used: the
top face's rectangle stays, and the reason is kept for the log.

The object models are the robot's own object knowledge (``perception.localize``: the
classes' footprints and thicknesses), the class the detector's (``detector_split``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cache

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.bin.blobs import Blob
from top_app.perception.bin.height_map import HeightMap
from top_app.perception.bin.pick_points import PickPoint
from top_app.perception.localize import FOOTPRINT, THICKNESS
from top_app.perception.pointcloud import depth_to_points
from top_app.perception.registration import ModelCloud, accept, model_of, register
from top_app.perception.registration.hypotheses import pose, tilt_to
from top_app.perception.registration.model_cloud import Box
from top_app.perception.registration.workpiece import WORKPIECE_BOXES, workpiece_cloud
from top_app.robot.types import CameraFrame

#: a resting face is tried where its sides are within this of the blob's top face's
FACE_MATCH = 0.3
#: a face whose shorter side is this close to its longer is tried turned a quarter too
NEAR_SQUARE = 0.8
#: the winning fit must beat every fit that ends turned otherwise by this much fitness: a
#: gelatin box's near-square top fit a quarter turn off at 0.86 (random bin try 8), and the
#: box so modelled on the cup stood in the pile's voxels
DECISIVE = 0.03
OTHERWISE_DEG = 10.0
MIN_POINTS = 40
FLOOR_M = 0.002  # points this near the floor are the floor
#: a share of the visible model the points must cover: lower than the registration's default,
#: as in a pile a neighbour hides part of every face the camera faces (a box standing on its
#: side fit at 0.99 and 1.3 mm with 37 % of its visible faces seen)
MIN_COVERAGE = 0.3
#: the rotations that turn a box's x, y or z axis up (which face it rests on), each with the
#: extra turn that lays its longer in-plane side along the blob's angle
RESTING = (
    ("z up", Rotation.identity(), (0, 1), 0.0),
    ("y up", Rotation.from_rotvec([-math.pi / 2, 0.0, 0.0]), (0, 2), 0.0),
    ("x up", Rotation.from_rotvec([0.0, -math.pi / 2, 0.0]), (1, 2), -math.pi / 2),
)
#: a flat part whose front and back differ (seed 001's workpiece: a boss on its front, off
#: its centre) rests on either large face, and is not the same turned a half turn
FLAT_SIDES = (
    ("front up", Rotation.identity(), (0, 1), 0.0),
    ("back up", Rotation.from_rotvec([math.pi, 0.0, 0.0]), (0, 1), 0.0),
)
#: the classes whose model is no plain box: its cloud, its resting faces, its boxes
SHAPED = {"workpiece": (workpiece_cloud, FLAT_SIDES, WORKPIECE_BOXES)}


def shaped_boxes(label: str) -> tuple[Box, ...] | None:
    """The boxes of a class whose model is made of several (None for a plain box)."""
    return SHAPED[label][2] if label in SHAPED else None


@dataclass(frozen=True)
class ModelPose:
    """An object's registered pose in the bin's frame (m, rad), or why there is none."""

    label: str
    accepted: bool
    reason: str
    #: (x, y) of the model's centre; not accepted, the masked instance's outline's centre
    centre: np.ndarray | None = None
    yaw: float = 0.0  # the longer side of its top face, from the bin's x, in (-pi/2, pi/2]
    face_m: tuple[float, float] | None = None  # that face's sides, longer first
    top_m: float = 0.0
    height_m: float = 0.0  # its extent from that face down (what the cup will carry below it)
    fitness: float = 0.0
    front_up: bool | None = None  # for a part whose sides differ: its front (+z) faces up
    pose: np.ndarray | None = None  # the registered model's pose (4 x 4), the bin's frame

    def summary(self) -> dict:
        out: dict = {"class": self.label, "accepted": self.accepted, "reason": self.reason}
        if self.accepted and self.centre is not None:
            out |= {
                "centre": [round(float(v), 4) for v in self.centre],
                "yaw_deg": round(math.degrees(self.yaw), 1),
                "fitness": round(self.fitness, 3),
            }
            if self.front_up is not None:
                out["front_up"] = self.front_up
        return out


def size_of(label: str) -> tuple[float, float, float] | None:
    """The box-shaped class's full extents (length, width, thickness), None for others."""
    if label not in FOOTPRINT or label not in THICKNESS:
        return None
    return (*FOOTPRINT[label], THICKNESS[label])


@cache
def _model(label: str) -> ModelCloud | None:
    if label in SHAPED:
        return SHAPED[label][0]()
    size = size_of(label)
    return None if size is None else model_of(label, "box", size)


class BinCloud:
    """The frame's points in the bin's frame with the height map's cell each falls in."""

    def __init__(self, frame: CameraFrame, heights: HeightMap) -> None:
        view = heights.view
        self.local = view.local(depth_to_points(frame))
        self.rows, self.cols, self.inside = heights.cells(self.local)
        self.camera = view.local(frame.pose.position[None])[0]

    def of(self, labels: np.ndarray, label: int) -> np.ndarray:
        """The points on the region ``label``."""
        return self.local[self.inside & (labels[self.rows, self.cols] == label)]

    def under(self, frame: CameraFrame, mask: np.ndarray, heights: HeightMap) -> np.ndarray:
        """The points under an instance's image mask, inside the bin and above its floor
        (seed 001 cuts an object's cloud from the bin's by its mask)."""
        local = heights.view.local(depth_to_points(frame, mask=mask))
        half = np.asarray(heights.view.inner[:2]) / 2
        keep = (np.abs(local[:, :2]) < half).all(axis=1) & (local[:, 2] > FLOOR_M)
        return local[keep]


def _hypotheses(
    blob: Blob, size: tuple[float, float, float], top: PickPoint | None, label: str = ""
) -> list[np.ndarray]:
    """Initial poses: each resting face that matches the blob's top face, its longer side
    along the blob's angle, and across it where the face is near square, tilted as the top
    is at its pick point (a box leaning on another). (A box is the same turned a half turn
    about its up axis: no hypothesis for that.)"""
    face = blob.face_m or (blob.major_m, blob.minor_m)
    normal, z = np.array([0.0, 0.0, 1.0]), blob.top_m
    if top is not None and top.normal[2] > 0.5:
        # the top's plane through the pick point, met over the blob's centroid
        normal = top.normal / np.linalg.norm(top.normal)
        z = top.z - float(normal[:2] @ (blob.centroid - top.xy)) / float(normal[2])
    tilt = tilt_to(normal)
    out = []
    shaped = label in SHAPED
    for _, rest, (a, b), extra in SHAPED[label][1] if shaped else RESTING:
        sides = sorted((size[a], size[b]), reverse=True)
        # a shaped part's outline is its mask's, which bleeds into its neighbours: no match
        # of sides asked, and every quarter turn tried
        if not shaped and any(
            abs(s - f) > FACE_MATCH * s for s, f in zip(sides, face, strict=True)
        ):
            continue
        up = next(i for i in range(3) if i not in (a, b))
        centre = np.array([*blob.centroid, z]) - normal * size[up] / 2
        turns = [0.0, math.pi / 2] if sides[1] >= NEAR_SQUARE * sides[0] or shaped else [0.0]
        if shaped:  # not the same turned a half turn
            turns += [t + math.pi for t in turns]
        for turn in turns:
            r = tilt * Rotation.from_rotvec([0.0, 0.0, blob.angle + extra + turn]) * rest
            out.append(pose(r, centre))
    return out


def _face_of(t: np.ndarray, size: tuple[float, float, float]) -> tuple[float, tuple, float, float]:
    """(yaw of the longer side of the face turned up, its sides, the top's height, the
    object's extent below it)."""
    r = t[:3, :3]
    up = int(np.argmax(np.abs(r[2])))
    a, b = (i for i in range(3) if i != up)
    long_axis, short_axis = (a, b) if size[a] >= size[b] else (b, a)
    d = r[:, long_axis]
    yaw = math.atan2(float(d[1]), float(d[0]))
    yaw = (yaw + math.pi / 2) % math.pi - math.pi / 2
    return yaw, (size[long_axis], size[short_axis]), float(t[2, 3] + size[up] / 2), size[up]


def footprint_blob(blob: Blob, points: np.ndarray) -> Blob:
    """``blob`` as the instance's points outline it: their smallest rectangle's centre,
    angle and sides, their top. A part whose top steps (the workpiece's boss over its plate)
    spans two slices: the region the detector's centre fell on is the boss alone."""
    (cx, cy), (w, h), angle = cv2.minAreaRect(points[:, :2].astype(np.float32))
    theta = math.radians(angle) + (0.0 if w >= h else math.pi / 2)
    face = (max(w, h), min(w, h))
    top = float(np.percentile(points[:, 2], 98))
    return replace(
        blob, centroid=np.array([cx, cy]), angle=theta, major_m=face[0], minor_m=face[1],
        face_m=face, top_m=top,
    )  # fmt: skip


def model_pose(
    cloud: BinCloud,
    labels: np.ndarray,
    blob: Blob,
    label: str,
    top: PickPoint | None = None,
    observed: np.ndarray | None = None,
) -> ModelPose:
    """The registered pose of ``blob`` as an object of class ``label``; ``top`` its best
    pick point (where the top's tilt is read); ``observed`` its points where they are not the
    region's (under the detector's mask: :meth:`BinCloud.under`), its outline then theirs."""
    model, size = _model(label), size_of(label)
    if model is None or size is None:
        return ModelPose(label, False, f"no box model of class {label!r}")
    footprint = None  # the instance's outline's centre, where its mask gave one
    if observed is not None and len(observed) >= MIN_POINTS:
        blob = footprint_blob(blob, observed)
        footprint = blob.centroid.copy()

    def rejected(why: str, fitness: float = 0.0) -> ModelPose:
        """Not registered; a masked instance keeps its outline's centre: the pick is put
        near it, and its seal load weighed from it (a workpiece held by the far side of its
        boss peeled off on every lift: random bin_d try 1)."""
        return ModelPose(label, False, why, centre=footprint, fitness=fitness)

    if observed is None or footprint is None:
        observed = cloud.of(labels, blob.label)
    if len(observed) < MIN_POINTS:
        return rejected(f"{len(observed)} points on it")
    starts = _hypotheses(blob, size, top, label)
    if not starts:
        return rejected(f"its top {blob.face_m} matches no face of a {label}")
    towards = cloud.camera - np.array([*blob.centroid, blob.top_m])
    reg = register(observed, model, starts, towards / np.linalg.norm(towards))
    verdict = accept(reg, min_coverage=MIN_COVERAGE)
    if not verdict.accepted:
        return rejected(verdict.reason, reg.fitness)
    yaw, face, top, height = _face_of(reg.pose, size)
    for trial in reg.trials:
        other = _face_of(trial.pose, size)[0]
        turned = abs(math.degrees(math.remainder(other - yaw, math.pi))) > OTHERWISE_DEG
        if turned and trial.fitness > reg.fitness - DECISIVE:
            why = (f"ambiguous: fits at {math.degrees(yaw):.0f} and {math.degrees(other):.0f} "
                   f"degrees ({reg.fitness:.2f}, {trial.fitness:.2f})")  # fmt: skip
            return rejected(why, reg.fitness)
    centre = reg.pose[:2, 3].copy()
    front_up = bool(reg.pose[2, 2] > 0) if model.sides_differ else None
    return ModelPose(
        label, True, "ok", centre, yaw, face, top, height, reg.fitness, front_up, reg.pose
    )
