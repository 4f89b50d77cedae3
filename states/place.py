"""Lay_Down and Handover: what happens to the object after the drive."""

from __future__ import annotations

from actions.handover import HandoverGoal
from actions.lay_down import LayDownGoal
from states.base import TopState
from states.context import TaskRun, TopContext


class LayDown(TopState):
    """placed | failed."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("placed", "failed"))

    def step(self, run: TaskRun) -> str:
        if self.ctx.box is None:
            return run.fail("lay_down: the robot has no storage box model")
        result = self.call(self.ctx.tools.lay_down, LayDownGoal(self.ctx.box))
        run.planning_wall_s += result.planning_wall_s
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome != "placed":
            return run.fail(f"lay_down: {result.outcome} ({result.reason})")
        return "placed"


class Handover(TopState):
    """handed_over | failed (nobody took it within the timeout, or the arm could not get there)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("handed_over", "failed"))

    def step(self, run: TaskRun) -> str:
        goal = HandoverGoal(timeout_s=self.ctx.bounds.handover_timeout_s)
        result = self.call(self.ctx.tools.handover, goal)
        run.planning_wall_s += result.planning_wall_s
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome != "handed_over":
            return run.fail(f"handover: {result.outcome} ({result.reason})")
        return "handed_over"
