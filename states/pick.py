"""Pick_Object and Check_Pick: the suction pick, then the pressure sensor's verdict."""

from __future__ import annotations

from actions.gaze import GazeGoal
from actions.outcomes import PickOutcome
from actions.pick import PickGoal, PickResult
from states.base import TopState
from states.context import Miss, TaskRun, TopContext


class PickObject(TopState):
    """picked (also when a stop in the lift left the object sealed on the cup) | no_plan
    (both grasp yaws failed: next viewpoint) | not_there (the hand camera
    saw no such object under the hover: back to the viewpoint, find again passing over that
    place) | collision (a collision stop or a controller fault: go to neutral and pick again)
    | failed (too many retries)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("picked", "no_plan", "not_there", "collision", "failed"))

    def step(self, run: TaskRun) -> str:
        if run.find is None or run.find.estimate is None or run.find.frame is None:
            return run.fail("nothing to pick: no object was found")
        if run.pick_retries > 0:
            self._look_again(run)
        found = run.find
        goal = PickGoal(
            found.estimate,
            found.frame,
            None if found.detection is None else found.detection.mask,
            found.table,
        )
        result: PickResult = self.call(self.ctx.tools.pick, goal)
        run.pick = result
        run.planning_wall_s += result.planning_wall_s
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome == PickOutcome.PICKED:
            return "picked"
        if result.outcome == PickOutcome.NO_PLAN:
            run.failure = f"no_plan: {result.reason}"
            if result.standpoint is not None:
                at = tuple(float(v) for v in found.estimate.position)
                run.standpoints.append((result.standpoint, at))
            return "no_plan"
        if result.outcome == PickOutcome.NOT_THERE:
            run.ruled_out.append(tuple(float(v) for v in found.estimate.position))
            run.misses.append(Miss.NOT_THERE)
            run.failure = f"not_there: {result.reason}"
            return "not_there"
        if result.sucked and self.ctx.tools.robot.suction().sucked:
            # the stop came after the seal (in the lift): the object is on the cup, and a
            # pick again would press a second object onto it; the pressure check and the
            # fold take it from here
            self.ctx.note(self.label, {"held_after": result.outcome, "reason": result.reason})
            return "picked"
        if run.pick_retries >= self.ctx.bounds.pick_retries:
            return run.fail(f"{result.outcome}: {result.reason} (after {run.pick_retries} retries)")
        run.pick_retries += 1
        run.failure = f"{result.outcome}: {result.reason}"
        return "collision"

    def _look_again(self, run: TaskRun) -> None:
        """From where the robot now stands, a fresh frame for the planning scene (the object
        may have been pushed); keep the old estimate if it is not seen."""
        assert run.find is not None and run.find.estimate is not None
        self.call(
            self.ctx.tools.gaze, GazeGoal(tuple(float(v) for v in run.find.estimate.position))
        )
        avoid = tuple(self.ctx.tools.scene.known_regions())
        again = self.call(
            self.ctx.tools.find, run.find_goal(self.ctx.threshold_for(run.target), avoid)
        )
        run.detection_wall_s += again.detection_wall_s
        if again.found:
            run.find = again


class CheckPick(TopState):
    """The pressure sensor after the lift: holding | lost (back to the last viewpoint)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("holding", "lost"))

    def step(self, run: TaskRun) -> str:
        reading = self.ctx.tools.robot.suction()
        self.ctx.note(self.label, {"sucked": reading.sucked})
        if reading.sucked:
            return "holding"
        run.failure = "the pressure sensor reads false after the pick"
        run.misses.append(Miss.NO_SEAL)
        return "lost"
