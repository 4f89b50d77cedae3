"""Moving between the map's waypoints: the next viewpoint, back to the last one, the drop point.

A viewpoint is a base pose and a point to look at. A drive that the planning scene shows to be
blocked, or that stops on an obstacle, is the thesis's "viewpoint blocked": try the next one.
"""

from __future__ import annotations

import math
from typing import Any

from actions.drive import BaseGoal
from actions.gaze import GazeGoal
from actions.neutral import NeutralGoal
from actions.outcomes import MoveOutcome
from states.base import TopState
from states.context import TopContext, Waypoint
from states.task import Miss
from top_app.robot.types import AfterPick

ARRIVED_M, ARRIVED_RAD = 0.01, math.radians(1.0)


class DrivingState(TopState):
    """A state that drives the base to a waypoint of the map (the TOP and BIN machines')."""

    why = ""  # why the last drive failed

    def drive(self, wp: Waypoint, meets_person: bool = False) -> MoveOutcome:
        """Drive to ``wp`` (unless already there) and look at its gaze point: the outcome of the
        base move (succeeded, blocked, collision, aborted); ``self.why`` says why it failed."""
        robot = self.ctx.tools.robot
        here = robot.base_pose()
        turn = abs(math.remainder(here.yaw - wp.pose.yaw, 2 * math.pi))
        self.why = ""
        if here.distance_to(wp.pose) > ARRIVED_M or turn > ARRIVED_RAD:
            self.fold_arm()  # a task may end with the arm out (over the box): fold it first
            for _ in range(1 + self.ctx.bounds.drive_faults):
                goal = BaseGoal(wp.pose, wp.name, meets_person=meets_person)
                moved = self.call(self.ctx.tools.base, goal)
                self.ctx.note(self.label, {"drive": wp.name, **moved.summary()})
                if moved.outcome != MoveOutcome.ABORTED:
                    break  # a controller fault is transient: the drive is planned again
            if moved.outcome != MoveOutcome.SUCCEEDED:
                self.why = f"{moved.outcome}: {moved.reason}" if moved.reason else moved.outcome
                return moved.outcome
        gaze = wp.gaze_in_map()
        if gaze is not None:
            self.call(self.ctx.tools.gaze, GazeGoal(gaze))
        return MoveOutcome.SUCCEEDED

    def fold_arm(self) -> None:
        self.call(self.ctx.tools.neutral, NeutralGoal())


class MoveToNextViewpoint(DrivingState):
    """reached | blocked (try the next one) | none_left."""

    def __init__(self, ctx: TopContext) -> None:
        keys = ("standpoints", "standpoints_tried", "next_viewpoint", "blocked")
        super().__init__(
            ctx,
            ("reached", "blocked", "none_left"),
            reads=(*keys, "failure"),
            writes=(*keys, "last_viewpoint"),
        )

    def step(self, ud: Any) -> str:
        if ud.standpoints and ud.standpoints_tried < self.ctx.bounds.standpoints:
            return self._standpoint(ud)
        views = self.ctx.map.viewpoints
        if ud.next_viewpoint >= len(views) or ud.blocked >= self.ctx.bounds.blocked_viewpoints:
            if ud.failure is None:  # no viewpoint was ever reached
                ud.failure = "not_found: no viewpoint reached"
            return "none_left"
        name = views[ud.next_viewpoint]
        ud.next_viewpoint += 1
        outcome = self.drive(self.ctx.map.waypoints[name])
        if outcome != MoveOutcome.SUCCEEDED:
            ud.blocked += 1
            ud.failure = f"viewpoint {name} blocked ({self.why})"
            return "blocked"
        ud.failure = None
        ud.last_viewpoint = name
        return "reached"

    def _standpoint(self, ud: Any) -> str:
        """A base pose a pick without a plan or a find that did not see the whole top
        suggested, looking at where the object was or at the part of the top not seen."""
        (pose, (x, y, z)), *rest = ud.standpoints
        ud.standpoints = tuple(rest)
        ud.standpoints_tried += 1
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        dx, dy = x - pose.x, y - pose.y
        gaze = (c * dx + s * dy, -s * dx + c * dy, z)  # in the standpoint's base frame
        name = f"standpoint {ud.standpoints_tried}"
        outcome = self.drive(Waypoint(name, pose, gaze))
        if outcome != MoveOutcome.SUCCEEDED:
            ud.blocked += 1
            ud.failure = f"{name} blocked ({self.why})"
            return "blocked"
        ud.failure = None
        return "reached"


class MoveToLastViewpoint(DrivingState):
    """After a grasp that did not hold: suction off, fold the arm, back to where the object was
    found, to find it again (bounded). reached | failed.

    ``retries`` counts the returns (the machine wires it to the task's ``find_again``)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(
            ctx,
            ("reached", "failed"),
            reads=("target", "retries", "misses", "last_viewpoint"),
            writes=("retries", "last_viewpoint"),
        )

    def step(self, ud: Any) -> str:
        if ud.retries >= self.ctx.bounds.find_again:
            return self.fail(ud, self._why(ud))
        ud.retries += 1
        self.ctx.tools.robot.set_suction(False)
        self.fold_arm()
        name = ud.last_viewpoint or self.ctx.map.viewpoints[0]
        # the way back may be blocked where another viewpoint is not (from behind the desk,
        # the one beside it is nearer than the one in front): the object is found from either
        tried = []
        for other in [name, *(v for v in self.ctx.map.viewpoints if v != name)]:
            outcome = self.drive(self.ctx.map.waypoints[other])
            if outcome == MoveOutcome.SUCCEEDED:
                ud.last_viewpoint = other
                return "reached"
            tried.append(f"{other} ({self.why})")
        return self.fail(
            ud, f"could not return to viewpoint {name}, nor reach another: {', '.join(tried)}"
        )

    @staticmethod
    def _why(ud: Any) -> str:
        """The ending once the bound is reached: no_seal if any grasp was tried and lost."""
        tries = ud.retries + 1
        if Miss.NO_SEAL in ud.misses or not ud.misses:
            return f"no_seal: the grasp did not hold after {tries} picks"
        return (
            f"not_found: the hand camera saw no {ud.target} where the head camera found one, "
            f"{tries} times"
        )


class MoveToDropPoint(DrivingState):
    """To the drop point (lay_down) or the handover point (handover); ``hold`` ends the task
    holding the object. lay_down | handover | hold | blocked."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("lay_down", "handover", "hold", "blocked"), reads=("then",))

    def step(self, ud: Any) -> str:
        then = ud.then
        if then not in (AfterPick.LAY_DOWN, AfterPick.HANDOVER):
            return "hold"
        m = self.ctx.map
        lay_down = then == AfterPick.LAY_DOWN
        name = m.drop_point if lay_down else m.handover_point
        if name is None:
            ud.failure = f"the map has no {'drop' if lay_down else 'handover'} point"
            return "blocked"
        outcome = self.drive(m.waypoints[name], meets_person=not lay_down)
        if outcome != MoveOutcome.SUCCEEDED:
            ud.failure = f"could not reach {name} ({self.why})"
            return "blocked"
        return "lay_down" if lay_down else "handover"
