"""Seed 002's second stage in the TWO_STAGE machine: a bolt at a time from the work table into
the next free hole of the fixture, the table scanned again after each, and another blind grab
from the bin once no single bolt lies there, until the fixture holds the number asked for or
the bounds are spent.

FIND_BOLT takes the scan's single bolts (:func:`states.two_stage_states.single_bolts`: a
region that is one bolt, its head told from its shank), the one farthest from the other parts
first (the field draws near neighbours along); PICK_BOLT (with ``settings: {bolt_close_look:
true}`` after a closer look by the hand camera from a third of the scan's height) puts the
magnet's face on its head at a force for one bolt; the wrist's weighing says whether one came
up; INSERT_BOLT lets it into the hole, searching round it by touch, and moves away at an angle.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from actions.bolt_look import BoltLookGoal, BoltLookResult
from actions.insert import InsertGoal, InsertResult
from actions.outcomes import MotionOutcome
from actions.topple import ToppleGoal, ToppleResult
from actions.work_table import WORK_RADIUS_M
from states.base import TopState
from states.context import TopContext
from states.two_stage_states import (
    SINGLE_HOLD_FACTOR,
    UNREACHABLE_NEAR_M,
    parts_by_weight,
    reachable,
    stand_of,
    take_up,
)
from states.viewpoints import DrivingState
from top_app.planning.scene import HeldObject

#: the hanging bolt is let into its hole at this many times its weight over the face its head
#: covers flush (0.7 N for an M5 bolt), not the pick's 2 N, whose field reaches the heads in
#: the neighbouring holes (3 mm beyond the face's edge: 0.1 N on a 43 mN bolt). It did not
#: change the shipped mission's gap between the holes the robot took as filled and those
#: that are (11 and 5 at 2 N, 10 and 6 at 0.7 N): docs/two-stage-picking.md
INSERT_HOLD_FACTOR = 1.8


def insert_force(part_kg: float, head_d_m: float, face_r_m: float) -> float:
    share = (head_d_m / 2) ** 2 / face_r_m**2
    return INSERT_HOLD_FACTOR * part_kg * 9.81 / max(share, 1e-3)


def bolt_force(part_kg: float, lying_height_m: float, head_h_m: float, face_r_m: float) -> float:
    """A force for one bolt: ``SINGLE_HOLD_FACTOR`` times its weight over the share of the
    face its head covers lying on its side (its diameter times its height, of the face's
    disc): some 2 N for an M5 bolt, whose field does not reach a neighbour a centimetre off."""
    share = lying_height_m * head_h_m / (math.pi * face_r_m**2)
    return SINGLE_HOLD_FACTOR * part_kg * 9.81 / max(share, 1e-3)


class FindBolt(TopState):
    """standing (a bolt standing on its head: to push over first) | bolt (the one to pick) |
    spread (no single bolt, but bolts lying together: the smallest such region to take up
    and sweep off again) | more_parts (nothing on the table to pick: another grab) | failed
    (the bounds).

    Bolts lying together are seed 002's main failure: neither bolt nor head is told apart,
    and its robot grasped from the box again, so the table filled with pairs. Here such a
    region is taken up at the grab's force and released again with the sweep, which lays
    the chain out along it, before another grab is spent. A bolt standing on its head is
    pushed over before any pick: the field draws it up by its shank's end (head down, for no
    hole) as the face comes down on a neighbour."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("standing", "bolt", "spread", "more_parts", "failed"),
                         reads=("bolts", "regions", "grabs", "picks", "spreads", "unreachable",
                                "delivered", "wanted", "standing", "topples", "toppled_at",
                                "release_at"),
                         writes=("bolt",))  # fmt: skip

    def step(self, ud: Any) -> str:
        bounds = self.ctx.bounds
        if ud.picks >= bounds.fixture_picks:
            return self.fail(ud, f"{ud.picks} picks, {ud.delivered}/{ud.wanted} bolts in")
        standing = [b for b in reachable(ud.standing, ud.unreachable)
                    if not pushed_twice(ud.toppled_at, b["centre"])]  # fmt: skip
        if standing and ud.topples < bounds.fixture_topples:
            others = [r["centre"] for r in ud.regions] + [b["centre"] for b in ud.standing]
            bolt = standing[0]
            push = push_direction(bolt["centre"], others, tuple(ud.release_at))
            ud.bolt = bolt = {**bolt, "push": [round(v, 4) for v in push]}
            self.ctx.note(self.label, {"standing": bolt, "of": len(standing)})
            return "standing"
        heads = [{**b, "centre": b["head"]} for b in ud.bolts]
        bolts = reachable(tuple(heads), ud.unreachable)
        if not bolts:
            together = [r for r in reachable(ud.regions, ud.unreachable) if r["count"] >= 2]
            if together and ud.spreads < bounds.fixture_spreads:
                ud.bolt = min(together, key=lambda r: r["count"])
                return "spread"
            if ud.grabs >= bounds.fixture_grabs:
                return self.fail(ud, f"no single bolt on the table after {ud.grabs} grabs")
            return "more_parts"
        ud.bolt = bolt = max(bolts, key=lambda b: clearance(b["head"], ud.regions))
        self.ctx.note(self.label, {"bolt": bolt, "of": len(bolts)})
        return "bolt"


#: a pushed-over bolt lands with its shank's middle about this far along the push
LANDS_M = 0.015
#: the push's far end (the face's centre) this far along it: kept within the work area
PUSH_REACH_M = 0.035


def push_direction(point, others, around: tuple[float, float]) -> tuple[float, float]:
    """Which way to push a standing bolt over: of eight directions, the one whose landing
    place is farthest from the other parts on the table (``others``: centres, its own among
    them), its far end inside the work area round the release point ``around``."""
    p0 = np.asarray(point, float)
    rest = [np.asarray(o, float) for o in others if math.dist(o, point) > 1e-3]
    best, best_d = None, -1.0
    for k in range(8):
        a = k * math.pi / 4
        d = np.array([math.cos(a), math.sin(a)])
        if math.dist(p0 + d * PUSH_REACH_M, around) > WORK_RADIUS_M:
            continue
        land = p0 + d * LANDS_M
        score = min((float(np.hypot(*(land - o))) for o in rest), default=math.inf)
        if score > best_d:
            best, best_d = d, score
    if best is None:  # at the work area's edge: towards its middle
        best = np.asarray(around, float) - p0
        best /= max(float(np.linalg.norm(best)), 1e-9)
    return float(best[0]), float(best[1])


def pushed_twice(toppled_at: tuple, centre) -> bool:
    """Whether a bolt stood here after two pushes already (wedged: left alone)."""
    return sum(math.dist(t, centre) <= UNREACHABLE_NEAR_M for t in toppled_at) >= 2


def clearance(head: list[float], regions: tuple[dict, ...]) -> float:
    """How far the other regions' centres are from ``head`` (its own, nearest, left out)."""
    d = sorted(float(np.hypot(*np.subtract(r["centre"], head))) for r in regions)
    return d[1] if len(d) > 1 else math.inf


class PickBolt(DrivingState):
    """picked (one bolt on the magnet, by weight) | missed (none: scan again) | several (put
    back) | unreachable (no plan to it: left out) | failed."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("picked", "missed", "several", "unreachable", "failed"),
                         reads=("bolt", "table_z", "part_height_m", "head_h_m", "part_kg",
                                "part_length_m", "bare_frame", "empty_force", "table_stand",
                                "picks", "grasped", "unreachable", "missed_at"),
                         writes=("held", "picks", "grasped", "unreachable",
                                 "missed_at"))  # fmt: skip

    def step(self, ud: Any) -> str:
        robot = self.ctx.tools.robot
        force = bolt_force(ud.part_kg, ud.part_height_m, ud.head_h_m, robot.tool.rim_radius_m)
        head = ud.bolt["head"]
        if getattr(self.ctx.tools.settings, "bolt_close_look", False):
            look = BoltLookGoal(tuple(head), ud.table_z, ud.bare_frame, ud.part_length_m,
                                ud.head_h_m, ud.part_height_m / 2,
                                stand=stand_of(self.ctx, ud.table_stand))  # fmt: skip
            closer: BoltLookResult = self.call(self.ctx.tools.bolt_look, look)
            self.ctx.note(self.label, {"closer": closer.summary()}, closer)
            # the closer look's head where it saw one bolt there; the scan's where it did not
            head = closer.head if closer.head is not None else head
        ended, held = take_up(self, ud, head, force, "bolt pick")
        if ended:
            return ended
        ud.picks, ud.held = ud.picks + 1, held
        if held == 1:
            ud.grasped = ud.grasped + 1
            # it hangs a bolt's length under the face: planned without it, the way over to the
            # fixture swept its tip through the block's edge, and it was knocked across the
            # face (then too near its rim to hold at the insertion's force, or too far off
            # the axis for the search round the hole to find)
            side = ud.part_height_m  # a head's diameter
            self.ctx.tools.scene.attach(HeldObject(side, side, ud.part_length_m,
                                                   mass_kg=ud.part_kg))  # fmt: skip
            return "picked"
        if held == 0:
            robot.set_magnet_force(0.0)
            if missed_before(ud.missed_at, ud.bolt["head"]):  # twice: left out of later picks
                ud.unreachable = (*ud.unreachable, tuple(float(v) for v in ud.bolt["head"]))
            ud.missed_at = (*ud.missed_at, tuple(float(v) for v in ud.bolt["head"]))
            return "missed"
        return "several"


def missed_before(missed_at: tuple, head) -> bool:
    """Whether a pick came up empty at this bolt's place before (a bolt the face does not
    take, wedged or standing: seed 002's robot went on; here it is left out after two)."""
    return any(math.dist(m, head) <= UNREACHABLE_NEAR_M for m in missed_at)


class InsertBolt(DrivingState):
    """inserted (seated, and the magnet came away without it: the look says whether it
    stands in the hole) | lost (it came off during the search: the look says where it fell)
    | missed_hole (no hole found by touch, or the bolt still on the magnet: it goes back
    onto the table) | failed."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("inserted", "lost", "missed_hole", "failed"),
                         reads=("into", "holes_open", "holes_covered", "inserts", "empty_force",
                                "part_kg", "part_length_m", "head_h_m", "part_height_m",
                                "table_stand", "held"),
                         writes=("inserts", "held", "holes_open", "holes_covered"))  # fmt: skip

    def step(self, ud: Any) -> str:
        model = self.ctx.fixtures[ud.into]
        if not ud.holes_open:
            return self.fail(ud, f"{ud.into}: no open hole")
        hole = ud.holes_open[0]
        located = self.ctx.tools.scene.bins.get(ud.into)
        yaw = located[1].heading if located is not None else 0.0
        hold = insert_force(ud.part_kg, ud.part_height_m, self.ctx.tools.robot.tool.rim_radius_m)
        goal = InsertGoal(ud.into, model, hole, ud.empty_force, ud.part_length_m, ud.head_h_m,
                          yaw=yaw, stand=stand_of(self.ctx, ud.table_stand),
                          hold_force_n=hold)  # fmt: skip
        result: InsertResult = self.call(self.ctx.tools.insert_bolt, goal)
        self.ctx.note(self.label, {"hole": hole, **result.summary()}, result)
        ud.inserts = (*ud.inserts, {"hole": hole, "seated": result.seated,
                                    "descents": len(result.descents),
                                    "released": result.released_kg > 0.5 * ud.part_kg})  # fmt: skip
        if result.outcome not in (MotionOutcome.SUCCEEDED, MotionOutcome.NO_PLAN):
            return self.fail(ud, f"insert: {result.outcome}: {result.reason}")
        if result.lost:
            ud.held = 0
            return "lost"
        if result.blocked:  # no bolt into that hole until a look sees it open again
            ud.holes_open = tuple(k for k in ud.holes_open if k != hole)
            ud.holes_covered = (*ud.holes_covered, hole)
        elif result.outcome == MotionOutcome.NO_PLAN:  # the next bolt tries the next hole
            ud.holes_open = (*(k for k in ud.holes_open if k != hole), hole)
        ud.held = parts_by_weight(result.left_kg, ud.part_kg) if result.seated else ud.held
        if not result.seated or ud.held:
            return "missed_hole"
        return "inserted"


class ToppleBolt(DrivingState):
    """toppled (scan again: it lies now, to be picked by its head) | unreachable (no plan
    beside it: left out) | failed."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("toppled", "unreachable", "failed"),
                         reads=("bolt", "table_z", "part_length_m", "table_stand", "topples",
                                "toppled_at", "unreachable"),
                         writes=("topples", "toppled_at", "unreachable"))  # fmt: skip

    def step(self, ud: Any) -> str:
        centre = tuple(float(v) for v in ud.bolt["centre"])
        goal = ToppleGoal(centre, ud.table_z, ud.part_length_m, tuple(ud.bolt["push"]),
                          stand=stand_of(self.ctx, ud.table_stand))  # fmt: skip
        result: ToppleResult = self.call(self.ctx.tools.topple, goal)
        self.ctx.note(self.label, result.summary(), result)
        ud.topples = ud.topples + 1
        ud.toppled_at = (*ud.toppled_at, centre)
        if result.outcome == MotionOutcome.NO_PLAN:
            ud.unreachable = (*ud.unreachable, centre)
            return "unreachable"
        if result.outcome != MotionOutcome.SUCCEEDED:
            return self.fail(ud, f"topple: {result.outcome}: {result.reason}")
        return "toppled"


class SpreadBolts(DrivingState):
    """picked (the region's bolts on the magnet, to be swept off again) | missed (none came
    up: scan again) | unreachable | failed."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("picked", "missed", "unreachable", "failed"),
                         reads=("bolt", "table_z", "part_height_m", "grab_force_n", "part_kg",
                                "empty_force", "table_stand", "spreads", "unreachable"),
                         writes=("held", "spreads", "unreachable"))  # fmt: skip

    def step(self, ud: Any) -> str:
        ended, held = take_up(self, ud, ud.bolt["centre"], ud.grab_force_n, "spread")
        if ended:
            return ended
        ud.spreads, ud.held = ud.spreads + 1, held
        if not held:
            self.ctx.tools.robot.set_magnet_force(0.0)
            return "missed"
        return "picked"


def fixture_filled(ud: Any) -> str:
    """done (the look saw as many bolts seated as wanted) | more (the next bolt) | full (no
    open hole left: the rest are covered)."""
    if ud.delivered >= ud.wanted:
        return "done"
    if ud.holes_open:
        return "more"
    ud.failure = (f"{ud.delivered}/{ud.wanted} bolts seated, no open hole left "
                  f"(covered: {list(ud.holes_covered)})")  # fmt: skip
    return "full"


def route_scan(ud: Any) -> str:
    """box (seed 000: a path through the regions) | fixture (seed 002: a bolt at a time)."""
    return "fixture" if ud.fills == "fixture" else "box"
