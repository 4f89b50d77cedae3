"""Plain data that crosses the robot interface: poses, sensor readings, trajectories, results.

Nothing here knows about pybullet; a real HSR driver would fill the same types from its
topics. Angles are radians, lengths metres, quaternions (x, y, z, w) as scipy uses them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np
from scipy.spatial.transform import Rotation


class AfterPick(StrEnum):
    """What a task does with its object once it is picked; FIND: a find-only task."""

    LAY_DOWN = "lay_down"
    HANDOVER = "handover"
    HOLD = "hold"
    FIND = "find"


@dataclass(frozen=True)
class Pose2D:
    """A base pose in the map frame."""

    x: float
    y: float
    yaw: float

    def distance_to(self, other: Pose2D) -> float:
        return math.hypot(other.x - self.x, other.y - self.y)


@dataclass(frozen=True)
class Pose:
    """A 6-DoF pose: ``position`` (3,) and ``quaternion`` (x, y, z, w)."""

    position: np.ndarray
    quaternion: np.ndarray

    @property
    def rotation(self) -> Rotation:
        return Rotation.from_quat(self.quaternion)

    def matrix(self) -> np.ndarray:
        """4x4 homogeneous transform from this frame to its parent."""
        m = np.eye(4)
        m[:3, :3] = self.rotation.as_matrix()
        m[:3, 3] = self.position
        return m

    @property
    def heading(self) -> float:
        """Direction of this frame's x axis in the parent's x-y plane (rad): the yaw of an
        upright thing such as a box seen by its marker, or a table top."""
        x = self.rotation.apply([1.0, 0.0, 0.0])
        return math.atan2(float(x[1]), float(x[0]))

    def transform_points(self, points: np.ndarray) -> np.ndarray:
        """Map (N, 3) points from this frame into the parent frame."""
        return points @ self.rotation.as_matrix().T + self.position

    @staticmethod
    def from_matrix(m: np.ndarray) -> Pose:
        return Pose(np.array(m[:3, 3], dtype=float), Rotation.from_matrix(m[:3, :3]).as_quat())


@dataclass(frozen=True)
class CameraInfo:
    """Pinhole intrinsics and the valid depth range of a camera."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    near: float
    far: float

    def scaled(self, width: int, height: int) -> CameraInfo:
        sx, sy = width / self.width, height / self.height
        return CameraInfo(
            width,
            height,
            self.fx * sx,
            self.fy * sy,
            self.cx * sx,
            self.cy * sy,
            self.near,
            self.far,
        )

    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])


@dataclass(frozen=True)
class CameraFrame:
    """One camera image. ``depth`` is metres along the optical axis, NaN where the sensor
    returned nothing (out of range, shiny surfaces); None for an RGB-only camera.
    ``pose`` is the optical frame (z forward, x right, y down) in the map frame, as the
    robot's kinematics and odometry give it. ``dropped`` marks a frame the sensor failed to
    deliver (its images are then empty)."""

    rgb: np.ndarray
    depth: np.ndarray | None
    info: CameraInfo
    pose: Pose
    stamp: float
    dropped: bool = False


@dataclass(frozen=True)
class Wrench:
    """Force (N) and torque (N m) measured by the wrist sensor, in the sensor frame."""

    force: np.ndarray
    torque: np.ndarray
    stamp: float


@dataclass(frozen=True)
class SuctionReading:
    """``sucked`` is the HSR's boolean pressure sensor; ``vacuum`` (0..1) is the level behind
    it, which the real robot does not expose but a simulator can."""

    commanded: bool
    sucked: bool
    vacuum: float
    stamp: float


@dataclass(frozen=True)
class JointState:
    names: tuple[str, ...]
    positions: np.ndarray
    velocities: np.ndarray
    stamp: float

    def __getitem__(self, name: str) -> float:
        return float(self.positions[self.names.index(name)])

    def as_dict(self) -> dict[str, float]:
        return {n: float(p) for n, p in zip(self.names, self.positions, strict=True)}


@dataclass(frozen=True)
class JointTrajectory:
    """Positions of ``joint_names`` at ``times`` (seconds from the start, increasing).

    Base joints (``base_x_joint``, ``base_y_joint``, ``base_yaw_joint``) may be part of it:
    the HSR's holonomic base moves as three virtual joints in the map frame.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray  # (len(times), len(joint_names))

    def __post_init__(self) -> None:
        t, q = np.asarray(self.times, float), np.asarray(self.positions, float)
        if q.ndim != 2 or q.shape != (len(t), len(self.joint_names)):
            raise ValueError(
                f"positions must be ({len(t)}, {len(self.joint_names)}), got {q.shape}"
            )
        if len(t) == 0 or np.any(np.diff(t) <= 0) or t[0] < 0:
            raise ValueError("times must be non-negative and strictly increasing")
        if not (np.isfinite(t).all() and np.isfinite(q).all()):
            raise ValueError("a trajectory must not contain NaN or infinite values")

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def sample(self, t: float) -> np.ndarray:
        """Linear interpolation of the positions at time ``t`` (clamped to the ends)."""
        return np.array(
            [np.interp(t, self.times, self.positions[:, j]) for j in range(len(self.joint_names))]
        )


class MotionStatus(StrEnum):
    SUCCEEDED = "succeeded"
    COLLISION = "collision"  # unexpected contact stopped the motion
    STOPPED = "stopped"  # a monitor asked to stop (seal reached, obstacle seen, ...)
    CONTROLLER_FAILURE = "controller_failure"
    CANCELED = "canceled"


class StopCause(StrEnum):
    """Why a monitor stopped a motion: what the caller waited for, or something in the way.
    The values are the words reports have always shown."""

    SEALED = "sealed"  # the pressure sensor reads a seal (the pick's descent)
    TOUCHED = "touched"  # the wrist felt the surface it was lowered onto
    RELEASED = "released"  # the seal went after the suction was switched off
    GONE = "gone"  # the seal went after a stop near a person (they took it)
    TAKEN = "taken"  # the seal went while offering, before the robot let go
    PULLED = "pulled"  # a person pulls at the offered object
    CONTACT = "unexpected contact"  # the wrist force changed: the arm met something
    OBSTACLE = "obstacle on the path"  # the path watch saw something new in the way

    @property
    def in_the_way(self) -> bool:
        """Whether the motion met something (a collision to the states), rather than reached
        what its caller waited for."""
        return self in (StopCause.CONTACT, StopCause.OBSTACLE)


@dataclass(frozen=True)
class Stop:
    """A monitor's request to stop: the cause decides, the detail is for people. ``str()``
    is the reason text a motion result carries ("obstacle on the path: 25 new ...")."""

    cause: StopCause
    detail: str = ""

    def __str__(self) -> str:
        return f"{self.cause}: {self.detail}" if self.detail else str(self.cause)


@dataclass(frozen=True)
class MotionResult:
    status: MotionStatus
    duration: float
    reason: str = ""
    contacts: tuple[str, ...] = field(default=())
    stop: Stop | None = None  # the monitor's stop, for a STOPPED motion

    @property
    def succeeded(self) -> bool:
        return self.status is MotionStatus.SUCCEEDED
