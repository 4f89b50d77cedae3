"""The HSR-like robot as a pybullet body: joints, limits, frames and motor commands.

pybullet reads the URDF limits but enforces none of them, and ignores ``<mimic>``: this class
applies the speed and effort limits on every command and drives ``torso_lift_joint`` at half of
``arm_lift_joint``, as the HSR's torso follows its arm lift.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p

from top_app.robot.description import CONTROLLED, MIMIC_OF, MIMIC_RATIO, TORSO, URDF

ROBOT_COLLISION_GROUP = 1 << 5  # rays that must ignore the robot use RAY_MASK_WORLD
RAY_MASK_WORLD = 0xFFFF & ~ROBOT_COLLISION_GROUP
HEAD_OVER_TORSO = (("head_tilt_link", "torso_lift_link"), ("head_pan_link", "torso_lift_link"))
LOAD_FLAGS = p.URDF_USE_SELF_COLLISION | p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER


@dataclass(frozen=True)
class JointLimits:
    lower: float
    upper: float
    velocity: float
    effort: float
    continuous: bool

    def clamp(self, q: float) -> float:
        return q if self.continuous else min(max(q, self.lower), self.upper)


class RobotBody:
    """One loaded robot in one pybullet client."""

    def __init__(self, client: int, urdf: Path = URDF) -> None:
        self.client = client
        self.id = p.loadURDF(str(urdf), useFixedBase=True, flags=LOAD_FLAGS, physicsClientId=client)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"base_footprint_root": -1}
        self.limits: dict[str, JointLimits] = {}
        for i in range(p.getNumJoints(self.id, physicsClientId=client)):
            info = p.getJointInfo(self.id, i, physicsClientId=client)
            name, kind, link = info[1].decode(), info[2], info[12].decode()
            self.link_index[link] = i
            if kind == p.JOINT_FIXED:
                continue
            self.joint_index[name] = i
            lo, hi = float(info[8]), float(info[9])
            self.limits[name] = JointLimits(
                lo, hi, float(info[11]), float(info[10]), continuous=hi < lo
            )
        missing = [j for j in (*CONTROLLED, TORSO) if j not in self.joint_index]
        if missing:
            raise RuntimeError(f"{urdf}: robot model lacks joints {missing}")
        self._indices = [self.joint_index[j] for j in (*CONTROLLED, TORSO)]
        for j in self._indices:  # no default velocity motors fighting the position control
            p.setJointMotorControl2(self.id, j, p.VELOCITY_CONTROL, force=0, physicsClientId=client)
        for link in self.link_index.values():
            p.setCollisionFilterGroupMask(
                self.id, link, ROBOT_COLLISION_GROUP, 0xFFFF, physicsClientId=client
            )
        # the head turns over the torso: the model's boxes of the two met where the head looks
        # steeply down and pans (tilted to -0.99 rad the pan stopped at 0.165 rad at 106 N,
        # and the marker search over a low bench never turned the head), which the real
        # HSR's head, its shell clear of the torso, does not
        for a, b in HEAD_OVER_TORSO:
            p.setCollisionFilterPair(self.id, self.id, self.link_index[a], self.link_index[b],
                                     0, physicsClientId=client)  # fmt: skip
        wrist = self.link_index["hand_palm_link"]
        p.enableJointForceTorqueSensor(self.id, wrist, True, physicsClientId=client)
        self.targets = np.zeros(len(CONTROLLED))

    # -- state ---------------------------------------------------------------------------------
    def positions(self) -> np.ndarray:
        states = p.getJointStates(self.id, self._indices[:-1], physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def velocities(self) -> np.ndarray:
        states = p.getJointStates(self.id, self._indices[:-1], physicsClientId=self.client)
        return np.array([s[1] for s in states])

    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion (x, y, z, w) of a link's URDF frame."""
        index = self.link_index[link]
        if index == -1:
            pos, quat = p.getBasePositionAndOrientation(self.id, physicsClientId=self.client)
        else:
            state = p.getLinkState(
                self.id, index, computeForwardKinematics=True, physicsClientId=self.client
            )
            pos, quat = state[4], state[5]
        return np.array(pos), np.array(quat)

    def palm_wrench(self) -> tuple[np.ndarray, np.ndarray]:
        """Reaction force and torque at the wrist-to-hand joint (the F/T sensor)."""
        reaction = p.getJointState(
            self.id, self.link_index["hand_palm_link"], physicsClientId=self.client
        )[2]
        return np.array(reaction[:3]), np.array(reaction[3:])

    # -- commands --------------------------------------------------------------------------------
    def reset(self, positions: dict[str, float]) -> None:
        """Teleport joints (scene set-up only, never during a run)."""
        for name, q in positions.items():
            p.resetJointState(self.id, self.joint_index[name], q, 0.0, physicsClientId=self.client)
        if MIMIC_OF in positions:
            p.resetJointState(
                self.id,
                self.joint_index[TORSO],
                MIMIC_RATIO * positions[MIMIC_OF],
                0.0,
                physicsClientId=self.client,
            )
        self.targets = self.positions()

    def command(self, targets: np.ndarray, velocities: np.ndarray | None = None) -> None:
        """Position targets for the controlled joints, within limits, at limited speed."""
        clamped = np.array(
            [self.limits[n].clamp(float(q)) for n, q in zip(CONTROLLED, targets, strict=True)]
        )
        self.targets = clamped
        lift = clamped[CONTROLLED.index(MIMIC_OF)]
        all_targets = [*clamped, MIMIC_RATIO * lift]
        names = (*CONTROLLED, TORSO)
        for k, (name, j, q) in enumerate(zip(names, self._indices, all_targets, strict=True)):
            lim = self.limits[name]
            kwargs = {}
            if velocities is not None and k < len(CONTROLLED):
                kwargs["targetVelocity"] = float(
                    np.clip(velocities[k], -lim.velocity, lim.velocity)
                )
            p.setJointMotorControl2(
                self.id,
                j,
                p.POSITION_CONTROL,
                targetPosition=float(q),
                force=lim.effort,
                maxVelocity=lim.velocity,
                positionGain=0.3,
                velocityGain=1.0,
                physicsClientId=self.client,
                **kwargs,
            )

    def hold(self) -> None:
        """Hold the current positions (after a stop or a controller fault)."""
        self.command(self.positions())
