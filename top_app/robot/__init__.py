"""The robot interface: what states and workers may ask of a robot, simulated or real."""

from top_app.robot.interface import Monitor, Robot
from top_app.robot.types import (
    CameraFrame,
    CameraInfo,
    JointState,
    JointTrajectory,
    MotionResult,
    MotionStatus,
    Pose,
    Pose2D,
    SuctionReading,
    Wrench,
)

__all__ = [
    "CameraFrame",
    "CameraInfo",
    "JointState",
    "JointTrajectory",
    "Monitor",
    "MotionResult",
    "MotionStatus",
    "Pose",
    "Pose2D",
    "Robot",
    "SuctionReading",
    "Wrench",
]
