"""Find_Object: detect and localise the task's object from where the robot stands."""

from __future__ import annotations

from actions.find import FindResult
from states.base import TopState
from states.context import TaskRun, TopContext


class FindObject(TopState):
    """found (go and pick it) | found_only (a find task: done) | not_found."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("found", "found_only", "not_found"))

    def step(self, run: TaskRun) -> str:
        avoid = tuple(self.ctx.tools.scene.known_regions())  # the storage box, once seen
        threshold = self.ctx.threshold_for(run.target)
        last_view = run.next_viewpoint >= len(self.ctx.map.viewpoints)  # none left to try
        goal = run.find_goal(threshold, avoid, partial=last_view)
        result: FindResult = self.call(self.ctx.tools.find, goal)
        run.detection_wall_s += result.detection_wall_s
        run.find = result
        self.ctx.note(self.label, result.summary(), result)
        if not result.found:
            seen = f" (saw {', '.join(result.instead)})" if result.instead else ""
            run.failure = f"not_found{seen}"  # what was seen instead tells a confusion
            if result.standpoint is not None and result.unseen_at is not None:
                at = tuple(float(v) for v in result.unseen_at)
                run.standpoints.append((result.standpoint, at))  # to see the rest of the top
            return "not_found"
        run.failure = None
        return "found_only" if run.then == "find" else "found"
