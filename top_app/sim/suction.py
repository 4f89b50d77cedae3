"""Suction-cup physics: seal, vacuum, hold, peel, residual vacuum and the pressure sensor.

The thesis's failures came from this physics, so it is modelled, not assumed:

* Seal: rays along the cup axis from the rim and its centre must land on one flat face of one
  object, within an angle tolerance and a small gap. The fraction that does gives the seal
  quality; an edge grasp seals partly, a cup off the object does not seal, and embossed
  surfaces (the default coin) never seal.
* Vacuum: the pump pulls the level towards the seal quality (a partial seal leaks); with
  the pump off a sealed cup keeps a residual vacuum that decays over about a minute.
* Hold: a fixed constraint whose maxForce is the holding force (max force x quality x vacuum),
  so gravity, accelerations and collisions can pull an object off. The loads are checked as a
  suction gripper is sized: pull-off plus peel (weight and inertia acting at the object's
  centre of mass, off the cup axis, lever the rim open) against the holding force, shear
  against the lip's friction times it; the seal feels both low-passed over
  ``seal_response_s`` (rubber and air smooth a 4 ms solver spike). An edge grasp holds less:
  a snag a full seal resists tears it off.
* Pressure sensor: true while the vacuum is above its threshold.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.robot.description import CUP_LINK
from top_app.robot.seal_loads import CUP_HOLD_N, CUP_RIM_RADIUS_M, seal_loads
from top_app.robot.tools import Tool
from top_app.sim.robot_body import RAY_MASK_WORLD, RobotBody


@dataclass(frozen=True)
class SuctionParams:
    max_force_n: float = 3.0  # the thesis's figure for the HSR's suction pad
    cup_radius_m: float = CUP_RIM_RADIUS_M
    #: a nozzle's open bore (0: a cup, closed to its centre): its lip is the ring between
    bore_radius_m: float = 0.0
    rim_samples: int = 16
    angle_tolerance_deg: float = 20.0
    seal_gap_m: float = 0.002
    full_seal_fraction: float = 0.999  # every sample on the face
    min_seal_fraction: float = 0.55  # below this the cup leaks too much to hold anything
    pump_time_constant_s: float = 0.12
    residual_time_constant_s: float = 14.0  # a card (5 g) falls after about 58 s
    leak_time_constant_s: float = 0.03
    sensor_threshold: float = 0.1
    detach_distance_m: float = 0.004
    reseal_delay_s: float = 0.3  # a body pulled off cannot seal again at once
    seal_response_s: float = 0.03  # how fast the seal feels a change of load
    #: the vacuum draws a face that covers the cup flush against the lip: the seal holds what
    #: lies within the bellows' travel, not just what the first touch met
    draw_in_m: float = 0.005
    #: the lip's friction: a shear above this share of the holding force slides the cup off
    #: (rubber on a dry, smooth card or box; gripper makers size with 0.5, for a margin)
    friction: float = 0.8

    @classmethod
    def for_tool(cls, tool: Tool, cup_force_n: float = CUP_HOLD_N) -> SuctionParams:
        """The seal of ``tool`` where the cup holds ``cup_force_n`` (a mission's
        ``sim.suction_max_force_n``): another tool's force in the same proportion as rated."""
        return cls(
            max_force_n=cup_force_n * (tool.hold_n / CUP_HOLD_N),
            cup_radius_m=tool.rim_radius_m,
            bore_radius_m=tool.bore_radius_m,
        )


@dataclass
class Attachment:
    body: int
    constraint: int
    quality: float
    com_in_cup: np.ndarray  # the object's centre of mass in the cup frame
    pull: float = 0.0  # last pull-off and peel load (N), for diagnostics
    load: float = 0.0  # the pull as the seal feels it: low-passed over the cup's response
    shear: float = 0.0  # last shear load (N) along the lip
    shear_load: float = 0.0  # low-passed likewise


def lip_samples(params: SuctionParams) -> np.ndarray:
    """(n, 2) points of the lip in the cup's frame where the seal is tested: the rim and the
    centre of a cup; the rim and the bore's edge of a nozzle (its centre is open: a pin's
    needle stands there)."""
    n = params.rim_samples
    angles = np.linspace(0, 2 * math.pi, n, endpoint=False)
    ring = np.c_[np.cos(angles), np.sin(angles)]
    rim = params.cup_radius_m * ring
    if params.bore_radius_m <= 0.0:
        return np.vstack([[0.0, 0.0], rim])
    inner = ring[::2] * (params.bore_radius_m + 0.0002)  # just inside the tube's wall
    return np.vstack([inner, rim])


SurfaceOf = Callable[[int], str]  # body id -> "flat" | "embossed" | "curved" | "static"


class SuctionCup:
    """The cup on the robot's hand; :meth:`update` runs after every physics step."""

    def __init__(
        self, robot: RobotBody, surface_of: SurfaceOf, params: SuctionParams | None = None
    ) -> None:
        self.robot = robot
        self.client = robot.client
        self.params = params or SuctionParams()
        self.surface_of = surface_of
        self.commanded = False
        self.vacuum = 0.0
        self.seal_quality = 0.0
        self.sealed_body: int | None = None
        self.attachment: Attachment | None = None
        self._broken: tuple[int, float] | None = None  # (body, seconds left) after a pull-off
        self._cup_link = robot.link_index[CUP_LINK]
        self._samples = lip_samples(self.params)

    # -- sensors ---------------------------------------------------------------------------------
    @property
    def sucked(self) -> bool:
        """The boolean pressure sensor, as on the real HSR."""
        return self.vacuum > self.params.sensor_threshold

    @property
    def holding_force(self) -> float:
        quality = self.attachment.quality if self.attachment else self.seal_quality
        return self.params.max_force_n * quality * self.vacuum

    def cup_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.robot.link_pose(CUP_LINK)

    # -- seal ------------------------------------------------------------------------------------
    def measure_seal(self, gap_m: float | None = None) -> tuple[int | None, float]:
        """(body, fraction of rim samples on one flat face of it within ``gap_m`` of the lip,
        by default the seal gap) at the current cup pose."""
        pos, quat = self.cup_pose()
        rot = Rotation.from_quat(quat).as_matrix()
        axis = rot[:, 2]
        points = pos + self._samples @ rot[:, :2].T
        starts = points - 0.003 * axis
        ends = points + (self.params.seal_gap_m if gap_m is None else gap_m) * axis
        hits = p.rayTestBatch(
            starts.tolist(),
            ends.tolist(),
            collisionFilterMask=RAY_MASK_WORLD,
            physicsClientId=self.client,
        )
        cos_tol = math.cos(math.radians(self.params.angle_tolerance_deg))
        counts: dict[int, int] = {}
        for hit in hits:
            body, normal = hit[0], np.array(hit[4])
            if body < 0 or body == self.robot.id:
                continue
            if float(normal @ -axis) >= cos_tol:
                counts[body] = counts.get(body, 0) + 1
        if not counts:
            return None, 0.0
        body = max(counts, key=lambda b: (counts[b], -b))
        return body, counts[body] / len(hits)

    def _quality(self, body: int | None, fraction: float) -> float:
        if body is None or self.surface_of(body) in ("embossed", "curved"):
            return 0.0
        lo, hi = self.params.min_seal_fraction, self.params.full_seal_fraction
        return float(np.clip((fraction - lo) / (hi - lo), 0.0, 1.0))

    # -- dynamics --------------------------------------------------------------------------------
    def update(self, dt: float) -> None:
        prm = self.params
        if self.attachment is None and (self.commanded or self.vacuum > 1e-4):
            body, fraction = self.measure_seal()
            self.sealed_body, self.seal_quality = body, self._quality(body, fraction)
        elif self.attachment is None:
            self.sealed_body, self.seal_quality = None, 0.0
        quality = self.attachment.quality if self.attachment else self.seal_quality
        if self.commanded:
            target = quality
            self.vacuum += (target - self.vacuum) * (1 - math.exp(-dt / prm.pump_time_constant_s))
        elif quality > 0:
            self.vacuum *= math.exp(-dt / prm.residual_time_constant_s)
        else:
            self.vacuum *= math.exp(-dt / prm.leak_time_constant_s)
        if self.attachment is None:
            self._maybe_attach(dt)
        else:
            self._update_attachment(dt)

    def _maybe_attach(self, dt: float) -> None:
        body = self.sealed_body
        if self._broken is not None:
            broken_body, left = self._broken
            self._broken = (broken_body, left - dt) if left > dt else None
            if body == broken_body and left > dt:
                return
        if body is None or self.seal_quality <= 0 or self.surface_of(body) == "static":
            return
        if self.holding_force < 0.01:
            return
        cup_pos, cup_quat = self.cup_pose()
        com_pos, com_quat = self._cup_com_frame()
        obj_pos, obj_quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        inv_pos, inv_quat = p.invertTransform(com_pos, com_quat)
        rel_pos, rel_quat = p.multiplyTransforms(inv_pos, inv_quat, obj_pos, obj_quat)
        constraint = p.createConstraint(
            self.robot.id,
            self._cup_link,
            body,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            parentFramePosition=rel_pos,
            childFramePosition=[0, 0, 0],
            parentFrameOrientation=rel_quat,
            physicsClientId=self.client,
        )
        p.changeConstraint(constraint, maxForce=self.holding_force, physicsClientId=self.client)
        rot = Rotation.from_quat(cup_quat)
        com_in_cup = rot.inv().apply(np.array(obj_pos) - cup_pos)
        # the first touch of a cup tilted by a degree meets part of the rim; the vacuum then
        # pulls the rest of a flat face in (a face that ends under the rim stays partial)
        drawn, fraction = self.measure_seal(self.params.draw_in_m)
        quality = self.seal_quality
        if drawn == body:
            quality = max(quality, self._quality(body, fraction))
        self.attachment = Attachment(body, constraint, quality, com_in_cup)

    def _cup_com_frame(self) -> tuple[tuple, tuple]:
        state = p.getLinkState(self.robot.id, self._cup_link, physicsClientId=self.client)
        return state[0], state[1]

    def _update_attachment(self, dt: float) -> None:
        att = self.attachment
        assert att is not None
        hold = self.holding_force
        p.changeConstraint(att.constraint, maxForce=max(hold, 1e-6), physicsClientId=self.client)
        cup_pos, cup_quat = self.cup_pose()
        obj_pos, _ = p.getBasePositionAndOrientation(att.body, physicsClientId=self.client)
        # the cup's rotation, row-major, and plain floats: this runs at every physics step,
        # where scipy's rotations and numpy's small arrays took most of a step's time
        r = p.getMatrixFromQuaternion(cup_quat)
        d = [float(o - c) for o, c in zip(obj_pos, cup_pos, strict=True)]
        c = [float(v) for v in att.com_in_cup]
        local = [r[j] * d[0] + r[3 + j] * d[1] + r[6 + j] * d[2] for j in range(3)]
        drift = math.dist(local, c)
        lever = [r[3 * i] * c[0] + r[3 * i + 1] * c[1] + r[3 * i + 2] * c[2] for i in range(3)]
        # What the cup supplies to the object (force and torque at the object's centre of
        # mass); torque about the rim levers it open, so it counts through the rim radius.
        # (pybullet reports the constraint's force and torque on the parent, the cup: a hanging
        # card gives +0.049 N along the cup's axis, down; on the object they are the opposite)
        applied = p.getConstraintState(att.constraint, physicsClientId=self.client)
        force, torque = [-v for v in applied[:3]], [-v for v in applied[3:6]]
        loads = seal_loads(force, torque, lever, (r[2], r[5], r[8]), self.params.cup_radius_m)
        peel = loads.peel
        if loads.along > 0 and self._on_support(att.body):
            peel = 0.0  # pressed onto a support (the table), the object cannot turn into it
        # the seal opens under a pull-off and a peel at the rim, against the vacuum's force;
        # it slides under a shear, against the lip's friction (a suction gripper's two loads)
        att.pull = max(0.0, -loads.along) + peel
        att.shear = loads.shear
        # the rubber cup and the air in it smooth the load: a one-step spike of the solver's
        # constraint force (4 ms) does not open a seal, a sustained pull does
        smooth = 1.0 - math.exp(-dt / self.params.seal_response_s)
        att.load += (att.pull - att.load) * smooth
        att.shear_load += (att.shear - att.shear_load) * smooth
        slides = att.shear_load > self.params.friction * hold
        if drift > self.params.detach_distance_m or att.load > hold or slides:
            self.release(broken=True)

    def _on_support(self, body: int) -> bool:
        """Whether ``body`` touches something other than the robot (a table, another object)."""
        contacts = p.getContactPoints(bodyA=body, physicsClientId=self.client)
        return any(c[2] != self.robot.id for c in contacts)

    def release(self, broken: bool = False) -> None:
        """Drop the attachment (the object came off or the seal broke)."""
        if self.attachment is not None:
            p.removeConstraint(self.attachment.constraint, physicsClientId=self.client)
            if broken:
                self._broken = (self.attachment.body, self.params.reseal_delay_s)
            self.attachment = None
        if broken:
            self.sealed_body, self.seal_quality = None, 0.0

    @property
    def attached_body(self) -> int | None:
        return self.attachment.body if self.attachment else None
