"""The simulated HSR: the :class:`Robot` interface on top of the pybullet simulation.

Motions run a 60 Hz control loop (position targets along the trajectory, several physics steps
per tick); at each tick the loop checks the cancel event, the injected controller fault, the
robot's safety stop (a contact force beyond what its motor controllers tolerate, which the real
HSR senses as motor current) and the caller's monitor. Sensors render or read the current state.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.engine.clock import Clock
from top_app.missions.schema import FaultSpec, SimSpec
from top_app.robot.description import (
    CONTROLLED,
    HAND_CAMERA_FRAME,
    HEAD_CAMERA_LINK,
    HEAD_OPTICAL_FRAME,
    HEAD_PAN,
    HEAD_TILT,
)
from top_app.robot.interface import Monitor, Robot
from top_app.robot.tools import Tool
from top_app.robot.types import (
    CameraFrame,
    JointState,
    JointTrajectory,
    MotionResult,
    MotionStatus,
    Pose,
    Pose2D,
    Stop,
    SuctionReading,
    Wrench,
)
from top_app.sim.cameras import HAND_CAMERA, HEAD_CAMERA, DepthRealism, realistic_depth, render
from top_app.sim.faults import FaultInjector
from top_app.sim.magnet import Electromagnet, MagnetParams
from top_app.sim.object_catalog import object_type
from top_app.sim.simulation import BodyKind, Simulation
from top_app.sim.suction import SuctionCup, SuctionParams

CONTROL_HZ = 60
SAFETY_STOP_N = 40.0  # contact force at which the HSR's motor controllers stop the motion
SETTLE_TOLERANCE = 0.002  # rad or m: about 1 mm at the cup
SETTLE_LIMIT_S = 1.0
#: the magnet's link and its face along the link's +z (the cup body's half length: the rim's)
MAGNET_LINK, MAGNET_FACE_OFFSET_M = "hand_suction_link", 0.010


class SimRobot(Robot):
    def __init__(
        self,
        sim: Simulation,
        sim_spec: SimSpec | None = None,
        faults: FaultSpec | None = None,
        seed: int = 0,
    ) -> None:
        self.sim = sim
        self.body = sim.robot
        spec = sim_spec or SimSpec()
        # the mission's holding force is the cup's; another tool's scales with it
        params = SuctionParams.for_tool(sim.tool, spec.suction_max_force_n)
        self.cup = SuctionCup(self.body, self._surface_of, params)
        sim.on_post_step(self.cup.update)
        #: seed 002's electromagnet where the mission's tool is one (the cup then never seals:
        #: nothing commands it), its face where the cup's rim would be
        self.magnet: Electromagnet | None = None
        if sim.tool.is_magnet:
            self.magnet = Electromagnet(
                sim.client,
                self.body.id,
                self.body.link_index[MAGNET_LINK],
                self._magnet_share,
                lambda: [b.id for b in sim.objects()],
                MagnetParams(max_force_n=sim.tool.hold_n, face_radius_m=sim.tool.rim_radius_m),
                face_offset=MAGNET_FACE_OFFSET_M,
                flat_half=self._flat_half,
                hang_of=self._hang_of,
            )
            sim.on_post_step(self.magnet.update)
        self._shares: dict[int, float] = {}
        self._hangs: dict[int, tuple[float, float] | None] = {}
        self.head_info = HEAD_CAMERA.scaled(*spec.head_camera)
        self.hand_info = HAND_CAMERA
        self.realism = DepthRealism(enabled=spec.depth_realism)
        self.faults = FaultInjector(faults or FaultSpec(), seed)
        self._seed = seed
        self._frames = 0
        self._substeps = max(1, round(sim.physics_hz / CONTROL_HZ))

    @property
    def tool(self) -> Tool:
        return self.sim.tool

    def _magnet_share(self, body_id: int) -> float:
        """The share of the magnet's face a steel object covers (0: not steel)."""
        if body_id not in self._shares:
            body = self.sim.body_by_id(body_id)
            steel = body is not None and body.kind == BodyKind.OBJECT
            self._shares[body_id] = object_type(body.type).magnet_share if steel else 0.0
        return self._shares[body_id]

    def _flat_half(self, body_id: int) -> float | None:
        """Half the thickness of a part whose flat sides lie flush on the magnet (a nut)."""
        body = self.sim.body_by_id(body_id)
        if body is None or body.kind != BodyKind.OBJECT:
            return None
        kind = object_type(body.type)
        return kind.size_m[2] / 2 if kind.flat_on_magnet else None

    def _hang_of(self, body_id: int) -> tuple[float, float] | None:
        """A part that hangs from the magnet by its head (a bolt): its head's top over its
        origin, and its length (asked for every part in reach at every step: kept)."""
        if body_id not in self._hangs:
            body = self.sim.body_by_id(body_id)
            kind = object_type(body.type) if body and body.kind == BodyKind.OBJECT else None
            hang = None if kind is None or kind.hang_top_m is None else kind.hang_top_m
            self._hangs[body_id] = None if hang is None else (hang, kind.size_m[2])
        return self._hangs[body_id]

    def _surface_of(self, body_id: int) -> str:
        body = self.sim.body_by_id(body_id)
        if body is None or body.kind != BodyKind.OBJECT:
            return "static"  # tables, the box, the floor: a seal, but nothing to lift
        return body.info.get("suction_surface", "flat")

    # -- state -----------------------------------------------------------------------------------
    @property
    def clock(self) -> Clock:
        return self.sim.clock

    def joint_state(self) -> JointState:
        return JointState(CONTROLLED, self.body.positions(), self.body.velocities(), self.now())

    def base_pose(self) -> Pose2D:
        q = self.body.positions()
        return Pose2D(float(q[0]), float(q[1]), float(q[2]))

    def link_pose(self, link: str) -> Pose:
        pos, quat = self.body.link_pose(link)
        return Pose(pos, quat)

    # -- sensors -----------------------------------------------------------------------------------
    def _rng(self) -> np.random.Generator:
        self._frames += 1
        return np.random.default_rng([self._seed, 303, self._frames])

    def _specular_ids(self) -> tuple[list[int], list[int]]:
        """The objects the depth camera fails on: smooth shiny ones (a coin) and bare steel."""
        shiny, steel = [], []
        for b in self.sim.objects():
            kind = object_type(b.type)
            if kind.shiny:
                (steel if kind.magnet_share > 0.0 else shiny).append(b.id)
        return shiny, steel

    def head_rgbd(self, resolution: tuple[int, int] | None = None) -> CameraFrame:
        pose = self.link_pose(HEAD_OPTICAL_FRAME)
        info = self.head_info if resolution is None else self.head_info.scaled(*resolution)
        rng = self._rng()
        if self.faults.drop_frame():
            return CameraFrame(
                np.zeros((info.height, info.width, 3), np.uint8),
                np.full((info.height, info.width), np.nan, np.float32),
                info,
                pose,
                self.now(),
                dropped=True,
            )
        shiny, steel = self._specular_ids() if self.realism.enabled else ([], [])
        with self.sim.lock:
            r = render(
                self.sim.client,
                info,
                pose.position,
                pose.quaternion,
                segmentation=bool(shiny or steel),
            )
        mask = np.isin(r.segmentation, shiny) if shiny else None
        steel_mask = np.isin(r.segmentation, steel) if steel else None
        depth = realistic_depth(r.depth, info, rng, self.realism, mask, steel_mask=steel_mask)
        return CameraFrame(r.rgb, depth, info, pose, self.now())

    def hand_camera(self) -> CameraFrame:
        pose = self.link_pose(HAND_CAMERA_FRAME)
        info = self.hand_info
        if self.faults.drop_frame():
            return CameraFrame(
                np.zeros((info.height, info.width, 3), np.uint8),
                None,
                info,
                pose,
                self.now(),
                dropped=True,
            )
        with self.sim.lock:
            r = render(
                self.sim.client, info, pose.position, pose.quaternion, clip_near=0.005, clip_far=3.0
            )
        return CameraFrame(r.rgb, None, info, pose, self.now())

    def wrist_wrench(self) -> Wrench:
        force, torque = self.body.palm_wrench()
        return Wrench(force, torque, self.now())

    def suction(self) -> SuctionReading:
        return SuctionReading(
            self.cup.commanded, self.cup.sucked, float(self.cup.vacuum), self.now()
        )

    # -- commands ----------------------------------------------------------------------------------
    def set_suction(self, on: bool) -> None:
        if self.magnet is not None:
            raise ValueError(f"the {self.tool.name} has no suction (set_magnet_force)")
        self.cup.commanded = bool(on)

    def set_magnet_force(self, newtons: float) -> None:
        if self.magnet is None:
            super().set_magnet_force(newtons)
        elif not (math.isfinite(newtons) and 0.0 <= newtons <= self.tool.hold_n):
            raise ValueError(f"magnet force must be 0 to {self.tool.hold_n} N, got {newtons}")
        else:
            self.magnet.set_force(newtons)

    def _contact_forces(self) -> dict[int, float]:
        held = {self.cup.attached_body, *(self.magnet.held if self.magnet else ())}
        forces: dict[int, float] = {}
        for c in p.getContactPoints(bodyA=self.body.id, physicsClientId=self.sim.client):
            other = c[2]
            if other != self.body.id and other not in held:
                forces[other] = forces.get(other, 0.0) + c[9]
        return forces

    def _contact_stop(self, at_start: dict[int, float]) -> tuple[str, ...]:
        """Bodies the motion presses on harder than the controllers tolerate. A motion that
        starts in contact (after a stop) may back away: only a growing force stops it."""
        names = []
        for other, force in self._contact_forces().items():
            if force > SAFETY_STOP_N and force > at_start.get(other, 0.0) + 5.0:
                body = self.sim.body_by_id(other)
                names.append(body.name if body else f"body{other}")
        return tuple(sorted(names))

    def follow_trajectory(
        self,
        trajectory: JointTrajectory,
        *,
        monitor: Monitor | None = None,
        cancel: threading.Event | None = None,
    ) -> MotionResult:
        unknown = [j for j in trajectory.joint_names if j not in CONTROLLED]
        if unknown:
            raise ValueError(f"trajectory names joints the robot does not control: {unknown}")
        columns = [CONTROLLED.index(j) for j in trajectory.joint_names]
        base_targets = self.body.targets.copy()
        fail_at = self.faults.failure_time(trajectory.duration)
        control_dt = self._substeps * self.sim.dt
        start = self.now()
        t = 0.0
        end = trajectory.duration
        contact_at_start = self._contact_forces()
        while True:
            # the targets move on at every physics step, as a servo loop far faster than the
            # 60 Hz supervision would: a target that jumps once per tick jolts the arm, and the
            # jolt tears a held box off the cup
            for k in range(1, self._substeps + 1):
                targets = base_targets.copy()
                targets[columns] = trajectory.sample(min(t + k * self.sim.dt, end))
                self.body.command(targets)
                self.sim.step(1)
            t += control_dt
            elapsed = self.now() - start
            if cancel is not None and cancel.is_set():
                return self._stop(MotionStatus.CANCELED, elapsed, "cancelled")
            if fail_at is not None and t >= fail_at:
                self.faults.controller_failures += 1
                return self._stop(
                    MotionStatus.CONTROLLER_FAILURE,
                    elapsed,
                    f"motor controller failed {t:.2f} s into the trajectory",
                )
            if monitor is not None:  # the caller's stop (seal, contact) comes before the
                stop = monitor(self)  # controllers' own, harder safety stop
                if stop is not None:
                    return self._stop(MotionStatus.STOPPED, elapsed, str(stop), stop=stop)
            touching = self._contact_stop(contact_at_start)
            if touching:
                return self._stop(
                    MotionStatus.COLLISION,
                    elapsed,
                    f"safety stop: contact with {', '.join(touching)}",
                    touching,
                )
            if t >= end:
                error = np.abs(self.body.positions()[columns] - trajectory.positions[-1])
                if error.max() < SETTLE_TOLERANCE or t >= end + SETTLE_LIMIT_S:
                    return MotionResult(MotionStatus.SUCCEEDED, elapsed)

    def _stop(
        self,
        status: MotionStatus,
        elapsed: float,
        reason: str,
        contacts: tuple[str, ...] = (),
        stop: Stop | None = None,
    ) -> MotionResult:
        self.body.hold()
        return MotionResult(status, elapsed, reason, contacts, stop)

    def move_joints(
        self,
        targets: dict[str, float],
        *,
        monitor: Monitor | None = None,
        cancel: threading.Event | None = None,
    ) -> MotionResult:
        names = tuple(targets)
        current = self.joint_state()
        start = np.array([current[n] for n in names])
        goal = np.array([targets[n] for n in names], dtype=float)
        if not np.isfinite(goal).all():
            raise ValueError(f"move_joints: targets must be finite, got {targets}")
        for k, n in enumerate(names):
            if self.body.limits[n].continuous:  # shortest way round
                goal[k] = start[k] + math.remainder(goal[k] - start[k], 2 * math.pi)
        speeds = np.array([self.body.limits[n].velocity for n in names])
        duration = max(float(np.max(np.abs(goal - start) / speeds)), 1.0 / CONTROL_HZ)
        traj = JointTrajectory(names, np.array([0.0, duration]), np.vstack([start, goal]))
        return self.follow_trajectory(traj, monitor=monitor, cancel=cancel)

    def gaze_targets(self, point: Sequence[float] | np.ndarray) -> dict[str, float]:
        """Head pan and tilt that put ``point`` (map frame) on the camera's optical axis.

        In the vertical plane through the tilt axis the camera sits at a fixed offset (forward
        f, up u) from it; the axis passes through the target at distance rho and elevation phi
        when rho * sin(phi - tilt) = u (f drops out), which is solved exactly.
        """
        target = np.asarray(point, dtype=float)
        pan_pos, _ = self.body.link_pose("head_pan_link")
        tilt_pos, tilt_quat = self.body.link_pose("head_tilt_link")
        cam_pos, _ = self.body.link_pose(HEAD_CAMERA_LINK)
        rel = target - pan_pos
        pan = math.remainder(math.atan2(rel[1], rel[0]) - self.base_pose().yaw, 2 * math.pi)
        tilt_rot = Rotation.from_quat(tilt_quat)
        up = float((tilt_rot.inv().apply(cam_pos - tilt_pos))[2])  # offset along the tilt z
        forward_offset = float(np.linalg.norm((tilt_pos - pan_pos)[:2]))
        rel_tilt = target - pan_pos
        h = math.hypot(rel_tilt[0], rel_tilt[1]) - forward_offset
        v = rel_tilt[2] - (tilt_pos[2] - pan_pos[2])
        rho, phi = math.hypot(h, v), math.atan2(v, h)
        tilt = phi - math.asin(min(1.0, up / max(rho, 1e-6)))  # axis -y: positive looks up
        lim_p, lim_t = self.body.limits[HEAD_PAN], self.body.limits[HEAD_TILT]
        # the pan joint turns further one way (-3.84 to 1.75 rad): behind on the left is
        # reached the long way round, by the right
        now = self.joint_state()[HEAD_PAN]
        turns = [pan + k * 2 * math.pi for k in (-1, 0, 1)]
        inside = [a for a in turns if lim_p.clamp(a) == a]
        pan = min(inside, key=lambda a: abs(a - now)) if inside else pan
        return {HEAD_PAN: lim_p.clamp(pan), HEAD_TILT: lim_t.clamp(tilt)}

    def gaze_at(
        self, point: Sequence[float] | np.ndarray, *, cancel: threading.Event | None = None
    ) -> MotionResult:
        return self.move_joints(self.gaze_targets(point), cancel=cancel)

    def _pass_thinking_time(self, seconds: float) -> float:
        """Hold still while the software thinks: the controllers keep their targets and the
        physics steps on (a held object hangs on the cup, a person walks on) for ``seconds``,
        rounded up to whole physics steps, which is what passed."""
        steps = math.ceil(seconds / self.sim.dt - 1e-9)
        self.sim.step(steps)
        return steps * self.sim.dt

    def wait(
        self,
        seconds: float,
        *,
        monitor: Monitor | None = None,
        cancel: threading.Event | None = None,
    ) -> MotionResult:
        start = self.now()
        while self.now() - start < seconds - 1e-9:
            self.sim.step(self._substeps)
            if cancel is not None and cancel.is_set():
                return MotionResult(MotionStatus.CANCELED, self.now() - start, "cancelled")
            if monitor is not None:
                stop = monitor(self)
                if stop is not None:
                    elapsed = self.now() - start
                    return MotionResult(MotionStatus.STOPPED, elapsed, str(stop), stop=stop)
        return MotionResult(MotionStatus.SUCCEEDED, self.now() - start)
