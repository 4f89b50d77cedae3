"""Thinking on the robot's clock: what the software's thinking cost, by kind, in robot seconds.

A robot stands still while its software detects, localises or plans. The software charges each
piece of thinking to the robot (:meth:`top_app.robot.interface.Robot.think`) as seconds derived
from the work done (collision checks, IK iterations, frames, calls) at stated rates, never from
a wall-clock measurement, so a seed gives the same robot time on any machine, busy or idle. The
simulator holds the robot still for the charged time; real hardware, whose clock runs on its
own while the computer thinks, passes no extra time. The log says how much was charged, for
the reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum


class Thought(StrEnum):
    """The kinds of thinking charged, the words the reports show."""

    DETECTION = "detection"  # the detector on one head frame
    LOCALISATION = "localisation"  # an object's pose from its mask and depth
    TABLE = "table"  # a table top fitted to a depth frame
    COVERAGE = "coverage"  # a look's share of a table top marked as seen
    SCENE = "scene"  # the planning scene from a depth frame: table, voxels, hidden space
    MARKER = "marker"  # ArUco markers and their poses in one frame
    BOX_SHAPE = "box_shape"  # the storage box found by its shape in depth
    CLOSE_LOOK = "close_look"  # the hand camera's fix of an object
    KNEE_SPACE = "knee_space"  # the free space under a table's edge carved from depth
    BIN = "bin"  # a pile's height map, its slices, blobs and pick points
    REGISTRATION = "registration"  # one object's pose in a bin from its model (ICP)
    PLANNING = "planning"  # collision checks: motion planning, straight moves, IK goal checks
    IK = "ik"  # inverse-kinematics iterations (a Jacobian and a damped least-squares step)


@dataclass
class ThinkingLog:
    """Robot seconds charged so far, in total and by kind (plain data for the reports)."""

    total_s: float = 0.0
    by_kind: dict[Thought, float] = field(default_factory=dict)
    calls: dict[Thought, int] = field(default_factory=dict)

    def add(self, kind: Thought, seconds: float) -> None:
        self.total_s += seconds
        self.by_kind[kind] = self.by_kind.get(kind, 0.0) + seconds
        self.calls[kind] = self.calls.get(kind, 0) + 1

    def snapshot(self) -> dict[str, float]:
        """Seconds by kind (in :class:`Thought`'s order), to subtract a later one from."""
        return {str(k): self.by_kind[k] for k in Thought if k in self.by_kind}
