"""Depth images to 3-D points and back, in the camera's optical frame or the map frame.

Everything the scene perception builds (table planes, voxels, object positions) starts from
these helpers, so they are vectorised numpy and follow the robot interface's conventions only:
``CameraFrame.depth`` is metres along the optical axis (NaN: no return), the optical frame has
z forward, x right, y down, and ``CameraFrame.pose`` maps it into the map frame.
"""

from __future__ import annotations

import numpy as np

from top_app.robot.types import CameraFrame, CameraInfo


def _pixel_grid(info: CameraInfo, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel centres (u, v) of every ``stride``-th column and row."""
    us = np.arange(0, info.width, stride, dtype=np.float64)
    vs = np.arange(0, info.height, stride, dtype=np.float64)
    return np.meshgrid(us, vs)


def _valid(frame: CameraFrame, mask: np.ndarray | None, stride: int) -> np.ndarray:
    """Pixels (strided) with a finite depth inside the sensor range and inside ``mask``."""
    if frame.depth is None:
        raise ValueError("this camera frame has no depth image")
    if stride < 1:
        raise ValueError(f"stride must be >= 1, got {stride}")
    z = frame.depth[::stride, ::stride]
    ok = np.isfinite(z) & (z > 0)
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != frame.depth.shape:
            raise ValueError(f"mask shape {mask.shape} != depth shape {frame.depth.shape}")
        ok &= mask[::stride, ::stride]
    return ok


def points_in_camera(
    frame: CameraFrame, mask: np.ndarray | None = None, stride: int = 1
) -> np.ndarray:
    """(N, 3) points in the optical frame for the pixels with depth (and inside ``mask``).

    ``stride`` keeps every stride-th row and column: a cheap, even subsampling that RANSAC and
    voxelisation do not need to be any denser for.
    """
    ok = _valid(frame, mask, stride)
    u, v = _pixel_grid(frame.info, stride)
    z = frame.depth[::stride, ::stride][ok].astype(np.float64)
    info = frame.info
    x = (u[ok] - info.cx) / info.fx * z
    y = (v[ok] - info.cy) / info.fy * z
    return np.column_stack([x, y, z])


def pixels_of_points(
    frame: CameraFrame, mask: np.ndarray | None = None, stride: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Integer (row, column) of each point :func:`points_in_camera` returns, in the same order."""
    ok = _valid(frame, mask, stride)
    rows, cols = np.nonzero(ok)
    return rows * stride, cols * stride


def depth_to_points(
    frame: CameraFrame, mask: np.ndarray | None = None, stride: int = 1
) -> np.ndarray:
    """(N, 3) points in the map frame for the pixels with depth (NaN pixels are skipped)."""
    return camera_to_map(points_in_camera(frame, mask, stride), frame)


def camera_to_map(points_cam: np.ndarray, frame: CameraFrame) -> np.ndarray:
    """Optical-frame points (N, 3) into the map frame through the camera pose."""
    return frame.pose.transform_points(np.asarray(points_cam, dtype=np.float64).reshape(-1, 3))


def organised_points(frame: CameraFrame, stride: int = 1) -> np.ndarray:
    """(H', W', 3) optical-frame points on the strided pixel grid, NaN where depth is missing:
    the image layout kept, for neighbourhood operations such as normals."""
    if frame.depth is None:
        raise ValueError("this camera frame has no depth image")
    u, v = _pixel_grid(frame.info, stride)
    z = frame.depth[::stride, ::stride].astype(np.float64)
    z = np.where(np.isfinite(z) & (z > 0), z, np.nan)
    info = frame.info
    return np.stack([(u - info.cx) / info.fx * z, (v - info.cy) / info.fy * z, z], axis=-1)


def surface_normals(frame: CameraFrame, stride: int = 1, reach: int = 4) -> np.ndarray:
    """(H', W', 3) unit surface normals in the map frame on the strided grid (NaN at holes and
    image borders), from central differences ``reach`` grid cells wide, facing the camera.

    A wide reach averages the sensor's depth noise and quantisation over a longer baseline; it
    is meant to tell a table top from the table's front face, not to measure fine shape.
    """
    p = organised_points(frame, stride)
    n = np.full(p.shape, np.nan)
    k = reach
    if min(p.shape[0], p.shape[1]) <= 2 * k:
        return n
    du = p[k:-k, 2 * k :] - p[k:-k, : -2 * k]
    dv = p[2 * k :, k:-k] - p[: -2 * k, k:-k]
    c = np.cross(du, dv)
    with np.errstate(invalid="ignore"):
        c /= np.linalg.norm(c, axis=-1, keepdims=True)
        flip = np.einsum("ijk,ijk->ij", c, p[k:-k, k:-k]) > 0  # must face the camera (z < 0 side)
    c[flip] *= -1
    n[k:-k, k:-k] = c
    r = frame.pose.rotation.as_matrix()
    return n @ r.T


def map_to_camera(points_map: np.ndarray, frame: CameraFrame) -> np.ndarray:
    """Map-frame points (N, 3) into the camera's optical frame."""
    r = frame.pose.rotation.as_matrix()
    pts = np.asarray(points_map, dtype=np.float64).reshape(-1, 3)
    return (pts - frame.pose.position) @ r


def project(
    points_map: np.ndarray, frame: CameraFrame
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel coordinates (u, v) and optical depth z of map-frame points.

    u is the column and v the row, as floats; points behind the camera (z <= 0) get NaN pixel
    coordinates so callers cannot mistake them for visible ones.
    """
    cam = map_to_camera(points_map, frame)
    z = cam[:, 2]
    info = frame.info
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(z > 0, info.fx * cam[:, 0] / z + info.cx, np.nan)
        v = np.where(z > 0, info.fy * cam[:, 1] / z + info.cy, np.nan)
    return u, v, z


def in_image(u: np.ndarray, v: np.ndarray, info: CameraInfo) -> np.ndarray:
    """Which projected pixels fall inside the image (NaN counts as outside)."""
    with np.errstate(invalid="ignore"):
        return (u >= 0) & (u <= info.width - 1) & (v >= 0) & (v <= info.height - 1)
