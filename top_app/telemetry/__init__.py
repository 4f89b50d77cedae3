"""Telemetry: a run streamed to rerun (live viewer and/or .rrd file), or to nowhere.

``Recorder`` is imported lazily, so a run that uses ``NullRecorder`` never loads rerun. Entity
paths are constants here (see ``paths``) so tests and viewers need not repeat strings.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from top_app.telemetry.null import NullRecorder, Telemetry
from top_app.telemetry.paths import (
    ALL_PATHS,
    CUP_TRACE,
    ESTIMATE,
    HEAD_CAMERA,
    HEAD_CAMERA_NAME,
    HEAD_DEPTH,
    HEAD_DETECTIONS,
    HEAD_IMAGE,
    HEAD_MASKS,
    LOG,
    MACHINE_ACTIVE,
    MACHINE_STRUCTURE,
    PLAN,
    ROBOT,
    ROBOT_JOINTS,
    SUCTION_COMMANDED,
    SUCTION_PRESSURE_OK,
    SUCTION_VACUUM,
    TABLE,
    TIMELINE,
    VOXELS,
    WORLD,
)

if TYPE_CHECKING:
    from top_app.telemetry.recorder import Recorder


def __getattr__(name: str) -> Any:
    if name == "Recorder":
        from top_app.telemetry.recorder import Recorder

        return Recorder
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def open_recorder(
    app_id: str,
    *,
    path: Path | None = None,
    spawn_viewer: bool = False,
    connect: str | None = None,
    **options: Any,
) -> Telemetry:
    """A ``Recorder`` for the outputs asked for, or a ``NullRecorder`` when none is."""
    if path is None and not spawn_viewer and not connect:
        return NullRecorder(app_id)
    from top_app.telemetry.recorder import Recorder

    return Recorder(app_id, path=path, spawn_viewer=spawn_viewer, connect=connect, **options)


__all__ = [
    "ALL_PATHS",
    "CUP_TRACE",
    "ESTIMATE",
    "HEAD_CAMERA",
    "HEAD_CAMERA_NAME",
    "HEAD_DEPTH",
    "HEAD_DETECTIONS",
    "HEAD_IMAGE",
    "HEAD_MASKS",
    "LOG",
    "MACHINE_ACTIVE",
    "MACHINE_STRUCTURE",
    "PLAN",
    "ROBOT",
    "ROBOT_JOINTS",
    "SUCTION_COMMANDED",
    "SUCTION_PRESSURE_OK",
    "SUCTION_VACUUM",
    "TABLE",
    "TIMELINE",
    "VOXELS",
    "WORLD",
    "NullRecorder",
    "Recorder",
    "Telemetry",
    "open_recorder",
]
