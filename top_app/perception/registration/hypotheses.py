"""Initial poses for the registration, from what the bin pipeline already measures.

Seed 001 finds a global alignment with FPFH features and RANSAC. TOP's objects lie flat
enough that the top face's plane (from the depth) and its in-plane direction (the blob's
top-face rectangle, ``top_app.perception.bin.top_face``) fix all but a few discrete choices:
the direction has no sign (the yaw or its half turn) and, for a workpiece whose sides differ,
front or back may be up. Those few poses, each refined by ICP, replace the feature search.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.registration.model_cloud import ModelCloud

#: the bin's and the map's up: the floor normal front and back up are told by
UP = np.array([0.0, 0.0, 1.0])


def tilt_to(normal: np.ndarray) -> Rotation:
    """The smallest rotation taking ``+z`` onto ``normal``."""
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    axis = np.cross([0.0, 0.0, 1.0], n)
    s, c = float(np.linalg.norm(axis)), float(n[2])
    if s < 1e-12:
        return Rotation.identity() if c > 0 else Rotation.from_rotvec([math.pi, 0.0, 0.0])
    return Rotation.from_rotvec(axis / s * math.atan2(s, c))


def pose(rotation: Rotation, position: np.ndarray) -> np.ndarray:
    """4x4 transform from a rotation and a position."""
    t = np.eye(4)
    t[:3, :3] = rotation.as_matrix()
    t[:3, 3] = position
    return t


def hypotheses(
    top_point: np.ndarray,
    normal: np.ndarray,
    yaw: float,
    model: ModelCloud,
    flips: bool | None = None,
) -> list[np.ndarray]:
    """Model-to-frame poses for an object lying flat: ``top_point`` on its top face's plane
    over the object's centre (the blob's centroid lifted onto that plane), ``normal`` the
    plane's normal (up, away from the floor), its long side (model x) at ``yaw`` about the
    frame's z, as the blob's angle is measured.

    In order: front up at ``yaw`` and ``yaw + pi``, then (where ``flips``; by default where
    the model's sides differ) back up at the same two yaws, the model turned a half turn
    about its x axis. The centre lies below the top by the model's extent above (front up) or
    below (back up) its origin.
    """
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    top = np.asarray(top_point, float)
    z_min, z_max = model.z_range
    if flips is None:
        flips = model.sides_differ
    tilt = tilt_to(n)
    out = []
    for flipped in (False, True) if flips else (False,):
        depth = -z_min if flipped else z_max
        flip = Rotation.from_rotvec([math.pi, 0.0, 0.0]) if flipped else Rotation.identity()
        for turn in (0.0, math.pi):
            r = tilt * Rotation.from_rotvec([0.0, 0.0, yaw + turn]) * flip
            out.append(pose(r, top - n * depth))
    return out


def front_up(pose_4x4: np.ndarray, up: np.ndarray = UP) -> bool:
    """Whether a model-to-frame pose has the model's front (``+z``) facing ``up``."""
    return float(np.asarray(pose_4x4)[:3, 2] @ np.asarray(up, float)) > 0.0
