"""Pick_Object and Check_Pick: the suction pick, then the pressure sensor's verdict."""

from __future__ import annotations

from typing import Any

from actions.gaze import GazeGoal
from actions.outcomes import PickOutcome
from actions.pick import PickGoal, PickResult
from states.base import TopState
from states.context import TopContext
from states.find import find_goal
from states.task import Miss


class PickObject(TopState):
    """picked (also when a stop in the lift left the object sealed on the cup) | no_plan
    (both grasp yaws failed: next viewpoint) | not_there (the hand camera
    saw no such object under the hover: back to the viewpoint, find again passing over that
    place) | collision (a collision stop or a controller fault: go to neutral and pick again)
    | failed (too many retries).

    ``retries`` counts the picks again after a stop (the machine wires it to the task's
    ``pick_retries``)."""

    def __init__(self, ctx: TopContext) -> None:
        keys = (
            "find",
            "known",
            "ruled_out",
            "misses",
            "standpoints",
            "retries",
            "planning_wall_s",
            "detection_wall_s",
        )
        super().__init__(
            ctx,
            ("picked", "no_plan", "not_there", "collision", "failed"),
            reads=("target", *keys),
            writes=("pick", *keys),
        )

    def step(self, ud: Any) -> str:
        if ud.find is None or ud.find.estimate is None or ud.find.frame is None:
            return self.fail(ud, "nothing to pick: no object was found")
        if ud.retries > 0:
            self._look_again(ud)
        found = ud.find
        goal = PickGoal(
            found.estimate,
            found.frame,
            None if found.detection is None else found.detection.mask,
            found.table,
            look_closely=Miss.NO_SEAL in ud.misses,
        )
        result: PickResult = self.call(self.ctx.tools.pick, goal)
        ud.pick = result
        ud.planning_wall_s += result.planning_wall_s
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome == PickOutcome.PICKED:
            return "picked"
        at = tuple(float(v) for v in found.estimate.position)
        if result.outcome == PickOutcome.NO_PLAN:
            ud.failure = f"no_plan: {result.reason}"
            if result.standpoint is not None:
                ud.standpoints = (*ud.standpoints, (result.standpoint, at))
                ud.known = found.estimate
            return "no_plan"
        if result.outcome == PickOutcome.NOT_THERE:
            ud.ruled_out = (*ud.ruled_out, at)
            ud.misses = (*ud.misses, Miss.NOT_THERE)
            ud.failure = f"not_there: {result.reason}"
            return "not_there"
        if result.sucked and self.ctx.tools.robot.suction().sucked:
            # the stop came after the seal (in the lift): the object is on the cup, and a
            # pick again would press a second object onto it; the pressure check and the
            # fold take it from here
            self.ctx.note(self.label, {"held_after": result.outcome, "reason": result.reason})
            return "picked"
        if ud.retries >= self.ctx.bounds.pick_retries:
            return self.fail(ud, f"{result.outcome}: {result.reason} (after {ud.retries} retries)")
        ud.retries += 1
        ud.failure = f"{result.outcome}: {result.reason}"
        return "collision"

    def _look_again(self, ud: Any) -> None:
        """From where the robot now stands, a fresh frame for the planning scene (the object
        may have been pushed); keep the old estimate if it is not seen."""
        assert ud.find is not None and ud.find.estimate is not None
        self.call(self.ctx.tools.gaze, GazeGoal(tuple(float(v) for v in ud.find.estimate.position)))
        avoid = tuple(self.ctx.tools.scene.known_regions())
        again = self.call(
            self.ctx.tools.find, find_goal(ud, self.ctx.threshold_for(ud.target), avoid)
        )
        ud.detection_wall_s += again.detection_wall_s
        if again.found:
            ud.find = again


class CheckPick(TopState):
    """The pressure sensor after the lift: holding | lost (back to the last viewpoint)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("holding", "lost"), reads=("misses",), writes=("misses",))

    def step(self, ud: Any) -> str:
        reading = self.ctx.tools.robot.suction()
        self.ctx.note(self.label, {"sucked": reading.sucked})
        if reading.sucked:
            return "holding"
        ud.failure = "the pressure sensor reads false after the pick"
        ud.misses = (*ud.misses, Miss.NO_SEAL)
        return "lost"
