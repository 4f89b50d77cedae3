"""The abstract robot: everything states and workers may ask of the HSR.

Calls that move the robot block until the motion ends and return a :class:`MotionResult`; a
``monitor`` is called at every control tick and may stop the motion with a :class:`Stop` (the
pick's descent stops when the pressure sensor reports a seal), and a ``cancel`` event stops it
promptly (a worker's cancel). Time passes on :attr:`clock`; in the simulator that is simulated
time, advanced only while the robot moves or waits, so runs are deterministic.

The simulator implements this in :mod:`top_app.sim.sim_robot`; a real HSR driver could
implement it over ROS. Neither states nor workers may import the implementation.
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence

import numpy as np

from top_app.engine.clock import Clock
from top_app.robot.description import ARM_JOINTS, BASE_JOINTS, BASE_X, BASE_Y, BASE_YAW, HEAD_JOINTS
from top_app.robot.thinking import ThinkingLog, Thought
from top_app.robot.tools import SUCTION, Tool
from top_app.robot.types import (
    CameraFrame,
    JointState,
    JointTrajectory,
    MotionResult,
    Pose,
    Pose2D,
    Stop,
    SuctionReading,
    Wrench,
)

#: a monitor returns why to stop (its cause decides, its text is the result's reason), or None
Monitor = Callable[["Robot"], Stop | None]


class Robot(ABC):
    """An HSR-like mobile manipulator with a suction cup."""

    #: arm and head joints the robot controls, besides the three virtual base joints
    ARM_JOINTS = ARM_JOINTS
    HEAD_JOINTS = HEAD_JOINTS
    BASE_JOINTS = BASE_JOINTS

    @property
    @abstractmethod
    def clock(self) -> Clock:
        """The robot's clock (simulated time in the simulator)."""

    def now(self) -> float:
        return self.clock.now()

    # -- thinking ----------------------------------------------------------------------------
    @property
    def thinking(self) -> ThinkingLog:
        """What the software's thinking has cost so far (see :meth:`think`)."""
        log = self.__dict__.get("_thinking_log")
        if log is None:
            log = self.__dict__["_thinking_log"] = ThinkingLog()
        return log

    def think(self, kind: Thought, seconds: float) -> float:
        """Charge ``seconds`` of thinking (derived from the work done, never measured) to the
        robot's time: the robot stands still, holding its pose, while its software thinks.
        The seconds that passed, as logged in :attr:`thinking`."""
        if not seconds >= 0.0:
            raise ValueError(f"think: seconds must be >= 0, got {seconds}")
        if seconds == 0.0:
            return 0.0
        passed = self._pass_thinking_time(seconds)
        self.thinking.add(kind, passed)
        return passed

    def _pass_thinking_time(self, seconds: float) -> float:
        """Let the charged time pass on :attr:`clock`; the seconds that passed. Real hardware
        passes none (its clock ran while the computer thought), so it charges them as they
        are; a simulator, whose clock stands still while the software runs, holds the robot
        still for them."""
        return seconds

    # -- state -----------------------------------------------------------------------------------
    @abstractmethod
    def joint_state(self) -> JointState:
        """Positions and velocities of every controlled joint, base joints included."""

    @abstractmethod
    def base_pose(self) -> Pose2D:
        """Odometry: the base pose in the map frame."""

    @abstractmethod
    def link_pose(self, link: str) -> Pose:
        """Pose of a named robot frame in the map frame, from joint states and odometry."""

    # -- sensors ---------------------------------------------------------------------------------
    @abstractmethod
    def head_rgbd(self, resolution: tuple[int, int] | None = None) -> CameraFrame:
        """One frame of the head RGB-D camera; ``resolution`` (width, height) asks for a
        smaller image, as the execution monitor does to watch the path at 10 Hz."""

    @abstractmethod
    def hand_camera(self) -> CameraFrame:
        """One frame of the palm camera (RGB only)."""

    @abstractmethod
    def wrist_wrench(self) -> Wrench:
        """The wrist force/torque sensor."""

    @abstractmethod
    def suction(self) -> SuctionReading:
        """The suction command and the pressure sensor."""

    @property
    def tool(self) -> Tool:
        """The vacuum tool on the hand (its lip and holding force): the HSR's cup unless the
        robot was built with another."""
        return SUCTION

    # -- commands --------------------------------------------------------------------------------
    @abstractmethod
    def set_suction(self, on: bool) -> None:
        """Switch the suction pump on or off."""

    def set_magnet_force(self, newtons: float) -> None:
        """Drive the electromagnet on the hand to ``newtons`` (0 switches it off; at most its
        ``tool.hold_n``). Set per stage (seed 002): high for a blind grab into a pile, just
        above one part's weight to take one. Only a robot whose tool is a magnet has one."""
        raise NotImplementedError(f"the robot's {self.tool.name} is not a magnet")

    @abstractmethod
    def follow_trajectory(
        self,
        trajectory: JointTrajectory,
        *,
        monitor: Monitor | None = None,
        cancel: threading.Event | None = None,
    ) -> MotionResult:
        """Follow a joint trajectory (base joints included) with position control."""

    @abstractmethod
    def move_joints(
        self,
        targets: dict[str, float],
        *,
        monitor: Monitor | None = None,
        cancel: threading.Event | None = None,
    ) -> MotionResult:
        """Move the named joints to ``targets`` at their speed limits, in a straight line."""

    def move_base(
        self, pose: Pose2D, *, monitor: Monitor | None = None, cancel: threading.Event | None = None
    ) -> MotionResult:
        """Drive the holonomic base straight to ``pose`` (map frame), turning on the way."""
        return self.move_joints(
            {BASE_X: pose.x, BASE_Y: pose.y, BASE_YAW: pose.yaw},
            monitor=monitor,
            cancel=cancel,
        )

    @abstractmethod
    def gaze_at(
        self, point: Sequence[float] | np.ndarray, *, cancel: threading.Event | None = None
    ) -> MotionResult:
        """Turn the head so the RGB-D camera looks at ``point`` (map frame)."""

    @abstractmethod
    def wait(
        self,
        seconds: float,
        *,
        monitor: Monitor | None = None,
        cancel: threading.Event | None = None,
    ) -> MotionResult:
        """Let ``seconds`` pass holding the current pose."""
