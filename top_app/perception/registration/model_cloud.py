"""Point clouds sampled on an object's model surface, and the part of it a camera can see.

Registration needs the model as points with outward normals. TOP's objects are boxes and
cylinders of known size (an ``ObjectType``'s ``shape`` and ``size_m``; the caller passes them,
as perception does not import the simulator's catalog), so their surfaces are sampled
analytically on a regular grid rather than from a mesh: exact, even, and with exact normals.
A union of boxes (a plate with a boss, a step) covers flat workpieces whose front and back
differ in shape.

The visible split (seed 001's front/back split) keeps only the points whose normal faces the
camera: a depth camera sees one side of an object, and registering against the whole model
would pull the fit towards faces no observed point lies on.

Model frame, as in the catalog: origin at the centre of the bounding box of the base shape,
``+z`` the front face (the one up when the body has identity rotation).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

#: default spacing of the surface samples (m): finer than the head camera's ~1.3 mm pixel
#: footprint at 0.7 m would only cost time, coarser blurs 2 mm features
SPACING_M = 0.0025


@dataclass(frozen=True)
class ModelCloud:
    """Surface samples of one object model, in its model frame.

    ``sides_differ``: whether front (``+z``) up and back up are different shapes, so a
    registration can tell them apart (a plain box cannot: its half turn about x is itself).
    """

    name: str
    points: np.ndarray  # (N, 3)
    normals: np.ndarray  # (N, 3), unit, outward
    sides_differ: bool = False

    @property
    def z_range(self) -> tuple[float, float]:
        """Lowest and highest model z: where the top lies, back up and front up."""
        return float(self.points[:, 2].min()), float(self.points[:, 2].max())


@dataclass(frozen=True)
class Box:
    """An axis-aligned box of a model: full ``size`` (x, y, z) around ``centre``."""

    size: tuple[float, float, float]
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)


def _grid(length: float, spacing: float) -> np.ndarray:
    """Cell centres along ``length`` (centred on 0), at least one."""
    n = max(1, math.ceil(length / spacing))
    return (np.arange(n) + 0.5) * (length / n) - length / 2


def _box_faces(box: Box, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Points and outward normals on the six faces of one box."""
    size = np.asarray(box.size, float)
    pts, nrm = [], []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        gu, gv = np.meshgrid(_grid(size[u], spacing), _grid(size[v], spacing))
        for sign in (1.0, -1.0):
            face = np.zeros((gu.size, 3))
            face[:, u], face[:, v] = gu.ravel(), gv.ravel()
            face[:, axis] = sign * size[axis] / 2
            normal = np.zeros(3)
            normal[axis] = sign
            pts.append(face)
            nrm.append(np.tile(normal, (len(face), 1)))
    return np.vstack(pts) + np.asarray(box.centre, float), np.vstack(nrm)


def boxes_cloud(
    name: str, boxes: Sequence[Box], spacing: float = SPACING_M, sides_differ: bool = False
) -> ModelCloud:
    """The surface of a union of boxes: each box's faces less what lies in or on another box
    (a boss's underside and the plate's top under it are inside the solid, not surface)."""
    pts, nrm = [], []
    tol = 1e-6
    for i, box in enumerate(boxes):
        p, n = _box_faces(box, spacing)
        keep = np.ones(len(p), bool)
        for j, other in enumerate(boxes):
            if j == i:
                continue
            half = np.asarray(other.size) / 2 + tol
            keep &= ~np.all(np.abs(p - np.asarray(other.centre)) <= half, axis=1)
        pts.append(p[keep])
        nrm.append(n[keep])
    return ModelCloud(name, np.vstack(pts), np.vstack(nrm), sides_differ)


def box_cloud(name: str, size: Sequence[float], spacing: float = SPACING_M) -> ModelCloud:
    """A plain box's surface: front and back alike."""
    sx, sy, sz = (float(v) for v in size)
    return boxes_cloud(name, [Box((sx, sy, sz))], spacing)


def cylinder_cloud(
    name: str, diameter: float, height: float, spacing: float = SPACING_M
) -> ModelCloud:
    """A cylinder about z: its side and both caps (rings of even arc spacing)."""
    r = diameter / 2
    n_around = max(8, math.ceil(2 * math.pi * r / spacing))
    theta = np.arange(n_around) * 2 * math.pi / n_around
    zs = _grid(height, spacing)
    t, z = np.meshgrid(theta, zs)
    side = np.column_stack([r * np.cos(t.ravel()), r * np.sin(t.ravel()), z.ravel()])
    side_n = np.column_stack([np.cos(t.ravel()), np.sin(t.ravel()), np.zeros(t.size)])
    caps, caps_n = [], []
    for radius in _grid(r, spacing) + r / 2:  # ring radii in (0, r)
        k = max(1, math.ceil(2 * math.pi * radius / spacing))
        a = np.arange(k) * 2 * math.pi / k
        ring = np.column_stack([radius * np.cos(a), radius * np.sin(a)])
        for sign in (1.0, -1.0):
            caps.append(np.column_stack([ring, np.full(k, sign * height / 2)]))
            caps_n.append(np.tile([0.0, 0.0, sign], (k, 1)))
    return ModelCloud(name, np.vstack([side, *caps]), np.vstack([side_n, *caps_n]))


def model_of(
    name: str,
    shape: Literal["box", "cylinder"],
    size_m: Sequence[float],
    spacing: float = SPACING_M,
) -> ModelCloud:
    """The model cloud of a catalog object from its ``shape`` and ``size_m`` (full extents
    along x, y, z; a cylinder's diameter is x), e.g. ``model_of(t.name, t.shape, t.size_m)``."""
    x, y, z = (float(v) for v in size_m)
    if shape == "cylinder":
        return cylinder_cloud(name, x, z, spacing)
    if shape != "box":
        raise ValueError(f"no model cloud for shape {shape!r}")
    return box_cloud(name, (x, y, z), spacing)


def visible(model: ModelCloud, towards_camera: np.ndarray, min_cos: float = 0.1) -> ModelCloud:
    """The points whose normal faces ``towards_camera`` (a direction in the model frame, from
    the object to the camera) by more than ``min_cos``: grazing faces return few depth points.

    Self-occlusion is not modelled: right for convex shapes, slightly generous for a boss
    hiding a strip of the plate behind it.
    """
    d = np.asarray(towards_camera, float)
    d = d / np.linalg.norm(d)
    keep = model.normals @ d > min_cos
    return ModelCloud(model.name, model.points[keep], model.normals[keep], model.sides_differ)
