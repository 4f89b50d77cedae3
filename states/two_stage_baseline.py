"""The single-stage baseline of the two-stage experiments (seed 000's motivation): parts
picked one at a time straight from the pile, where its depth says they are, with no work
table between.

After the same bare scan of the work table as the two-stage task (where the returnable box
is located while the arm is folded), the robot looks into the bin as the BIN machine does
(the pile's height map, its slices and pick points, highest first: seed 001's and 003's
methods), takes the first pick point, and
comes down onto it with the magnet at a lone part's force (a depth-guided descent, stopped by
the wrist's touch as every descent is); the wrist weighs what came up. One part, or no more
than still wanted, goes on to the box; nothing is another look; more than wanted is put back
into the bin. Shiny parts' depth (60 % lost, half the rest centimetres too deep) and parts
that touch their neighbours are what this baseline meets and the work table avoids.

Chosen with ``settings: {two_stage_pick: from_pile}``; its picks are bounded by the two-stage
task's grabs and paths together, the same number of trips.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from actions.bin_look import BinLookGoal, BinLookResult
from actions.blind_grab import BlindGrabGoal, BlindGrabResult
from actions.outcomes import BinLookOutcome, MotionOutcome, PickOutcome
from actions.release import ReleaseGoal, ReleaseResult
from states.context import TopContext
from states.two_stage_states import (
    BOX_OVER_RIM_M,
    parts_by_weight,
    single_force,
    stand_of,
    weighed,
)
from states.viewpoints import DrivingState

FROM_PILE = "from_pile"


def picks_bound(ctx: TopContext) -> int:
    """The baseline's picks: the two-stage task's trips (its grabs and its paths)."""
    return ctx.bounds.two_stage_grabs + ctx.bounds.two_stage_paths


def pile_target(look: BinLookResult) -> tuple[float, float, float] | None:
    """Where to come down: the look's first pick point, or, where no top could take the
    cup's seal (a magnet needs none; a shiny nut's top is mostly lost depth), the highest
    object's top centre; None where nothing was seen."""
    if look.outcome != BinLookOutcome.SEEN:
        return None
    if look.candidates:
        return tuple(float(v) for v in look.candidates[0].point)
    if not look.objects or look.heights is None:
        return None
    top = max(look.objects, key=lambda b: b.top_m)
    point = look.heights.to_map(top.centroid[None, :], top.top_m)[0]
    return tuple(float(v) for v in point)


class PickFromPile(DrivingState):
    """picked (on the magnet, weighed: no more than still wanted) | missed (nothing seen or
    nothing came up, or more than wanted, put back) | failed (no plan, a stop, the bound)."""

    def __init__(self, ctx: TopContext) -> None:
        keys = ("grabs", "missed_grabs", "grabbed", "held", "empty_force", "single_force_n")
        super().__init__(ctx, ("picked", "missed", "failed"),
                         reads=("bin", "stand_at", "grab_force_n", "part_kg", "wanted",
                                "delivered", *keys),
                         writes=keys)  # fmt: skip

    def step(self, ud: Any) -> str:
        if ud.grabs >= picks_bound(self.ctx):
            return self.fail(ud, f"{ud.grabs} picks from the pile, {ud.delivered}/{ud.wanted} "
                                 "delivered")  # fmt: skip
        model = self.ctx.bins[ud.bin]
        gaze = self.ctx.map.waypoints[ud.stand_at].gaze_in_map()
        look_at = np.asarray(gaze if gaze is not None else (0.0, 0.0, 0.0), float)
        look: BinLookResult = self.call(self.ctx.tools.bin_look,
                                        BinLookGoal(ud.bin, model, look_at))  # fmt: skip
        self.ctx.note(self.label, look.summary(), look)
        ud.grabs = ud.grabs + 1
        point = pile_target(look)
        if point is None:
            return self._missed(ud, f"look: {look.outcome}: {look.reason}")
        force = min(ud.grab_force_n, ud.single_force_n or single_force(ud.part_kg))
        goal = BlindGrabGoal(ud.bin, model, look_at, force, ud.part_kg, target=point,
                             stand=stand_of(self.ctx, ud.stand_at))  # fmt: skip
        grab: BlindGrabResult = self.call(self.ctx.tools.blind_grab, goal)
        self.ctx.note(self.label, {**grab.summary(), "target": point}, grab)
        if grab.outcome != PickOutcome.PICKED:
            return self.fail(ud, f"pick {ud.grabs}: {grab.outcome}: {grab.reason}")
        count = weighed(ud, grab)
        if count == 0:
            ud.single_force_n = min(ud.grab_force_n, 2.0 * force)
            return self._missed(ud, "nothing came up")
        if count > ud.wanted - ud.delivered:
            back = ReleaseGoal(np.zeros(3), BOX_OVER_RIM_M, grab.empty_force,
                               into=(ud.bin, model, look_at),
                               stand=stand_of(self.ctx, ud.stand_at))  # fmt: skip
            put: ReleaseResult = self.call(self.ctx.tools.release, back)
            self.ctx.note(self.label, {"put_back": put.summary()}, put)
            if put.outcome != MotionOutcome.SUCCEEDED:
                return self.fail(ud, f"put back: {put.outcome}: {put.reason}")
            ud.held = parts_by_weight(put.left_kg, ud.part_kg)
            if ud.held > ud.wanted - ud.delivered:
                return self.fail(ud, f"{ud.held} still held after putting back {count}")
            if ud.held == 0:
                return self._missed(ud, f"{count} came up, put back")
        ud.missed_grabs = 0
        return "picked"

    def _missed(self, ud: Any, why: str) -> str:
        ud.missed_grabs = ud.missed_grabs + 1
        if ud.missed_grabs >= self.ctx.bounds.bin_misses:
            return self.fail(ud, f"{ud.missed_grabs} picks in a row came to nothing ({why})")
        self.ctx.tools.robot.set_magnet_force(0.0)
        self.fold_arm()  # the next look sees the pile, and the next plan starts clear of it
        return "missed"
