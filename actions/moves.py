"""The simple movers: go to neutral, gaze at a point, drive the base to a waypoint.

Go_To_Neutral is the thesis's recovery after a collision stop: the arm folds back to its
carrying pose from wherever it stopped, planned in the scene (with the held object, if any), so
it does not sweep through what it just touched. A base move is checked against what the head
sees before it starts; a blocked viewpoint is an outcome (the state machine tries the next one).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actions.motion import Motion, MovingWorker
from actions.worker import Aborted, GoalContext, Worker
from top_app.planning.cartesian import back_off
from top_app.planning.planner import motion_free
from top_app.planning.robot_model import CONTROLLED, wrap_near
from top_app.planning.timing import time_path
from top_app.robot.interface import Robot
from top_app.robot.types import Pose2D

#: the carrying pose of the arm (the HSR's "neutral": arm down, hand pointing down, folded)
NEUTRAL_ARM = {
    "arm_lift_joint": 0.0,
    "arm_flex_joint": 0.0,
    "arm_roll_joint": -1.57,
    "wrist_flex_joint": -1.57,
    "wrist_roll_joint": 0.0,
}
UNSTICK_M = 0.03  # after a collision stop, back the cup off this far before planning
CLEAR_TRIES, CLEAR_WAIT_S = 5, 1.0  # folding waits this often, this long, for a clear path


@dataclass(frozen=True)
class NeutralGoal:
    refresh_scene: bool = True  # look again before planning (the scene may have changed)


@dataclass(frozen=True)
class GazeGoal:
    point: tuple[float, float, float]  # map frame


@dataclass(frozen=True)
class BaseGoal:
    pose: Pose2D
    name: str = ""
    check: bool = True  # check the straight drive against what the head sees first


@dataclass
class MoveResult:
    outcome: str  # succeeded | collision | aborted | blocked | no_plan
    reason: str = ""
    duration_s: float = 0.0
    planning_time_s: float = 0.0

    @staticmethod
    def of(motion: Motion) -> MoveResult:
        return MoveResult(motion.status, motion.reason, motion.duration_s, motion.planning_time_s)

    def summary(self) -> dict:
        return {"outcome": self.outcome, "reason": self.reason}


def neutral_configuration(q: np.ndarray) -> np.ndarray:
    """``q`` with the arm at :data:`NEUTRAL_ARM` (base and head unchanged)."""
    out = np.asarray(q, dtype=float).copy()
    for name, value in NEUTRAL_ARM.items():
        out[CONTROLLED.index(name)] = value
    return out


def _end(ctx: GoalContext, motion: Motion) -> MoveResult:
    if motion.status == "canceled":
        ctx.check_cancel()
    return MoveResult.of(motion)


class NeutralWorker(MovingWorker):
    action = "neutral"

    def run(self, goal: NeutralGoal, ctx: GoalContext) -> MoveResult:
        """Fold the arm; when something is in the way (a person still standing where the arm
        stopped), wait a moment and look again, ``CLEAR_TRIES`` times at most."""
        for attempt in range(CLEAR_TRIES):
            if goal.refresh_scene or attempt > 0:
                self.look()
            motion = self._fold(ctx)
            blocked = motion.status == "collision" and motion.reason.startswith("obstacle")
            if not blocked or attempt == CLEAR_TRIES - 1:
                break
            ctx.feedback({"phase": "waiting", "for": "the path to clear", "try": attempt + 1})
            self.robot.wait(CLEAR_WAIT_S, cancel=ctx.cancel_event)
            ctx.check_cancel()
        return _end(ctx, motion)

    def _fold(self, ctx: GoalContext) -> Motion:
        mover = self.mover
        goal_q = neutral_configuration(mover.q_now())
        planned = mover.plan_to(goal_q)
        if not planned.ok and planned.reason == "start_in_collision":
            # stopped against something: back the cup straight off first, unchecked but short
            ctx.feedback({"phase": "unstick", "touching": list(planned.details)})
            unstick = back_off(mover.world, mover.q_now(), UNSTICK_M, check_collisions=False)
            mover.straight(unstick, cancel=ctx.cancel_event)
            planned = mover.plan_to(goal_q)
            if not planned.ok and planned.reason == "start_in_collision":
                planned = mover.plan_to(goal_q, ignore=self.scene.world.obstacles())
        ctx.feedback({"phase": "move", "planned": planned.ok, "reason": planned.reason})
        return mover.execute(planned, cancel=ctx.cancel_event)


class GazeWorker(Worker[GazeGoal, MoveResult]):
    def __init__(self, robot: Robot) -> None:
        super().__init__(name="gaze", clock=robot.clock)
        self.robot = robot

    def run(self, goal: GazeGoal, ctx: GoalContext) -> MoveResult:
        point = np.asarray(goal.point, dtype=float)
        if point.shape != (3,) or not np.isfinite(point).all():
            raise Aborted(f"gaze point must be three finite numbers, got {goal.point}")
        result = self.robot.gaze_at(point, cancel=ctx.cancel_event)
        if result.status.value == "canceled":
            ctx.check_cancel()
        return MoveResult("succeeded" if result.succeeded else "aborted", result.reason)


class BaseMoveWorker(MovingWorker):
    action = "base"

    def run(self, goal: BaseGoal, ctx: GoalContext) -> MoveResult:
        mover = self.mover
        start = mover.q_now()
        target = start.copy()
        target[0], target[1] = goal.pose.x, goal.pose.y
        target[2] = wrap_near(goal.pose.yaw, float(start[2]))
        limits = mover.world.limits
        start[3:], target[3:] = limits.clip(start)[3:], limits.clip(target)[3:]  # sensor noise
        if goal.check:
            self.look()
            bad = mover.world.collisions(target)
            if bad:
                return MoveResult(
                    "blocked", f"waypoint {goal.name or goal.pose} occupied: {bad[0]}"
                )
            if not motion_free(mover.world, start, target, resolution=0.02):
                return MoveResult("blocked", f"the straight drive to {goal.name} is obstructed")
        trajectory = time_path([start, target], mover.world.limits, speed_scale=mover.speed_scale())
        ctx.feedback({"phase": "drive", "to": goal.name, "duration_s": trajectory.duration})
        motion = mover.follow(trajectory, watch=goal.check, cancel=ctx.cancel_event)
        return _end(ctx, motion)
