"""Camera geometry for planning scenes: look-at poses, projection and convex silhouettes.

Why: the sampler must know, before rendering, whether an object is in view and how much of a
target an occluder will hide. Every body is convex (boxes, cylinders, spheres), so its image
silhouette is the convex hull of its projected vertices; that is exact enough to aim for a
visible fraction, and the rendered segmentation then gives the true label.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.dataset.spec import Camera, Placed

RING = 16  # vertices per cylinder cap in silhouettes


def look_at_quaternion(position: np.ndarray, target: np.ndarray, roll: float = 0.0) -> np.ndarray:
    """Optical-frame quaternion (x right, y down, z forward) looking from position at target."""
    z = np.asarray(target, float) - np.asarray(position, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rot = Rotation.from_matrix(np.stack([x, y, z], axis=1)) * Rotation.from_euler("z", roll)
    return rot.as_quat()


def to_camera(points: np.ndarray, camera: Camera) -> np.ndarray:
    """World points (N, 3) in the camera's optical frame."""
    rot = Rotation.from_quat(camera.quaternion)
    return rot.inv().apply(np.asarray(points, float) - np.asarray(camera.position))


def project(points: np.ndarray, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (N, 2) and depths (N,) of world points (pixel centres at .5)."""
    pc = to_camera(np.atleast_2d(points), camera)
    z = pc[:, 2]
    safe = np.where(z > 1e-6, z, 1e-6)
    u = camera.fx * pc[:, 0] / safe + camera.cx
    v = camera.fy * pc[:, 1] / safe + camera.cy
    return np.stack([u, v], axis=1), z


def local_vertices(shape: str, size: tuple[float, float, float]) -> np.ndarray:
    """Hull vertices of a box, cylinder or sphere in its body frame."""
    sx, sy, sz = (s / 2 for s in size)
    if shape == "box":
        corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, -1)
        return corners.T * np.array([sx, sy, sz])
    a = np.linspace(0, 2 * np.pi, RING, endpoint=False)
    ring = np.stack([np.cos(a) * sx, np.sin(a) * sy], axis=1)
    if shape == "cylinder":
        return np.vstack([np.c_[ring, np.full(RING, z)] for z in (-sz, sz)])
    layers = [(np.cos(t), np.sin(t)) for t in np.linspace(-np.pi / 2, np.pi / 2, 7)]
    return np.vstack([np.c_[ring * c, np.full(RING, s * sz)] for c, s in layers])


def body_shape(body: Placed) -> str:
    """The convex shape of a placed body: the coin is a cylinder, catalog objects are boxes."""
    if body.kind == "coin":
        return "cylinder"
    return body.shape if body.kind == "prim" else "box"


def world_vertices(body: Placed) -> np.ndarray:
    """Hull vertices of a placed body in the world."""
    local = local_vertices(body_shape(body), body.size)
    return Rotation.from_quat(body.quaternion).apply(local) + np.asarray(body.position)


def silhouette_bbox(body: Placed, camera: Camera, pad: int = 2) -> tuple[int, int, int, int] | None:
    """Integer pixel box (x0, y0, x1, y1), exclusive end, clipped to the image; None if unseen."""
    uv, z = project(world_vertices(body), camera)
    if (z < 0.05).any():
        return None
    x0, y0 = np.floor(uv.min(axis=0)).astype(int) - pad
    x1, y1 = np.ceil(uv.max(axis=0)).astype(int) + pad
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, camera.width), min(y1, camera.height)
    if x1 <= x0 or y1 <= y0:
        return None
    return int(x0), int(y0), int(x1), int(y1)


def silhouette(body: Placed, camera: Camera, roi: tuple[int, int, int, int]) -> np.ndarray:
    """Boolean mask of the body's convex silhouette inside ``roi`` (x0, y0, x1, y1)."""
    x0, y0, x1, y1 = roi
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    uv, z = project(world_vertices(body), camera)
    if (z < 0.05).any():
        return mask.astype(bool)
    pts = np.round((uv - [x0 + 0.5, y0 + 0.5]) * 16).astype(np.int32)
    hull = cv2.convexHull(pts)
    cv2.fillConvexPoly(mask, hull, 1, lineType=cv2.LINE_8, shift=4)
    return mask.astype(bool)


def predicted_visible_fraction(target: Placed, occluders: list[Placed], camera: Camera) -> float:
    """Share of the target's in-image silhouette not covered by nearer occluder silhouettes."""
    roi = silhouette_bbox(target, camera)
    if roi is None:
        return 0.0
    own = silhouette(target, camera, roi)
    total = int(own.sum())
    if total == 0:
        return 0.0
    covered = np.zeros_like(own)
    target_depth = project(np.asarray([target.position]), camera)[1][0]
    for occ in occluders:
        if project(np.asarray([occ.position]), camera)[1][0] < target_depth:
            covered |= silhouette(occ, camera, roi)
    return float((own & ~covered).sum()) / total


def in_view(point: np.ndarray, camera: Camera, margin: float = 0.04) -> bool:
    """Whether a world point projects inside the image, ``margin`` (a fraction) from its edges."""
    uv, z = project(np.asarray([point]), camera)
    u, v = uv[0]
    mx, my = margin * camera.width, margin * camera.height
    return bool(z[0] > 0.1 and mx <= u <= camera.width - mx and my <= v <= camera.height - my)
