"""What a mission run sends to rerun: the bridge between the machine, the workers and the
:mod:`top_app.telemetry` recorder.

Robot state goes out at most ``ROBOT_HZ`` times per simulated second (the control loop runs at
60 Hz), the head camera with its detections whenever Find_Object looked, the table, voxels and
planned cup path whenever a pick planned, and every transition and worker note as text.
"""

from __future__ import annotations

import itertools
import json
import threading
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from actions.bin_look import BinLookResult
from actions.find import FindResult
from actions.pick import PickResult
from actions.work_table import PlannedPath, ScanResult, region_graph
from top_app.perception.work_table.regions import table_regions
from top_app.planning.kinematics import cup_pose
from top_app.robot.description import (
    ARM_LIFT,
    BASE_X,
    BASE_Y,
    BASE_YAW,
    CUP_LINK,
    MIMIC_RATIO,
    TORSO,
)
from top_app.robot.interface import Robot
from top_app.telemetry import open_recorder

ROBOT_HZ = 15.0


class RunRecorder:
    """Owns one recorder for one run; safe to call from the machine's and workers' threads."""

    def __init__(
        self,
        app_id: str,
        path: Path | None,
        viewer: bool = False,
        connect: str | None = None,
        urdf: Path | None = None,
    ) -> None:
        """``urdf``: the robot's model as the recording draws it (the mission's tool on it)."""
        options = {} if urdf is None else {"urdf": urdf}
        self.rec = open_recorder(app_id, path=path, spawn_viewer=viewer, connect=connect, **options)
        self._lock = threading.Lock()
        self._next_tick = 0.0
        self._structure: dict[str, Any] | None = None
        self._robot: Robot | None = None
        self._tools = None
        self._closed = False
        self._bare: np.ndarray | None = None  # a work table's bare picture (its background)
        self._table_z = 0.0

    # -- wiring ------------------------------------------------------------------------------
    def attach(self, ctx, tools) -> None:
        ctx.on_note = self.note
        self._tools, self._robot = tools, tools.robot
        tools.add_listener(self.tick)

    def watch_machine(self, machine) -> None:
        self._structure = machine.structure()
        with self._lock:
            self.rec.set_time(machine.clock.now())
            self.rec.log_machine(self._structure, None)
        machine.add_hook(self.event)

    # -- streams -----------------------------------------------------------------------------
    def tick(self, robot: Robot) -> None:
        now = robot.now()
        if now < self._next_tick:
            return
        self._next_tick = now + 1.0 / ROBOT_HZ
        self._log_robot(robot, now)

    def _log_robot(self, robot: Robot, now: float) -> None:
        js = robot.joint_state()
        joints = {n: float(v) for n, v in zip(js.names, js.positions, strict=True)}
        joints[TORSO] = MIMIC_RATIO * joints.get(ARM_LIFT, 0.0)
        base = (joints[BASE_X], joints[BASE_Y], joints[BASE_YAW])
        cup = robot.link_pose(CUP_LINK).position
        s = robot.suction()
        with self._lock:
            if self._closed:
                return
            self.rec.set_time(now)
            self.rec.log_robot(joints, base)
            self.rec.log_cup(cup)
            self.rec.log_suction(s.commanded, s.sucked, s.vacuum)

    def event(self, event) -> None:
        if event.kind != "transition":
            return
        with self._lock:
            if self._closed:
                return
            self.rec.set_time(event.time)
            active = None
            if event.target and event.target.isupper():
                active = f"{event.machine}/{event.target}"
            self.rec.log_machine(self._structure or {}, active)
            self.rec.log_text(f"{event.state_path} --{event.outcome}--> {event.target}")

    def note(self, source: str, data: dict[str, Any], payload: Any = None) -> None:
        robot = self._robot
        with self._lock:
            if self._closed:
                return
            if robot is not None:
                self.rec.set_time(robot.now())
            self.rec.log_text(f"{source}: {json.dumps(data, default=str)}", "DEBUG")
            if isinstance(payload, FindResult) and payload.frame is not None:
                self._log_find(payload)
            if isinstance(payload, PickResult) and payload.path:
                self._log_pick(payload)
            if isinstance(payload, BinLookResult) and payload.heights is not None:
                self._log_bin(payload)
            if isinstance(payload, ScanResult) and payload.frame is not None:
                self._log_scan(data, payload)
            if isinstance(payload, PlannedPath):
                self._log_planned(payload)

    def _log_scan(self, data: dict[str, Any], scan: ScanResult) -> None:
        """The work table's pictures and regions; the first scan's is the background."""
        assert scan.frame is not None
        rgb = np.asarray(scan.frame.rgb)
        self._table_z = float(scan.table_z or self._table_z)
        if data.get("bare") or self._bare is None:
            self._bare = rgb
        labels = np.zeros(rgb.shape[:2], np.uint16)
        for k, region in enumerate(table_regions(self._bare, rgb)):
            labels[region.full_mask(labels.shape)] = k + 1
        self.rec.log_table_scan(self._bare, rgb, labels)
        regions = data.get("regions") or []
        if regions:
            centres = np.array([r["centre"] for r in regions], float)
            counts = [int(r["count"]) for r in regions]
            radii = np.sqrt(np.array([r["area_cm2"] for r in regions], float) * 1e-4 / np.pi)
            cost = region_graph(tuple(regions)).cost
            self.rec.log_table_regions(self._on_table(centres), counts, radii, cost)

    def _log_planned(self, planned: PlannedPath) -> None:
        stops = np.array(planned.path.get("stops") or [], float).reshape(-1, 2)
        self.rec.log_table_path(self._on_table(stops))

    def _on_table(self, xy: np.ndarray) -> np.ndarray:
        """Map points (N, 2) just over the work table's top, where the recording draws them."""
        return np.column_stack([xy, np.full(len(xy), self._table_z + 0.003)])

    def _log_bin(self, look: BinLookResult) -> None:
        if look.frame is not None:
            self.rec.log_camera("head_camera", look.frame)
        heights = look.heights
        assert heights is not None and look.labels is not None
        rows, cols = np.nonzero(np.isfinite(heights.heights))
        pile = heights.to_map(heights.to_bin(rows, cols), heights.heights[rows, cols])
        picks = [c.point for c in look.candidates]
        labels = [f"{k + 1}: {c.pick.score:.2f}" for k, c in enumerate(look.candidates)]
        self.rec.log_bin(
            pile,
            look.labels[rows, cols],
            np.array(picks).reshape(-1, 3),
            labels,
            _models(look),
        )

    def _log_find(self, found: FindResult) -> None:
        self.rec.log_camera("head_camera", found.frame)
        if found.detection is not None:
            self.rec.log_detections("head_camera", [found.detection], found.frame)
        if found.estimate is not None:
            self.rec.log_estimate(found.estimate)

    def _log_pick(self, picked: PickResult) -> None:
        scene = self._tools.scene if self._tools is not None else None
        if scene is None:
            return
        if scene.table is not None:
            self.rec.log_table(scene.table)
        if scene.voxels is not None and len(scene.voxels):
            self.rec.log_voxels(scene.voxels)
        q_saved = scene.world.configuration
        points = np.array([cup_pose(scene.world, q).position for q in _dense(picked.path)])
        scene.world.set_configuration(q_saved)
        self.rec.log_path("pick", points)

    def close(self) -> None:
        with self._lock:
            if self._closed:
                return
            self._closed = True
            if self._robot is not None:
                self.rec.set_time(self._robot.now())
            self.rec.close()


def _dense(path: list[np.ndarray], per_segment: int = 10) -> list[np.ndarray]:
    """Joint-space waypoints with points between them, so the cup's curve shows."""
    out: list[np.ndarray] = []
    for a, b in itertools.pairwise(path):
        for k in range(per_segment):
            out.append(np.asarray(a) + (np.asarray(b) - np.asarray(a)) * k / per_segment)
    out.append(np.asarray(path[-1]))
    return out


def _models(look: BinLookResult) -> tuple[list, list, list, list]:
    """The look's accepted model poses in the map frame: centres, half sizes, quaternions
    and labels (one per object, however many pick points it has)."""
    heights = look.heights
    assert heights is not None
    floor = heights.view.floor.rotation
    seen: dict[int, Any] = {}
    for c in look.candidates:
        m = c.model
        if m is not None and m.accepted and m.centre is not None and m.face_m is not None:
            seen.setdefault(c.blob.label, m)
    out: tuple[list, list, list, list] = ([], [], [], [])
    for m in seen.values():
        centre = heights.to_map(m.centre[None], m.top_m - m.height_m / 2)[0]
        turn = floor * Rotation.from_euler("z", m.yaw)
        out[0].append(centre)
        out[1].append([m.face_m[0] / 2, m.face_m[1] / 2, m.height_m / 2])
        out[2].append(turn.as_quat())
        out[3].append(f"{m.label} {m.fitness:.2f}")
    return out
