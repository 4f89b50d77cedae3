"""What states and runners log through, and a recorder that drops everything.

A run without telemetry should cost nothing: :class:`NullRecorder` has the recorder's methods as
no-ops and this module imports neither rerun nor numpy, so choosing it never loads them.
:class:`Telemetry` is the protocol both recorders satisfy, for type hints in callers.
"""

from __future__ import annotations

from types import TracebackType
from typing import Any, Protocol, Self, runtime_checkable


@runtime_checkable
class Telemetry(Protocol):
    """The logging methods a run may call; see :class:`top_app.telemetry.Recorder`."""

    def set_time(self, sim_time_s: float) -> None: ...
    def log_robot(
        self, joint_positions: dict[str, float], base: tuple[float, float, float]
    ) -> None: ...
    def log_camera(self, name: str, frame: Any) -> None: ...
    def log_detections(self, name: str, detections: Any, frame: Any = None) -> None: ...
    def log_estimate(self, estimate: Any) -> None: ...
    def log_table(self, table: Any) -> None: ...
    def log_voxels(self, voxels: Any, size: float | None = None) -> None: ...
    def log_bin(
        self, pile: Any, segments: Any, picks: Any, labels: list[str], models: Any = None
    ) -> None: ...
    def log_table_scan(self, before: Any, after: Any, labels: Any) -> None: ...
    def log_table_regions(self, centres: Any, counts: Any, radii: Any, cost: Any) -> None: ...
    def log_table_path(self, points: Any) -> None: ...
    def log_path(self, name: str, points: Any) -> None: ...
    def log_cup(self, position: Any) -> None: ...
    def log_suction(self, commanded: bool, sucked: bool, vacuum: float) -> None: ...
    def log_machine(self, structure: Any, active_path: str | None) -> None: ...
    def log_text(self, text: str, level: str = "INFO") -> None: ...
    def flush(self) -> None: ...
    def close(self) -> None: ...


class NullRecorder:
    """A recorder that records nothing: same methods as ``Recorder``, all no-ops."""

    enabled = False

    def __init__(self, app_id: str = "top", **_: Any) -> None:
        self.app_id = app_id

    def set_time(self, sim_time_s: float) -> None:
        pass

    def log_robot(
        self, joint_positions: dict[str, float], base: tuple[float, float, float]
    ) -> None:
        pass

    def log_camera(self, name: str, frame: Any) -> None:
        pass

    def log_detections(self, name: str, detections: Any, frame: Any = None) -> None:
        pass

    def log_estimate(self, estimate: Any) -> None:
        pass

    def log_table(self, table: Any) -> None:
        pass

    def log_voxels(self, voxels: Any, size: float | None = None) -> None:
        pass

    def log_bin(
        self, pile: Any, segments: Any, picks: Any, labels: list[str], models: Any = None
    ) -> None:
        pass

    def log_table_scan(self, before: Any, after: Any, labels: Any) -> None:
        pass

    def log_table_regions(self, centres: Any, counts: Any, radii: Any, cost: Any) -> None:
        pass

    def log_table_path(self, points: Any) -> None:
        pass

    def log_path(self, name: str, points: Any) -> None:
        pass

    def log_cup(self, position: Any) -> None:
        pass

    def log_suction(self, commanded: bool, sucked: bool, vacuum: float) -> None:
        pass

    def log_machine(self, structure: Any, active_path: str | None) -> None:
        pass

    def log_text(self, text: str, level: str = "INFO") -> None:
        pass

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        pass
