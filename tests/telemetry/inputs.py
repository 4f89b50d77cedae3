"""Synthetic inputs for the telemetry tests, built from the project's own types (no simulator),
and helpers that read a recording back with ``rr.chunk.RrdReader``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

from top_app.engine import CBState, StateMachine
from top_app.perception.detector.infer import Detection
from top_app.perception.localize import ObjectEstimate
from top_app.perception.obstacles import VoxelMap
from top_app.perception.table_plane import TablePlane, plane_frame
from top_app.robot.types import CameraFrame, CameraInfo, Pose

#: the Xtion-like head camera at the simulator's default resolution
HEAD_INFO = CameraInfo(640, 480, 537.5, 536.6, 320.0, 244.6, near=0.2, far=5.0)
_BASELINE = 0.075
_V, _U = np.mgrid[0:480, 0:640]
# a floor and a table seen from above and in front: depth grows towards the image top
_Z = 0.8 + 1.5 * (1.0 - _V / 480.0) ** 1.5
_TABLE = (_U > 180) & (_U < 470) & (_V > 200) & (_V < 420)
_Z[_TABLE] -= 0.25
_CARD = (_U > 300) & (_U < 360) & (_V > 280) & (_V < 320)


def depth_like_sensor(rng: np.random.Generator) -> np.ndarray:
    """Depth with the simulator's noise model: axial noise growing with distance squared,
    disparity rounded to 1/8 pixel, a few dropped pixels (NaN)."""
    sigma = 0.0012 + 0.0019 * (_Z - 0.4) ** 2
    z = _Z + rng.standard_normal(_Z.shape) * sigma
    fb = HEAD_INFO.fx * _BASELINE
    z = fb / (np.round(fb / z * 8.0) / 8.0)
    z[rng.random(z.shape) < 0.02] = np.nan
    return z.astype(np.float32)


def rgb_like_render(rng: np.random.Generator, shift: int = 0) -> np.ndarray:
    """A rendered-looking scene: shaded floor, a table, a card on it, mild noise."""
    img = np.empty((480, 640, 3), dtype=np.int16)
    img[..., 0] = 90 + _V // 8
    img[..., 1] = 80 + _V // 10
    img[..., 2] = 70 + _U // 16
    img[_TABLE] = (150, 110, 70)
    card = np.roll(_CARD, shift, axis=1)
    img[card] = (240, 240, 250)
    img += rng.integers(-2, 3, img.shape, dtype=np.int16)
    return np.clip(img, 0, 255).astype(np.uint8)


def camera_frame(rng: np.random.Generator, stamp: float = 0.0, shift: int = 0) -> CameraFrame:
    pose = Pose(np.array([0.3, 0.0, 1.1]), np.array([-0.65, 0.65, -0.27, 0.27]))
    return CameraFrame(rgb_like_render(rng, shift), depth_like_sensor(rng), HEAD_INFO, pose, stamp)


def detections(shift: int = 0) -> list[Detection]:
    """A card lying on a box, best first, with full-resolution masks."""
    card = np.roll(_CARD, shift, axis=1)
    box = (_U > 280) & (_U < 400) & (_V > 260) & (_V < 340)
    return [
        Detection("card", 0.93, (300.0 + shift, 280.0, 360.0 + shift, 320.0), card),
        Detection("box", 0.71, (280.0, 260.0, 400.0, 340.0), box),
    ]


def table() -> TablePlane:
    normal = np.array([0.0, 0.0, 1.0])
    frame = plane_frame(normal, np.array([1.2, 0.0, 0.72]))
    hull = np.array([[-0.4, -0.3], [0.4, -0.3], [0.4, 0.3], [-0.4, 0.3]])
    return TablePlane(normal, 0.72, frame, np.array([0.8, 0.6]), hull, 5000, 0.002)


def voxels() -> VoxelMap:
    rng = np.random.default_rng(3)
    return VoxelMap.from_points(rng.uniform([1.0, -0.2, 0.75], [1.2, 0.0, 0.9], (2000, 3)))


def estimate() -> ObjectEstimate:
    return ObjectEstimate(
        "card", np.array([1.2, 0.05, 0.7208]), np.array([0.0, 0.0, 1.0]), 0.3,
        (0.0856, 0.054), 420, "depth", 0.93,
    )  # fmt: skip


def machine() -> StateMachine:
    """A two-level machine like the mission's: a task machine nested in the mission."""
    task = StateMachine(["done", "failed"], name="TOP")
    task.add("FIND_OBJECT", CBState(lambda ud: "found", outcomes=["found"]), {"found": "PICK"})
    task.add("PICK", CBState(lambda ud: "ok", outcomes=["ok"]), {"ok": "done"})
    mission = StateMachine(["succeeded", "aborted"], name="MISSION")
    mission.add("TASK", task, {"done": "succeeded", "failed": "aborted"})
    return mission


# -- reading a recording back ----------------------------------------------------------------


def entity_paths(path: Path) -> set[str]:
    """Every entity with data in the recording, without the leading slash."""
    schema = rr.chunk.RrdReader(path).store().schema()
    return {c.entity_path.lstrip("/") for c in schema.component_columns()}


def has_entity(paths: set[str], entity: str) -> bool:
    """``entity`` holds data itself or has a descendant that does."""
    return entity in paths or any(p.startswith(entity + "/") for p in paths)


def chunks(path: Path, entity: str) -> list[Any]:
    return [
        c for c in rr.chunk.RrdReader(path).stream().to_chunks() if c.entity_path == "/" + entity
    ]


def rows(path: Path, entity: str) -> int:
    return sum(c.num_rows for c in chunks(path, entity))


def column(path: Path, entity: str, name: str) -> list[Any]:
    """One column (a component such as ``Scalars:scalars``, or a timeline) of an entity."""
    out: list[Any] = []
    for c in chunks(path, entity):
        batch = c.to_record_batch()
        if name in batch.schema.names:
            out += batch.column(name).to_pylist()
    return out
