"""LOOK_AT_FIXTURE: the hand camera over seed 002's fixture (:mod:`actions.fixture_look`).

The first look, before any bolt goes in, finds the open holes, corrects the fixture's pose in
the planning scene and keeps its picture. Each later look, after an insertion or a bolt lost
in the search, tells the holes that hold a seated bolt from those still open and those
something else covers (a bolt lying on the block, one fallen into a hole on its head): the
robot counts only the seated ones as filled, and lets bolts only into open ones.
"""

from __future__ import annotations

from typing import Any

from actions.fixture_look import FixtureLookGoal, FixtureLookResult
from actions.outcomes import MotionOutcome
from states.context import TopContext
from states.two_stage_states import stand_of
from states.viewpoints import DrivingState


class LookAtFixture(DrivingState):
    """bare (the first look) | checked (a later one) | failed (the fixture not in view)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("bare", "checked", "failed"),
                         reads=("into", "fixture_q", "fixture_rgb", "holes_unseen", "table_stand",
                                "part_height_m"),
                         writes=("fixture_q", "fixture_rgb", "holes_unseen", "holes_done",
                                 "holes_open", "holes_covered", "delivered"))  # fmt: skip

    def step(self, ud: Any) -> str:
        goal = FixtureLookGoal(ud.into, self.ctx.fixtures[ud.into], ud.part_height_m,
                               q=ud.fixture_q, bare_rgb=ud.fixture_rgb,
                               stand=stand_of(self.ctx, ud.table_stand))  # fmt: skip
        look: FixtureLookResult = self.call(self.ctx.tools.fixture_look, goal)
        self.ctx.note(self.label, look.summary(), look)
        if look.outcome != MotionOutcome.SUCCEEDED:
            return self.fail(ud, f"{look.outcome}: {look.reason}")
        if ud.fixture_q is None:
            ud.fixture_q, ud.fixture_rgb = look.q, look.rgb
            ud.holes_open = look.of_state("open")
            ud.holes_unseen = tuple(h.index for h in look.holes if h.state != "open")
            return "bare"
        # a hole not seen open in the bare look is not one to let a bolt into
        ud.holes_open = tuple(k for k in look.of_state("open") if k not in ud.holes_unseen)
        seated = look.of_state("seated")
        ud.holes_done, ud.holes_covered = seated, look.of_state("covered")
        ud.delivered = len(seated)
        return "checked"
