"""The hand camera over seed 002's fixture, square to its top, its optical axis on the holes'
middle (:mod:`top_app.perception.fixture_holes` says what it sees).

The first look, before any bolt goes in, finds the open holes and corrects the pose the
marker gave in the planning scene (the holes' fit is a fraction of a millimetre; the marker's,
one or two, more than the shank's clearance), and returns the picture and the joint
configuration it was taken from. A later look, from the same configuration, returns each
hole's state against that picture: seated, open, or covered by something else.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from actions.outcomes import MotionOutcome
from actions.work_table import ScanGoal, TableScanWorker
from actions.worker import GoalContext
from top_app.perception.fixture_holes import HoleView, corrected_pose, hole_states, open_holes
from top_app.planning.fixture_model import FixtureModel

#: the magnet's face this high over the block's top for the look (the camera some 5 cm
#: higher): a hole's 7 mm is ten pixels of the hand camera, all sixteen in the picture, the
#: far walls of the outer ones in view
LOOK_HEIGHT_M = 0.10


@dataclass(frozen=True)
class FixtureLookGoal:
    fixture: str  # its name: its located pose is the planning scene's
    model: FixtureModel
    head_d_m: float  # a bolt's head's diameter: what a seated one covers
    #: the first look's configuration and picture (None: this is the first look)
    q: tuple[float, ...] | None = None
    bare_rgb: Any = None
    stand: tuple[float, float] | None = None  # the waypoint the base keeps near (map x, y)


@dataclass
class FixtureLookResult:
    outcome: MotionOutcome
    reason: str = ""
    holes: list[HoleView] = field(default_factory=list)
    q: tuple[float, ...] | None = None
    rgb: Any = None  # the picture (kept by the caller after the first look)
    moved_mm: float | None = None  # the first look: how far its fit moved the farthest hole

    def summary(self) -> dict:
        return {"outcome": self.outcome, "reason": self.reason, "moved_mm": self.moved_mm,
                "holes": [h.summary() for h in self.holes]}  # fmt: skip

    def of_state(self, state: str) -> tuple[int, ...]:
        return tuple(h.index for h in self.holes if h.state == state)


class FixtureLookWorker(TableScanWorker):
    action = "fixture_look"

    def run(self, goal: FixtureLookGoal, ctx: GoalContext) -> FixtureLookResult:  # type: ignore[override]
        located = self.scene.bins.get(goal.fixture)
        if located is None:
            return FixtureLookResult(MotionOutcome.NO_PLAN, f"{goal.fixture}: not located")
        model, pose = goal.model, located[1]
        holes, top_z = model.hole_tops(pose), model.top_z(pose)
        middle = holes.mean(axis=0)
        first = goal.q is None
        scan = super().run(
            ScanGoal((float(middle[0]), float(middle[1])), LOOK_HEIGHT_M,
                     q=None if first else np.asarray(goal.q, float), table_z=top_z,
                     stand=goal.stand, centre_view=True),
            ctx,
        )  # fmt: skip
        if scan.outcome != MotionOutcome.SUCCEEDED or scan.frame is None:
            return FixtureLookResult(scan.outcome, f"fixture look: {scan.reason}")
        q = tuple(float(v) for v in scan.q)
        if not first:
            seen = hole_states(scan.frame, goal.bare_rgb, holes, model.hole_m, goal.head_d_m,
                               top_z)  # fmt: skip
            return FixtureLookResult(MotionOutcome.SUCCEEDED, holes=seen, q=q,
                                     rgb=scan.frame.rgb)  # fmt: skip
        seen = open_holes(scan.frame, holes, model.hole_m, top_z)
        better = corrected_pose(pose, holes, seen)
        moved = None
        if better is not None:
            self.scene.set_bin(goal.fixture, model, better)
            shift = model.hole_tops(better)[:, :2] - holes[:, :2]
            moved = round(1e3 * float(np.hypot(*shift.T).max()), 2)
        return FixtureLookResult(MotionOutcome.SUCCEEDED, holes=seen, q=q, rgb=scan.frame.rgb,
                                 moved_mm=moved)  # fmt: skip
