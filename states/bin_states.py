"""The BIN machine's states: to the bin, look in, pick, check, to the table, place, repeat.

Each calls the workers through the action client like the TOP states (:mod:`states.base`);
every loop is bounded (``Bounds.bin_misses`` failed picks in a row, ``bin_candidates`` pick
points per look, the grid's cells), so no pile can keep the robot forever.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from actions.bin_look import BinLookGoal, BinLookResult
from actions.bin_pick import BinPickGoal, BinPickResult
from actions.bin_slide import slide_for, tip_for
from actions.bin_stand import nearer_stand, sees_more, wants_a_nearer_look
from actions.neutral import NeutralGoal
from actions.outcomes import BinLookOutcome, MoveOutcome, PickOutcome, PlaceOutcome
from actions.place import PlaceGoal, PlaceResult, let_go
from states.base import TopState
from states.context import TopContext, Waypoint
from states.neutral import GoToNeutral
from states.viewpoints import DrivingState
from top_app.robot.description import CUP_LINK
from top_app.robot.types import Pose2D

DEFAULT_TOP_Z = 0.7  # where the head looks for a table top when the stand has no gaze


class MoveToStand(DrivingState):
    """To the waypoint the task names under ``key`` (the bin's stand, the grid's), or, where
    the planning scene has something on it, to a pose beside it (``STAND_SHIFTS_M``).
    reached | blocked."""

    def __init__(self, ctx: TopContext, key: str) -> None:
        super().__init__(ctx, ("reached", "blocked"), reads=(key,))
        self.key = key

    def step(self, ud: Any) -> str:
        name = ud[self.key]
        for stand in stands_at(self.ctx.map.waypoints[name]):
            if self.drive(stand) == MoveOutcome.SUCCEEDED:
                return "reached"
            if "occupied" not in self.why:
                break  # the way, not the stand, is blocked: another stand would not help
        ud.failure = f"could not reach {name} ({self.why})"
        return "blocked"


#: where a stand is occupied, poses this far back and to either side (in its own frame) are
#: tried in turn: a box dropped in the fold lay on the floor where the base stands to look
#: into the bin (random bin_c try 3). The looks and picks plan from wherever the base is.
STAND_SHIFTS_M = ((-0.12, 0.0), (-0.24, 0.0), (0.0, 0.15), (0.0, -0.15))


def looking_at(name: str, pose: Pose2D, point: Sequence[float] | None) -> Waypoint:
    """A waypoint at ``pose`` whose gaze is the map point ``point`` (None: no gaze)."""
    if point is None:
        return Waypoint(name, pose)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    dx, dy = point[0] - pose.x, point[1] - pose.y
    return Waypoint(name, pose, (c * dx + s * dy, -s * dx + c * dy, float(point[2])))


def stands_at(wp: Waypoint) -> list[Waypoint]:
    """``wp`` and the poses beside it, facing the same way, looking at the same point."""
    c, s = math.cos(wp.pose.yaw), math.sin(wp.pose.yaw)
    out = [wp]
    for dx, dy in STAND_SHIFTS_M:
        pose = Pose2D(wp.pose.x + c * dx - s * dy, wp.pose.y + s * dx + c * dy, wp.pose.yaw)
        gaze = None if wp.gaze is None else (wp.gaze[0] - dx, wp.gaze[1] - dy, wp.gaze[2])
        out.append(Waypoint(wp.name, pose, gaze))
    return out


class LookIntoBin(DrivingState):
    """seen (pick points to try) | empty (nothing above the floor) | failed (the bin not
    found, or objects with no top the cup can seal). A look that left the floor behind the
    near wall unseen is taken again from nearer the bin."""

    _hidden = 0.0  # how deep the last look left the floor behind the near wall unseen (m)

    def __init__(self, ctx: TopContext) -> None:
        keys = ("looks", "tried", "far_stand")
        super().__init__(
            ctx,
            ("seen", "empty", "failed"),
            reads=("bin", "stand_at", "order", "avoid", "missed_points", *keys),
            writes=("look", *keys),
        )

    def step(self, ud: Any) -> str:
        self.call(self.ctx.tools.neutral, NeutralGoal())  # the arm out of the head's view
        model = self.ctx.bins[ud.bin]
        gaze = self.ctx.map.waypoints[ud.stand_at].gaze_in_map()
        goal = BinLookGoal(ud.bin, model, gaze, ud.order, ud.looks, ud.avoid, ud.missed_points)
        look: BinLookResult = self.call(self.ctx.tools.bin_look, goal)
        look = self._behind_the_wall(look, goal, ud.bin)
        ud.look, ud.looks, ud.tried, ud.far_stand = look, ud.looks + 1, 0, None
        self.ctx.note(self.label, look.summary(), look)
        if look.outcome == BinLookOutcome.EMPTY:
            return "empty"
        if look.outcome != BinLookOutcome.SEEN:
            return self.fail(ud, f"{look.outcome}: {look.reason}")
        if not look.candidates:
            return self.fail(ud, f"no_pick_point: {look.reason}")
        return "seen"

    def _behind_the_wall(self, look: BinLookResult, goal: BinLookGoal, name: str) -> BinLookResult:
        """Where the look left the floor behind the near wall unseen and that matters to the
        next pick (:func:`actions.bin_stand.wants_a_nearer_look`), a look from nearer the
        bin; it is the one the picks go by where it sees more (what lay behind the wall,
        :func:`actions.bin_stand.sees_more`), else the robot goes back to where the first was
        taken and that one stands."""
        robot = self.ctx.tools.robot
        if not wants_a_nearer_look(look, goal.avoid):
            return look
        nearer = self._nearer(look, name)
        if nearer is None:
            return look
        back = looking_at("where_it_looked", robot.base_pose(), goal.look_at)
        at = [round(v, 3) for v in (nearer.pose.x, nearer.pose.y, nearer.pose.yaw)]
        self.ctx.note(self.label, {"hidden_near_wall_m": round(self._hidden, 3), "nearer": at})
        if self.drive(nearer) != MoveOutcome.SUCCEEDED:
            return look
        closer: BinLookResult = self.call(self.ctx.tools.bin_look, goal)
        if sees_more(closer, look):
            self.ctx.note(self.label, {"looked_from": "nearer", "objects": len(closer.objects)})
            return closer
        # the first look's frame is from there: the pick perceives its scene from it, at the
        # configuration it was taken in
        self.drive(back)
        return look

    def _nearer(self, look: BinLookResult, name: str) -> Waypoint | None:
        """A stand nearer the bin where the look left the floor behind its near wall unseen
        (:func:`actions.bin_stand.nearer_stand`), looking at the bin."""
        here = self.ctx.tools.robot.base_pose()
        tables = self.ctx.tools.scene.tables
        self._hidden, pose = nearer_stand(look, here, tables, self.ctx.bins[name].size[:2])
        if pose is None or look.pose is None:
            return None
        return looking_at("nearer_the_bin", pose, look.pose.position)


class PickFromBin(TopState):
    """picked | next (no plan for this pick point: the next one) | step_round (no plan for
    any point of this look, but one from a base pose beyond the pick's reach: drive there) |
    slid (the object slid towards the bin's middle, where the cup can take it at its centre,
    and let go: look again; ``Bounds.bin_slides`` in a row at most) | look_again (every point
    of this look tried, or a stop: look again) | failed (too many missed in a row)."""

    def __init__(self, ctx: TopContext) -> None:
        keys = (
            "tried", "picks", "missed", "planning_wall_s", "avoid", "missed_points", "far_stand",
            "slides",
        )  # fmt: skip
        super().__init__(
            ctx,
            ("picked", "next", "step_round", "slid", "look_again", "failed"),
            reads=("bin", "look", "held_at", "held_point", *keys),
            writes=("pick", "held_turn", "held_class", "held_at", "held_point", *keys),
        )

    def step(self, ud: Any) -> str:
        look = ud.look
        bounds = self.ctx.bounds
        if ud.tried >= min(len(look.candidates), bounds.bin_candidates):
            why = f"no_plan for any of {ud.tried} pick points"
            if ud.far_stand is not None:
                # a miss, but of the stand, not of the objects: they are tried first from there
                ud.missed += 1
                if ud.missed >= bounds.bin_misses:
                    return self.fail(ud, f"{why} ({ud.missed} missed in a row)")
                ud.failure = why
                return "step_round"
            first = look.candidates[0]  # the first choice
            ud.held_at = tuple(float(v) for v in first.centre)
            ud.held_point = tuple(float(v) for v in first.point)
            return missed(self, ud, why)
        cand = look.candidates[ud.tried]
        ud.tried += 1
        rim = float(look.pose.position[2] + self.ctx.bins[ud.bin].size[2] / 2)
        slide, tips = None, ()
        if ud.slides < bounds.bin_slides:
            slide, tips = slide_for(cand, look), tip_for(cand, look, ud.avoid)
        along = None if slide is None else (float(slide[0]), float(slide[1]))
        goal = BinPickGoal(look, cand, rim, along, tips)
        result: BinPickResult = self.call(self.ctx.tools.bin_pick, goal)
        ud.pick, ud.planning_wall_s = result, ud.planning_wall_s + result.planning_wall_s
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome == PickOutcome.NO_PLAN:
            if ud.far_stand is None and result.far_base is not None:
                ud.far_stand = result.far_base
            return "next"
        if result.outcome == PickOutcome.SLID:
            ud.slides += 1
            return "slid"
        ud.picks += 1
        ud.held_at = tuple(float(v) for v in cand.centre)
        ud.held_point = tuple(float(v) for v in cand.point)
        if result.outcome != PickOutcome.PICKED:
            return missed(self, ud, f"pick {result.outcome}: {result.reason}")
        ud.held_turn = float(math.remainder(cand.yaw - result.cup_yaw, math.pi))
        ud.held_class = None if cand.model is None else cand.model.label
        return "picked"


class StepRound(DrivingState):
    """To the base pose from which the last look's points were reached (``far_stand``: the
    bench's far side, round its end), looking at the bin: the far half of a bin on a bench is
    out of the arm's reach from its front, and a plan that drives round the bench with the
    arm out is not found within a pick's budget (seed 41's random bin_box tries: the IK's
    poses behind the bench, 1.2 m away). reached | blocked (look again from where the robot
    is)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("reached", "blocked"), reads=("far_stand", "bin"),
                         writes=("far_stand", "failure"))  # fmt: skip

    def step(self, ud: Any) -> str:
        x, y, yaw = ud.far_stand
        ud.far_stand = None
        known = self.ctx.tools.scene.bins.get(ud.bin)
        stand = looking_at(f"{ud.bin}_far_side", Pose2D(x, y, yaw),
                           None if known is None else known[1].position)  # fmt: skip
        if self.drive(stand) == MoveOutcome.SUCCEEDED:
            return "reached"
        ud.failure = f"could not step round the bin ({self.why})"
        return "blocked"


def missed(state: TopState, ud: Any, why: str, outcome: str = "look_again") -> str:
    """A pick that came to nothing: suction off, one more miss in a row (``Bounds.bin_misses``
    of them end the task), and the object it was of (``held_at``) is tried last by the next
    looks, after every other one (a pick point the cup cannot seal on, or a box whose fold
    has no plan, failed the same way three looks in a row: random bin_d try 4)."""
    state.ctx.tools.robot.set_suction(False)
    ud.missed += 1
    if ud.held_at is not None:
        ud.avoid = (*ud.avoid, ud.held_at)
    if ud.held_point is not None:
        ud.missed_points = (*ud.missed_points, ud.held_point)
    if ud.missed >= state.ctx.bounds.bin_misses:
        return state.fail(ud, f"{why} ({ud.missed} missed in a row)")
    ud.failure = why
    return outcome


class CheckBinPick(TopState):
    """holding | lost (the pressure sensor reads false: suction off, look again)."""

    def __init__(self, ctx: TopContext) -> None:
        keys = ("missed", "avoid", "missed_points")
        super().__init__(ctx, ("holding", "lost", "failed"), (*keys, "held_at", "held_point"), keys)

    def step(self, ud: Any) -> str:
        if self.ctx.tools.robot.suction().sucked:
            return "holding"
        return missed(self, ud, "no_seal: the pick did not hold", "lost")


class FoldHolding(GoToNeutral):
    """done | dropped (the seal let go in the fold, or the fold had no plan and the object
    was put back into the bin: look into the bin again, a miss) | failed (the fold itself
    failed elsewhere, or too many misses in a row)."""

    def __init__(self, ctx: TopContext) -> None:
        keys = ("missed", "dropped", "avoid", "missed_points")
        TopState.__init__(
            self,
            ctx,
            ("done", "dropped", "failed"),
            (*keys, "held_at", "held_point", "bin", "failure"),
            keys,
        )

    def step(self, ud: Any) -> str:
        outcome = super().step(ud)
        if outcome != "failed":
            return outcome
        robot = self.ctx.tools.robot
        if robot.suction().sucked:
            if not self._over_bin(ud.bin):
                return outcome
            # the lift left it over the pile (or in the bin): no fold from here, so back it goes,
            # and the next look tries the other objects first (a box lifted off its end had no
            # fold within the budget: random bin_c try 1)
            why = ud.failure
            self._put_back()
            ud.dropped += 1
            return missed(self, ud, f"put back: {why}", "dropped")
        ud.dropped += 1
        return missed(self, ud, ud.failure or "dropped in the fold", "dropped")

    def _over_bin(self, name: str) -> bool:
        known = self.ctx.tools.scene.bins.get(name)
        if known is None:
            return False
        model, pose = known
        cup = self.ctx.tools.robot.link_pose(CUP_LINK).position
        local = pose.rotation.inv().apply(cup - pose.position)
        inner = np.array(model.size[:2]) / 2 - model.wall_m
        return bool(np.all(np.abs(local[:2]) < inner))

    def _put_back(self) -> None:
        """Pump off over the bin, and wait until the residual vacuum has let the object go
        (the sensor's word, then the datasheet's decay for a light one), as a place does."""
        scene = self.ctx.tools.scene
        let_go(self.ctx.tools.robot, scene.held.mass_kg if scene.held is not None else 0.0)
        scene.detach()


class PlaceOnTable(TopState):
    """placed | failed. The next free cell; with ``orientation: required`` the hand turned so
    that the object's major axis (as the look saw it) lies along the grid's columns. A cell
    with no plan (something lies too near it: an object put down off its own cell) is passed
    over for the next one."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(
            ctx,
            ("placed", "dropped", "failed"),
            reads=(
                "cells", "next_cell", "placed", "grid_yaw", "orientation", "held_turn",
                "place_stand", "held_class", "held_at", "held_point", "missed", "dropped",
                "avoid", "missed_points",
            ),
            writes=(
                "placed", "next_cell", "missed", "dropped", "avoid", "missed_points", "slides",
            ),
        )  # fmt: skip

    def step(self, ud: Any) -> str:
        robot, scene = self.ctx.tools.robot, self.ctx.tools.scene
        thickness = scene.held.thickness if scene.held is not None else 0.02
        cup_yaw = _hand_yaw(robot)
        if ud.orientation == "required" and ud.held_turn is not None:
            want = ud.grid_yaw - ud.held_turn
            yaws = (want, want + math.pi)
        else:
            yaws = tuple(cup_yaw + d for d in (0.0, math.pi / 2, math.pi, -math.pi / 2))
        gaze = self.ctx.map.waypoints[ud.place_stand].gaze_in_map()
        top_z = DEFAULT_TOP_Z if gaze is None else float(gaze[2])
        passed = []
        while ud.next_cell < len(ud.cells):
            k = ud.next_cell
            ud.next_cell += 1
            goal = PlaceGoal(ud.cells[k], yaws, thickness, top_z)
            result: PlaceResult = self.call(self.ctx.tools.place, goal)
            self.ctx.note(self.label, {"cell": k, **result.summary()}, result)
            if result.outcome == PlaceOutcome.NO_PLAN:
                passed.append(f"cell {k} ({result.reason})")
                continue
            if result.outcome == PlaceOutcome.NOTHING_HELD:
                # lost on the way (a box that peeled off in the drive): back to the bin
                ud.next_cell = k
                ud.dropped += 1
                return missed(self, ud, f"place {result.outcome}: {result.reason}", "dropped")
            if result.outcome != PlaceOutcome.PLACED:
                return self.fail(ud, f"place {result.outcome}: {result.reason}")
            wanted = None if ud.held_turn is None else ud.grid_yaw
            entry = {"cell": k, "at": list(ud.cells[k]), "yaw": wanted, "class": ud.held_class,
                     **result.summary()}  # fmt: skip
            ud.placed = (*ud.placed, entry)
            ud.missed = ud.slides = 0
            return "placed"
        return self.fail(ud, f"place no_plan: no cell left ({', '.join(passed)})")


def _hand_yaw(robot) -> float:
    """The hand's long side (the cup frame's y) as a map yaw."""
    y = robot.link_pose(CUP_LINK).rotation.as_matrix()[:, 1]
    return math.atan2(y[1], y[0])


def more_to_do(ud: Any) -> str:
    """more | done: the count met or the grid full."""
    enough = ud.wanted is not None and len(ud.placed) >= ud.wanted
    return "done" if enough or ud.next_cell >= len(ud.cells) else "more"


def empty_bin(ud: Any) -> str:
    """The bin is empty: done for ``count: all``, failed short of a count. What the fold let
    go of (``dropped``, in the record) may have fallen back in and been picked again, or not:
    the robot cannot tell, the scoring can."""
    if ud.wanted is not None and len(ud.placed) < ud.wanted:
        ud.failure = f"bin_empty: {len(ud.placed)} of {ud.wanted} placed"
        return "short"
    ud.failure = None
    return "done"
