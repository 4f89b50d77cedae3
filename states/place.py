"""Lay_Down and Handover: what happens to the object after the drive."""

from __future__ import annotations

import math
from collections.abc import Callable
from enum import StrEnum
from typing import Any

from actions.drive import BaseGoal
from actions.handover import HandoverGoal
from actions.lay_down import LayDownGoal
from actions.neutral import NeutralGoal
from actions.outcomes import HandoverOutcome, LayDownOutcome, MoveOutcome
from states.base import TopState
from states.context import TopContext
from top_app.robot.types import Pose2D

#: round the expected place of the box: a quarter turn either way, then the far side
SEARCH_TURNS = (math.pi / 2, -math.pi / 2, math.pi)


class _Placing(TopState):
    """What lay-down and handover share: the thesis's answer to a controller fault or a
    collision stop on the way (neutral, and the same goal again), bounded by
    ``bounds.pick_retries`` and only while the object is still on the cup."""

    #: the worker's outcomes that folding and trying again may mend
    faults: tuple[StrEnum, ...] = ()

    def __init__(self, ctx: TopContext, outcomes: tuple[str, ...]) -> None:
        super().__init__(
            ctx, outcomes, reads=("planning_wall_s",), writes=("place", "planning_wall_s")
        )

    def after_faults(self, ud: Any, result: Any, again: Callable[[], Any]) -> Any:
        ud.planning_wall_s += result.planning_wall_s
        for _ in range(self.ctx.bounds.pick_retries):
            if result.outcome not in self.faults:
                break
            if not self.ctx.tools.robot.suction().sucked:
                break  # nothing left to place: the failure stands
            self.ctx.note(self.label, {"retry": result.outcome, "reason": result.reason})
            self.call(self.ctx.tools.neutral, NeutralGoal())
            result = again()
            ud.planning_wall_s += result.planning_wall_s
        return result


class LayDown(_Placing):
    """placed | failed.

    The box is looked for where the drop point looks (its gaze); when neither its marker nor
    its shape is seen from there, the robot walks round that place, ``SEARCH_TURNS`` of the
    circle at the drop point's distance, and looks again (``bounds.box_search_moves``)."""

    faults = (LayDownOutcome.ABORTED, LayDownOutcome.COLLISION)

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("placed", "failed"))

    def step(self, ud: Any) -> str:
        if self.ctx.box is None:
            return self.fail(ud, "lay_down: the robot has no storage box model")
        expected = self._expected()
        goal = LayDownGoal(self.ctx.box, expected=expected)
        result = self.call(self.ctx.tools.lay_down, goal)
        moves = self._search_poses(expected) if expected is not None else []
        for k, pose in enumerate(moves[: self.ctx.bounds.box_search_moves]):
            if result.outcome != LayDownOutcome.BOX_NOT_FOUND:
                break
            self.ctx.note(self.label, {"box_search": k + 1, "to": [pose.x, pose.y]})
            moved = self.call(self.ctx.tools.base, BaseGoal(pose, f"box search {k + 1}"))
            if moved.outcome == MoveOutcome.SUCCEEDED:
                result = self.call(self.ctx.tools.lay_down, goal)
        result = self.after_faults(ud, result, lambda: self.call(self.ctx.tools.lay_down, goal))
        ud.place = result.summary()
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome != LayDownOutcome.PLACED:
            return self.fail(ud, f"lay_down: {result.outcome} ({result.reason})")
        return "placed"

    def _expected(self) -> tuple[float, float] | None:
        """Where the drop point looks: the robot's idea of where its box stands."""
        m = self.ctx.map
        wp = m.waypoints.get(m.drop_point or "")
        gaze = wp.gaze_in_map() if wp is not None else None
        return None if gaze is None else (gaze[0], gaze[1])

    def _search_poses(self, expected: tuple[float, float]) -> list[Pose2D]:
        """Standpoints round the expected place at the robot's distance from it, facing it."""
        here = self.ctx.tools.robot.base_pose()
        cx, cy = expected
        r = max(math.hypot(here.x - cx, here.y - cy), 0.55)
        bearing = math.atan2(here.y - cy, here.x - cx)
        out = []
        for turn in SEARCH_TURNS:
            a = bearing + turn
            x, y = cx + r * math.cos(a), cy + r * math.sin(a)
            out.append(Pose2D(x, y, math.atan2(cy - y, cx - x)))
        return out


class Handover(_Placing):
    """handed_over | failed (nobody took it within the timeout, or the arm could not get
    there, also after folding and trying again on a fault)."""

    faults = (HandoverOutcome.ABORTED, HandoverOutcome.COLLISION)

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("handed_over", "failed"))

    def step(self, ud: Any) -> str:
        goal = HandoverGoal(timeout_s=self.ctx.bounds.handover_timeout_s)
        result = self.call(self.ctx.tools.handover, goal)
        result = self.after_faults(ud, result, lambda: self.call(self.ctx.tools.handover, goal))
        ud.place = result.summary()
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome != HandoverOutcome.HANDED_OVER:
            return self.fail(ud, f"handover: {result.outcome} ({result.reason})")
        return "handed_over"
