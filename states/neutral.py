"""Go_To_Neutral: fold the arm to its carrying pose, planned around what the robot sees."""

from __future__ import annotations

from typing import Any

from actions.neutral import NeutralGoal
from actions.outcomes import MoveOutcome
from states.base import TopState
from states.context import TopContext


class GoToNeutral(TopState):
    """done | failed (the fold failed; or, folding a load, the pressure sensor read true
    before it and false after: the object was swept off against what stood beside it. The
    task ends there rather than carry an empty cup to the drop point (wild seed 157 try 10
    called the empty cup handed over); picking it again where it fell, tipped against the
    clutter, pressed the cup into it at 100 N)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("done", "failed"))

    def step(self, ud: Any) -> str:
        held = self.ctx.tools.robot.suction().sucked
        for _ in range(1 + self.ctx.bounds.drive_faults):
            result = self.call(self.ctx.tools.neutral, NeutralGoal())
            self.ctx.note(self.label, result.summary())
            if result.outcome != MoveOutcome.ABORTED:
                break  # a controller fault is transient: the fold is planned again
        if result.outcome != MoveOutcome.SUCCEEDED:
            return self.fail(ud, f"go to neutral: {result.outcome} ({result.reason})")
        if held and not self.ctx.tools.robot.suction().sucked:
            return self.fail(ud, "dropped: the pressure sensor reads false after the fold")
        return "done"
