"""Find_Object: detect and localise the task's object from where the robot stands."""

from __future__ import annotations

from typing import Any

from actions.find import FindGoal, FindResult
from states.base import TopState
from states.context import TopContext
from top_app.robot.types import AfterPick


def find_goal(
    ud: Any,
    threshold: float,
    avoid: tuple = (),
    partial: bool = True,
    sure: float | None = None,
    known: Any = None,
) -> FindGoal:
    """What to look for (``ud``'s target), passing over the places already found empty and
    ``avoid`` (the storage box: what lies in it was put there); an object something hides in
    part if ``partial``; detections under ``sure`` only if no look shows a surer one."""
    return FindGoal(
        ud.target,
        threshold=threshold,
        sure=sure,
        known=known,
        ruled_out=tuple(ud.ruled_out),
        avoid=avoid,
        partial=partial,
    )


class FindObject(TopState):
    """found (go and pick it) | found_only (a find task: done) | not_found."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(
            ctx,
            ("found", "found_only", "not_found"),
            reads=(
                "target",
                "then",
                "next_viewpoint",
                "ruled_out",
                "standpoints",
                "known",
                "detection_wall_s",
            ),
            writes=("find", "standpoints", "known", "detection_wall_s"),
        )

    def step(self, ud: Any) -> str:
        avoid = tuple(self.ctx.tools.scene.known_regions())  # the storage box, once seen
        threshold = self.ctx.threshold_for(ud.target)
        last_view = ud.next_viewpoint >= len(self.ctx.map.viewpoints)  # none left to try
        sure = self.ctx.sure_for(ud.target)
        goal = find_goal(ud, threshold, avoid, partial=last_view, sure=sure, known=ud.known)
        result: FindResult = self.call(self.ctx.tools.find, goal)
        ud.known = None  # once: a pick from here that fails again suggests its own
        ud.detection_wall_s += result.detection_wall_s
        ud.find = result
        self.ctx.note(self.label, result.summary(), result)
        if not result.found:
            seen = f" (saw {', '.join(result.instead)})" if result.instead else ""
            ud.failure = f"not_found{seen}"  # what was seen instead tells a confusion
            if result.standpoint is not None and result.unseen_at is not None:
                at = tuple(float(v) for v in result.unseen_at)
                # to see the rest of the top from there
                ud.standpoints = (*ud.standpoints, (result.standpoint, at))
            return "not_found"
        ud.failure = None
        return "found_only" if ud.then == AfterPick.FIND else "found"
