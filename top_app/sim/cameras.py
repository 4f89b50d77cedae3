"""Rendering the robot's cameras, and the depth sensor's imperfections.

Images are rendered with pybullet's TinyRenderer from the camera's optical frame (z forward,
x right, y down) with pinhole intrinsics, principal point included. Depth realism, switchable
off, follows what Xtion-class structured-light sensors do: no depth outside 0.2-5 m, axial noise
growing with the square of distance (Nguyen et al., 2012), disparity quantisation in 1/8 pixel
steps, lost pixels at depth edges, and no return from shiny surfaces such as coins. Bare steel
parts (nuts, bolts: facets, threads, bores) are worse: most of their pixels return nothing
and many of the rest a wrong depth, the sensor's light reaching it over a second reflection
and so too far (what seeds 000 and 002 show of piled shiny parts).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.robot.types import CameraInfo

#: Xtion-like head camera at 640x480 (public HSR simulation values) and its baseline
HEAD_CAMERA = CameraInfo(640, 480, 537.5, 536.6, 320.0, 244.6, near=0.2, far=5.0)
HEAD_BASELINE_M = 0.075
#: palm camera: wide angle, close range
HAND_CAMERA = CameraInfo(320, 240, 210.0, 210.0, 160.0, 120.0, near=0.01, far=2.0)
_OPT_TO_GL = np.diag([1.0, -1.0, -1.0, 1.0])


def view_matrix(position: np.ndarray, quaternion: np.ndarray) -> list[float]:
    """pybullet view matrix (column-major) of an optical frame given in the world."""
    world_opt = np.eye(4)
    world_opt[:3, :3] = Rotation.from_quat(quaternion).as_matrix()
    world_opt[:3, 3] = position
    view = np.linalg.inv(world_opt @ _OPT_TO_GL)
    return view.T.reshape(-1).tolist()


def projection_matrix(info: CameraInfo, near: float = 0.05, far: float = 8.0) -> list[float]:
    """OpenGL projection (column-major) matching the intrinsics, principal point included.

    Intrinsics follow OpenCV: pixel (col, row) has its centre at (u, v) = (col, row). OpenGL
    puts pixel edges at integers, so the principal point moves by half a pixel here.
    """
    w, h = info.width, info.height
    cx, cy = info.cx + 0.5, info.cy + 0.5
    proj = np.array(
        [
            [2 * info.fx / w, 0.0, 1 - 2 * cx / w, 0.0],
            [0.0, 2 * info.fy / h, 2 * cy / h - 1, 0.0],
            [0.0, 0.0, -(far + near) / (far - near), -2 * far * near / (far - near)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )
    return proj.T.reshape(-1).tolist()


@dataclass(frozen=True)
class DepthRealism:
    enabled: bool = True
    edge_jump_m: float = 0.04
    edge_dropout: float = 0.5
    shiny_dropout: float = 0.9
    steel_dropout: float = 0.6
    steel_wrong: float = 0.5  # of the steel pixels that return: a wrong depth
    steel_wrong_m: tuple[float, float] = (0.01, 0.08)  # how much too far (multipath)


@dataclass
class Render:
    rgb: np.ndarray  # HxWx3 uint8
    depth: np.ndarray  # HxW float32 metres, exact
    segmentation: np.ndarray | None  # body id per pixel (simulator internal)


def render(
    client: int,
    info: CameraInfo,
    position: np.ndarray,
    quaternion: np.ndarray,
    segmentation: bool = False,
    clip_near: float = 0.05,
    clip_far: float = 8.0,
) -> Render:
    flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
    _, _, rgba, buf, seg = p.getCameraImage(
        info.width,
        info.height,
        view_matrix(position, quaternion),
        projection_matrix(info, clip_near, clip_far),
        renderer=p.ER_TINY_RENDERER,
        flags=flags,
        physicsClientId=client,
    )
    rgba = np.asarray(rgba, dtype=np.uint8).reshape(info.height, info.width, 4)
    buf = np.asarray(buf, dtype=np.float32).reshape(info.height, info.width)
    depth = clip_far * clip_near / (clip_far - (clip_far - clip_near) * buf)
    seg_ids = None
    if segmentation:
        seg_ids = np.asarray(seg, dtype=np.int32).reshape(info.height, info.width) & 0xFFFFFF
    return Render(np.ascontiguousarray(rgba[..., :3]), depth.astype(np.float32), seg_ids)


def realistic_depth(
    depth: np.ndarray,
    info: CameraInfo,
    rng: np.random.Generator,
    realism: DepthRealism,
    shiny_mask: np.ndarray | None = None,
    baseline_m: float = HEAD_BASELINE_M,
    steel_mask: np.ndarray | None = None,
) -> np.ndarray:
    """What the sensor reports for an exact depth image: NaN where it returns nothing.
    ``shiny_mask``: smooth specular pixels (a coin); ``steel_mask``: bare steel parts."""
    z = depth.astype(np.float64).copy()
    valid = (z >= info.near) & (z <= info.far)
    if realism.enabled:
        sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
        z = z + rng.standard_normal(z.shape) * sigma
        focal_baseline = info.fx * baseline_m
        disparity = np.round(focal_baseline / np.maximum(z, 1e-3) * 8.0) / 8.0
        z = focal_baseline / np.maximum(disparity, 1e-6)
        jump = np.zeros_like(valid)
        dzx = np.abs(np.diff(depth, axis=1)) > realism.edge_jump_m
        dzy = np.abs(np.diff(depth, axis=0)) > realism.edge_jump_m
        jump[:, 1:] |= dzx
        jump[1:, :] |= dzy
        valid &= ~(jump & (rng.random(z.shape) < realism.edge_dropout))
        if shiny_mask is not None:
            valid &= ~(shiny_mask & (rng.random(z.shape) < realism.shiny_dropout))
        if steel_mask is not None and steel_mask.any():
            valid &= ~(steel_mask & (rng.random(z.shape) < realism.steel_dropout))
            wrong = steel_mask & valid & (rng.random(z.shape) < realism.steel_wrong)
            z = np.where(wrong, z + rng.uniform(*realism.steel_wrong_m, z.shape), z)
    out = np.where(valid, z, np.nan)
    return out.astype(np.float32)
