"""The gaze worker: point the head camera at a point of the map."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actions.neutral import MoveResult
from actions.outcomes import MoveOutcome
from actions.worker import Aborted, GoalContext, Worker
from top_app.robot.interface import Robot
from top_app.robot.types import MotionStatus


@dataclass(frozen=True)
class GazeGoal:
    point: tuple[float, float, float]  # map frame


class GazeWorker(Worker[GazeGoal, MoveResult]):
    def __init__(self, robot: Robot) -> None:
        super().__init__(name="gaze", clock=robot.clock)
        self.robot = robot

    def run(self, goal: GazeGoal, ctx: GoalContext) -> MoveResult:
        point = np.asarray(goal.point, dtype=float)
        if point.shape != (3,) or not np.isfinite(point).all():
            raise Aborted(f"gaze point must be three finite numbers, got {goal.point}")
        result = self.robot.gaze_at(point, cancel=ctx.cancel_event)
        if result.status is MotionStatus.CANCELED:
            ctx.check_cancel()
        outcome = MoveOutcome.SUCCEEDED if result.succeeded else MoveOutcome.ABORTED
        return MoveResult(outcome, result.reason)
