"""Go_To_Neutral: fold the arm to its carrying pose, planned around what the robot sees."""

from __future__ import annotations

from typing import Any

from actions.neutral import NeutralGoal
from actions.outcomes import MoveOutcome
from states.base import TopState
from states.context import TopContext


class GoToNeutral(TopState):
    """done | failed."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("done", "failed"))

    def step(self, ud: Any) -> str:
        for _ in range(1 + self.ctx.bounds.drive_faults):
            result = self.call(self.ctx.tools.neutral, NeutralGoal())
            self.ctx.note(self.label, result.summary())
            if result.outcome != MoveOutcome.ABORTED:
                break  # a controller fault is transient: the fold is planned again
        if result.outcome != MoveOutcome.SUCCEEDED:
            return self.fail(ud, f"go to neutral: {result.outcome} ({result.reason})")
        return "done"
