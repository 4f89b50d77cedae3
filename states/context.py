"""What the TOP states share: the robot's workers and map, fixed for a run (a task's own
progress is its userdata: :mod:`states.task`).

The states know only what the robot knows: its workers, the waypoint map it was given, the
model of its storage box, the settings and the retry bounds. Simulator truth never reaches them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from actions.close_look import gets_close_look
from actions.toolbox import Toolbox
from top_app.planning.fixture_model import FixtureModel
from top_app.planning.scene import StorageBoxModel
from top_app.robot.types import Pose2D


@dataclass(frozen=True)
class Waypoint:
    """A named base pose of the map; ``gaze`` is a point in the robot's base frame to look at."""

    name: str
    pose: Pose2D
    gaze: tuple[float, float, float] | None = None

    def gaze_in_map(self) -> tuple[float, float, float] | None:
        if self.gaze is None:
            return None
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        gx, gy, gz = self.gaze
        return (self.pose.x + c * gx - s * gy, self.pose.y + s * gx + c * gy, gz)


@dataclass(frozen=True)
class RobotMap:
    waypoints: dict[str, Waypoint]
    viewpoints: tuple[str, ...]
    drop_point: str | None = None
    handover_point: str | None = None


@dataclass(frozen=True)
class Bounds:
    """Every retry loop of the machine is bounded: no mission can loop forever."""

    pick_retries: int = 2  # after a collision stop or controller fault: neutral, pick again
    find_again: int = 2  # after a pick that did not hold: back to the viewpoint, find again
    blocked_viewpoints: int = 4  # viewpoint moves that may fail in one task
    box_search_moves: int = 3  # standpoints round the box's expected place, marker unseen
    standpoints: int = 2  # base poses a pick (no plan) or a find (top unseen) suggested, per task
    drive_faults: int = 1  # drives and folds planned again after a controller fault, each
    handover_timeout_s: float = 20.0
    bin_misses: int = 3  # picks from a bin in a row that did not hold, had no plan or stopped
    bin_candidates: int = 6  # pick points of one look tried before the bin is looked into again
    bin_slides: int = 2  # objects slid towards the bin's middle before one is placed
    two_stage_grabs: int = 6  # blind grabs from the bin in one two-stage task
    two_stage_paths: int = 6  # magnet paths over the work table in one two-stage task
    #: a fixture's task (seed 002: 16 bolts, two to five a grab, of which about one lands
    #: alone in the work area here): its blind grabs, and its picks of a single bolt
    fixture_grabs: int = 24
    fixture_picks: int = 40
    fixture_spreads: int = 12  # regions of bolts lying together swept off again
    fixture_topples: int = 24  # bolts standing on their heads pushed over


@dataclass
class TopContext:
    """The fixed part of a run, given to every state at construction."""

    tools: Toolbox
    map: RobotMap
    box: StorageBoxModel | None = None
    #: the bins the robot knows (like its storage box), by name: what a bin task names
    bins: dict[str, StorageBoxModel] = field(default_factory=dict)
    bounds: Bounds = field(default_factory=Bounds)
    #: the fixtures the robot knows (seed 002's block of holes), by name
    fixtures: dict[str, FixtureModel] = field(default_factory=dict)
    #: every worker's feedback and every state's note, for the report and the recording
    on_note: Callable[[str, dict[str, Any], Any], None] | None = None

    def threshold_for(self, label: str) -> float:
        """The detection threshold for ``label`` (the settings'): lower where the close look
        verifies it."""
        s = self.tools.settings
        if gets_close_look(label, s.close_look_below_m):
            return min(s.detection_threshold, s.verified_detection_threshold)
        return s.detection_threshold

    def sure_for(self, label: str) -> float | None:
        """Where the close look verifies ``label`` (its threshold lowered), a detection under
        the settings' own threshold does not end the search while other looks may show a
        surer one: wood grain fires the coin detector at 0.3-0.4 where the real coin, in a
        later look at the rest of the top, scores 0.9 (wild seed 127 try 15)."""
        s = self.tools.settings
        return s.detection_threshold if self.threshold_for(label) < s.detection_threshold else None

    def note(self, source: str, data: dict[str, Any], payload: Any = None) -> None:
        """``payload``: the worker result behind ``data`` (frames, detections, paths)."""
        if self.on_note is not None:
            self.on_note(source, data, payload)
