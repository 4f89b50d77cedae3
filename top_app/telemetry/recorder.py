"""One run streamed to rerun: a live viewer, an .rrd file, or both.

Each Recorder owns its own ``rr.RecordingStream`` (never the global one), so several can coexist
in one process. rerun keeps the current time per thread; the recorder keeps it per recording
and re-applies it on whichever thread logs, so a worker thread's images land at the sim time the
runner last set. A recording is flushed on ``close()``, on leaving a ``with`` block (also through
an exception), when the recorder is garbage-collected and at interpreter exit: none is lost.
Telemetry never stops a run: an unreachable viewer is a logged warning, not an exception.
"""

from __future__ import annotations

import logging
import threading
import weakref
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Self

import numpy as np
import rerun as rr

from top_app.telemetry import images, machine, scene, work_table
from top_app.telemetry.blueprint import default_blueprint
from top_app.telemetry.paths import (
    BIN_MODELS,
    BIN_PICKS,
    BIN_PILE,
    CUP_TRACE,
    ESTIMATE,
    LOG,
    MACHINE_ACTIVE,
    MACHINE_STRUCTURE,
    SUCTION_COMMANDED,
    SUCTION_PRESSURE_OK,
    SUCTION_VACUUM,
    TABLE,
    TIMELINE,
    VOXELS,
    WORK_TABLE_AFTER,
    WORK_TABLE_BEFORE,
    WORK_TABLE_DIFFERENCE,
    WORK_TABLE_GRAPH,
    WORK_TABLE_PATH,
    WORK_TABLE_REGIONS,
    WORLD,
    camera,
    camera_depth,
    camera_detections,
    camera_image,
    camera_masks,
    plan,
)
from top_app.telemetry.robot import DEFAULT_URDF, RobotLogger, RobotModel, joint_values
from top_app.telemetry.sinks import DEFAULT_VIEWER_PORT, make_sinks

log = logging.getLogger(__name__)
_UNSET = object()


@dataclass
class _Camera:
    """What was last logged for one camera: the pinhole's inputs and the frame itself."""

    info: Any
    geometry: images.ImageGeometry
    frame: Any = None


def _shutdown(rec: rr.RecordingStream, timeout_s: float) -> None:
    """Flush what is buffered to every sink, then detach them; never raises."""
    try:
        rec.flush(timeout_sec=timeout_s)
    except Exception as exc:  # a viewer that went away must not cost the file
        log.warning("telemetry: flush incomplete: %s", exc)
    finally:
        rec.disconnect()


class Recorder:
    """Streams one run to rerun; see the module docstring and ``top_app.telemetry.paths``.

    ``path`` writes an .rrd file, ``spawn_viewer`` starts a native viewer, ``connect`` is the
    gRPC URL of a running one (``rerun+http://host:9876/proxy``); any of them together.
    ``urdf`` is the robot (the project's by default). Camera frames wider than
    ``max_image_width`` are logged at an integer fraction of their size (None: full size).
    """

    enabled = True

    def __init__(
        self,
        app_id: str,
        *,
        path: Path | None = None,
        spawn_viewer: bool = False,
        connect: str | None = None,
        urdf: Path | None = None,
        max_image_width: int | None = 320,
        jpeg_quality: int = 75,
        viewer_port: int = DEFAULT_VIEWER_PORT,
        flush_timeout_s: float = 10.0,
        recording_id: str | None = None,
    ) -> None:
        if path is None and not spawn_viewer and not connect:
            raise ValueError(
                "a Recorder needs path=, spawn_viewer=True or connect=; "
                "use NullRecorder to record nothing"
            )
        model = RobotModel(Path(urdf) if urdf is not None else DEFAULT_URDF)
        self.app_id = app_id
        self.path = Path(path) if path is not None else None
        self._max_width = max_image_width
        self._jpeg_quality = jpeg_quality
        self._flush_timeout = flush_timeout_s
        self._lock = threading.RLock()
        self._local = threading.local()
        self._time = 0.0
        self._cameras: dict[str, _Camera] = {}
        self._ids = images.ClassIds()
        self._trace = scene.CupTrace()
        self._structure: Any = None
        self._active: Any = _UNSET
        rec = rr.RecordingStream(app_id, recording_id=recording_id)
        sinks = make_sinks(self.path, spawn_viewer, connect, viewer_port)
        rec.set_sinks(*sinks, default_blueprint=default_blueprint(model.name))
        self._rec: rr.RecordingStream | None = rec
        self._finalizer = weakref.finalize(self, _shutdown, rec, flush_timeout_s)
        rec.log(WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        # logged now, not at the first detection: building it imports pyarrow.compute (0.5 s)
        rec.log(WORLD, self._ids.annotation_context(), static=True)
        self._robot = RobotLogger(model)
        self._robot.log_model(rec)

    # -- lifecycle -----------------------------------------------------------------------

    @property
    def closed(self) -> bool:
        return self._rec is None

    @property
    def stream(self) -> rr.RecordingStream | None:
        """The underlying recording stream (None once closed), for anything not wrapped here."""
        return self._rec

    def flush(self) -> None:
        """Push everything logged so far to the sinks (the file is complete up to here)."""
        with self._lock:
            if self._rec is not None:
                try:
                    self._rec.flush(timeout_sec=self._flush_timeout)
                except Exception as exc:
                    log.warning("telemetry: flush incomplete: %s", exc)

    def close(self) -> None:
        """Flush and disconnect; later calls, and later logging, do nothing."""
        with self._lock:
            if self._rec is None:
                return
            self._rec = None
            self._finalizer()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # -- time ----------------------------------------------------------------------------

    def set_time(self, sim_time_s: float) -> None:
        """Everything logged from now on, on any thread, is at ``sim_time_s`` on ``sim_time``."""
        with self._lock:
            self._time = float(sim_time_s)
            self._begin()

    def _begin(self) -> rr.RecordingStream | None:
        """The stream with this thread's rerun time set to the recorder's; None once closed."""
        rec = self._rec
        if rec is not None and getattr(self._local, "time", None) != self._time:
            rec.set_time(TIMELINE, duration=self._time)
            self._local.time = self._time
        return rec

    # -- robot and sensors ---------------------------------------------------------------

    def log_robot(
        self, joint_positions: Mapping[str, float], base: tuple[float, float, float]
    ) -> None:
        """Joint positions by URDF joint name and the base pose (x, y, yaw in the map)."""
        with self._lock:
            if (rec := self._begin()) is not None:
                self._robot.log_joints(rec, self._time, joint_values(joint_positions, base))

    def log_camera(self, name: str, frame: Any) -> None:
        """A CameraFrame: pose and pinhole at ``world/<name>``, JPEG image, depth in mm."""
        with self._lock:
            if (rec := self._begin()) is None:
                return
            info, cam = frame.info, self._cameras.get(name)
            if cam is None or cam.info != info:
                geometry = images.ImageGeometry.of(info.width, info.height, self._max_width)
                cam = self._cameras[name] = _Camera(info, geometry)
                rec.log(camera(name), images.pinhole(info, geometry))
            rec.log(camera(name), images.camera_pose(frame.pose))
            cam.frame = frame
            if frame.dropped:
                return
            if frame.rgb is not None and frame.rgb.size:
                rec.log(
                    camera_image(name), images.jpeg(frame.rgb, cam.geometry, self._jpeg_quality)
                )
            if frame.depth is not None and frame.depth.size:
                rec.log(camera_depth(name), images.depth_image(frame.depth, cam.geometry))

    def log_detections(self, name: str, detections: Iterable[Any], frame: Any = None) -> None:
        """Boxes labelled ``card 0.93`` and masks as class ids over ``world/<name>/image``.

        ``frame`` (the CameraFrame the detector saw) is logged first unless it is the frame
        last logged for this camera, so image and detections always match."""
        with self._lock:
            cam = self._cameras.get(name)
            if frame is not None and (cam is None or cam.frame is not frame):
                self.log_camera(name, frame)
                cam = self._cameras.get(name)
            if (rec := self._begin()) is None:
                return
            dets = list(detections)
            if not dets:
                rec.log(camera_detections(name), rr.Clear(recursive=True))
                return
            geometry = cam.geometry if cam is not None else None
            boxes, seg = images.detection_archetypes(dets, self._ids, geometry)
            if self._ids.dirty:
                rec.log(WORLD, self._ids.annotation_context(), static=True)
            rec.log(camera_detections(name), boxes)
            if seg is not None:
                rec.log(camera_masks(name), seg)

    def log_suction(self, commanded: bool, sucked: bool, vacuum: float) -> None:
        """Three plots: vacuum level (0..1), pressure sensor (0/1), suction commanded (0/1)."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(SUCTION_VACUUM, rr.Scalars([float(vacuum)]))
                rec.log(SUCTION_PRESSURE_OK, rr.Scalars([1.0 if sucked else 0.0]))
                rec.log(SUCTION_COMMANDED, rr.Scalars([1.0 if commanded else 0.0]))

    # -- perception and planning ---------------------------------------------------------

    def log_estimate(self, estimate: Any) -> None:
        """An ObjectEstimate: top-surface centre with label, surface normal, top-face outline."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(ESTIMATE, *scene.estimate_archetypes(estimate))

    def log_table(self, table: Any) -> None:
        """A TablePlane: its visible outline and fitted rectangle as closed lines."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(TABLE, scene.table_strips(table))

    def log_voxels(self, voxels: Any, size: float | None = None) -> None:
        """A VoxelMap (or (N, 3) centres) as boxes of edge ``size`` (the map's voxel size)."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(VOXELS, scene.voxel_boxes(voxels, size))

    def log_bin(
        self, pile: Any, segments: Any, picks: Any, labels: list[str], models: Any = None
    ) -> None:
        """A look into a bin: the pile's cells (N, 3) coloured by their segment (0: none),
        its pick points (M, 3) labelled in the order the robot tries them, and the objects'
        registered models (``models``: centres, half sizes, quaternions, labels) as boxes."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(BIN_PILE, scene.segment_points(pile, segments))
                rec.log(BIN_PICKS, scene.pick_points(picks, labels))
                rec.log(BIN_MODELS, scene.model_boxes(*(models or ([], [], [], []))))

    def log_table_scan(self, before: Any, after: Any, labels: Any) -> None:
        """A work table's scan: the bare table's picture, this one, and their difference as
        a segmentation image (0: background, k: the k-th region)."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(WORK_TABLE_BEFORE, rr.Image(np.asarray(before)[..., :3]))
                rec.log(WORK_TABLE_AFTER, rr.Image(np.asarray(after)[..., :3]))
                rec.log(WORK_TABLE_DIFFERENCE, rr.SegmentationImage(np.asarray(labels)))

    def log_table_regions(self, centres: Any, counts: Any, radii: Any, cost: Any) -> None:
        """The scanned regions (centres (N, 3), their counts and radii) and the path graph
        over them (``cost`` (N, N), inf where an edge is blocked)."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(WORK_TABLE_REGIONS, work_table.region_points(centres, counts, radii))
                rec.log(WORK_TABLE_GRAPH, work_table.graph_edges(centres, cost))

    def log_table_path(self, points: Any) -> None:
        """The magnet's path through the regions (M, 3), in its order."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(WORK_TABLE_PATH, work_table.path_strip(points))

    def log_path(self, name: str, points: Any) -> None:
        """A planned path of cup positions (N, 3) at ``world/plan/<name>``."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(plan(name), scene.path_strip(points, name))

    def log_cup(self, position: Any) -> None:
        """One executed cup position, appended to the trace at ``world/cup_trace``."""
        with self._lock:
            if (rec := self._begin()) is None:
                return
            current, frozen = self._trace.add(position)
            if frozen is not None:
                index, strip = frozen
                rec.log(f"{CUP_TRACE}/{index}", strip)
            if current is not None:
                rec.log(CUP_TRACE, current)

    # -- the machine and text ------------------------------------------------------------

    def log_machine(self, structure: Any, active_path: str | None) -> None:
        """The machine's structure (static, logged again only if it changes) and, when it
        changed, the active state. ``structure`` is ``container.structure()`` (or the
        container itself; None or {} update only the active state)."""
        with self._lock:
            if (rec := self._begin()) is None:
                return
            data = machine.structure_of(structure) if structure is not None else None
            if data and data is not self._structure and data != self._structure:
                rec.log(MACHINE_STRUCTURE, machine.structure_document(data), static=True)
                self._structure = data
            if active_path != self._active:
                self._active = active_path
                rec.log(MACHINE_ACTIVE, *machine.active_archetypes(active_path))

    def log_text(self, text: str, level: str = "INFO") -> None:
        """A line in the run's log (levels as rerun's: TRACE, DEBUG, INFO, WARN, ERROR)."""
        with self._lock:
            if (rec := self._begin()) is not None:
                rec.log(LOG, rr.TextLog(str(text), level=level))
