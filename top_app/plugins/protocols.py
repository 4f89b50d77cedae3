"""What a plug-in must offer: one protocol per kind, and the query a planner plug-in gets.

A plug-in is a class with a constructor that takes no arguments; TOP builds one per run.

* A detector (``settings: {detector: mod:Class}``) has ``detect(rgb, threshold)``: ``rgb`` is
  the head camera's HxWx3 uint8 image; it returns detections (objects with ``label``: a class
  name the mission's tasks ask for, e.g. card, box, coin; ``score`` in [0, 1]; ``box``: x0, y0,
  x1, y1 in pixels; ``mask``: an HxW bool array), best first, none under ``threshold``. The
  robot locates each one from the depth under its mask, as with the shipped detector.
* A grasp chooser (``grasp_chooser: mod:Class``) has ``candidates(estimate, robot_xy)``: the
  object's estimate (:class:`top_app.perception.localize.ObjectEstimate`: the top's centre,
  normal, yaw and extent in the map frame) and where the base stands; it returns
  :class:`actions.grasps.Grasp` values, the first to try first. The pick plans them in turn.
* A planner (``planner: mod:Class``) has ``plan(query)``: a :class:`PlanningQuery`; it returns
  a path of configurations (each ``len(query.joints)`` values, from ``query.start`` to
  ``query.goal``) or None. TOP checks the path's ends and every segment against the planning
  scene before the robot moves it (reason ``plugin_path`` if it collides).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class DetectorPlugin(Protocol):
    def detect(self, rgb: np.ndarray, threshold: float) -> Sequence[Any]: ...


@runtime_checkable
class GraspChooserPlugin(Protocol):
    def candidates(self, estimate: Any, robot_xy: np.ndarray) -> Sequence[Any]: ...


@dataclass(frozen=True)
class PlanningQuery:
    """One planning problem in the moving joints' space (``joints``: base x, y, yaw, then the
    arm's), with the planning scene behind two checks.

    ``is_free`` and ``motion_free`` are the only way to the scene; each configuration they
    check spends one of ``budget_checks``, and ``spent()`` says when they are gone (a plan
    that goes on far past it is broken off and fails as ``timeout``). ``lower`` and
    ``upper`` bound where the robot may go (the base within a margin of start and goal);
    ``weights`` is the joint-space metric (m per unit at the hand) and ``resolution`` the
    weighted step at which ``motion_free`` checks a segment. ``seed`` seeds any randomness: the
    same seed must give the same path."""

    joints: tuple[str, ...]
    start: np.ndarray
    goal: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    weights: np.ndarray
    resolution: float
    seed: int
    budget_checks: int
    is_free: Callable[[np.ndarray], bool]
    motion_free: Callable[[np.ndarray, np.ndarray], bool]
    spent: Callable[[], bool]


@runtime_checkable
class PlannerPlugin(Protocol):
    def plan(self, query: PlanningQuery) -> Sequence[Sequence[float]] | None: ...


#: each kind's setting, protocol, and the call its method must accept (for the check)
KINDS: dict[str, tuple[type, str, tuple[str, ...]]] = {
    "detector": (DetectorPlugin, "detect", ("rgb", "threshold")),
    "grasp_chooser": (GraspChooserPlugin, "candidates", ("estimate", "robot_xy")),
    "planner": (PlannerPlugin, "plan", ("query",)),
}
