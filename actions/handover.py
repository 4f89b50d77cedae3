"""The handover worker: hold the object out, wait for a person's pull, let go, fold back.

The robot cannot see a hand close around a card, but its wrist can feel the pull: once the
force departs from what it was while holding still, suction goes off and the object is the
person's. If nobody takes it within the timeout the goal ends with ``timeout`` and the robot
keeps holding it (an honest outcome; the state machine decides what next).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from actions.motion import MovingWorker
from actions.neutral import neutral_configuration
from actions.outcomes import HandoverOutcome, MotionOutcome, passed_on
from actions.thinking import charge_perception
from actions.worker import GoalContext
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.scene import perceive_scene
from top_app.planning.carry import needs_transport
from top_app.robot.description import CUP_LINK
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought
from top_app.robot.types import MotionStatus, Stop, StopCause

#: where the cup is held out, in the base frame: ahead, at a person's hand height, facing them
#: (or facing down, for a load the arm carries cup-down)
OFFER_AT = (0.30, 0.0, 0.95)
PULL_N = 1.0  # wrist force change that is a person pulling
PULL_TICKS = 3
RELEASE_WAIT_S = 3.0
TAKEN_WAIT_S = 0.3  # after a stop on the way out, how long the seal may take to read lost
TAKEN_NEAR_M = 0.35  # ... and how near the offer point the cup must be (in the person's reach)
#: half size of the space at the cup that the handed-over object, and the hand holding it,
#: are in
RELEASED_M = 0.25
#: a retreat the path watch stopped (the person's hand moving away with it) is tried again
RETREAT_RETRIES, RETREAT_WAIT_S = 2, 1.0
RELEASED = Stop(StopCause.RELEASED)  # the seal is gone after the suction went off
GONE = Stop(StopCause.GONE)  # ... or after a stop near the person


@dataclass(frozen=True)
class HandoverGoal:
    timeout_s: float = 20.0
    offer_at: tuple[float, float, float] = OFFER_AT


@dataclass
class HandoverResult:
    """``outcome``: handed_over, nothing_held, timeout (still holding), no_plan, collision,
    aborted."""

    outcome: HandoverOutcome
    reason: str = ""
    waited_s: float = 0.0
    planning_wall_s: float = 0.0

    def summary(self) -> dict:
        return {"outcome": self.outcome, "reason": self.reason, "waited_s": round(self.waited_s, 2)}


class HandoverWorker(MovingWorker):
    action = "handover"

    def run(self, goal: HandoverGoal, ctx: GoalContext) -> HandoverResult:
        robot, mover = self.robot, self.mover
        if not robot.suction().sucked:  # lost on the way: an empty cup is not handed over
            return HandoverResult(HandoverOutcome.NOTHING_HELD, "the pressure sensor reads false")
        frame = robot.head_rgbd()
        if not frame.dropped:
            self.scene.update(perceive_scene(frame, find_table=False), mover.q_now())
            charge_perception(robot, Thought.SCENE)
        base = robot.base_pose()
        c, s = math.cos(base.yaw), math.sin(base.yaw)
        fx, fy, z = goal.offer_at
        point = np.array([base.x + c * fx - s * fy, base.y + s * fx + c * fy, z])
        facing = np.array([c, s, 0.0])
        held = self.scene.held
        if needs_transport(mover.world, mover.q_now(), held):
            # a load carried cup-down (the transport pose) is held out cup-down too: turning
            # the face upright on the way out levers it off (a box fell at the person's feet)
            facing = np.array([0.0, 0.0, -1.0])
        planned = mover.plan_to_cup(point, facing, base.yaw + math.pi / 2)
        wall_s = planned.planning_wall_s
        result = HandoverResult(HandoverOutcome.NO_PLAN, planned.reason, planning_wall_s=wall_s)
        if not planned.ok:
            return result
        motion = mover.execute(planned, cancel=ctx.cancel_event)
        if not motion.ok:
            ctx.check_cancel()
            if self._taken_on_the_way(motion.status, point):
                return self._released(result, ctx)
            result.outcome = passed_on(HandoverOutcome, motion.status)
            result.reason = motion.reason
            return result
        ctx.feedback({"phase": "offering", "timeout_s": goal.timeout_s})
        samples: list[np.ndarray] = []
        robot.wait(0.3, monitor=lambda r: samples.append(r.wrist_wrench().force))
        baseline = np.mean(samples, axis=0)
        count = [0]

        def pulled(r: Robot) -> Stop | None:
            if not r.suction().sucked:
                return Stop(StopCause.TAKEN)  # pulled off before the robot let go
            change = np.linalg.norm(r.wrist_wrench().force - baseline)
            count[0] = count[0] + 1 if change > PULL_N else 0
            return Stop(StopCause.PULLED) if count[0] >= PULL_TICKS else None

        t0 = robot.now()
        waited = robot.wait(goal.timeout_s, monitor=pulled, cancel=ctx.cancel_event)
        result.waited_s = robot.now() - t0
        if waited.status is MotionStatus.CANCELED:
            ctx.check_cancel()
        if waited.succeeded:  # the whole timeout passed without a pull
            result.outcome = HandoverOutcome.TIMEOUT
            result.reason = f"nobody took it in {goal.timeout_s:.0f} s"
            return result
        robot.set_suction(False)
        robot.wait(RELEASE_WAIT_S, monitor=lambda r: None if r.suction().sucked else RELEASED)
        if robot.suction().sucked:
            result.outcome = HandoverOutcome.TIMEOUT
            result.reason = "the person pulled but it stayed on the cup"
            return result
        return self._released(result, ctx)

    def _taken_on_the_way(self, status: MotionOutcome, offer: np.ndarray) -> bool:
        """Whether a person took the object while the arm was still moving it out: the
        controllers stopped the arm near the offer point (the hand met what the person now
        holds) and the seal is gone a moment later. Anything else that stopped the arm, or a
        seal lost far from the person, is a failure."""
        cup = self.robot.link_pose(CUP_LINK).position
        if status is not MotionOutcome.COLLISION or np.linalg.norm(cup - offer) > TAKEN_NEAR_M:
            return False
        self.robot.wait(TAKEN_WAIT_S, monitor=lambda r: None if r.suction().sucked else GONE)
        return not self.robot.suction().sucked

    def _released(self, result: HandoverResult, ctx: GoalContext) -> HandoverResult:
        """The object is the person's: suction off, and the arm back to neutral, leaving out
        the space at the cup where the object now is."""
        robot, mover = self.robot, self.mover
        robot.set_suction(False)
        self.scene.detach()
        ctx.feedback({"phase": "released"})
        # what was just handed over is in the person's hand, right at the cup: not an obstacle
        # that appeared, so the retreat's path watch leaves that space out
        cup = robot.link_pose(CUP_LINK).position
        mover.watch_exclude = [ExcludeBox(cup, np.full(3, RELEASED_M), 0.0, 0.0)]
        try:
            back = mover.move_to(neutral_configuration(mover.q_now()), cancel=ctx.cancel_event)
            for _ in range(RETREAT_RETRIES):
                # the person's hand, putting the object away, crossed the way back: it is
                # gone a moment later (wild seed 131 try 19), a touch is another matter
                if back.ok or not back.stopped_for(StopCause.OBSTACLE):
                    break
                ctx.feedback({"phase": "retreat again", "after": back.reason})
                robot.wait(RETREAT_WAIT_S, cancel=ctx.cancel_event)
                back = mover.move_to(neutral_configuration(mover.q_now()), cancel=ctx.cancel_event)
        finally:
            mover.watch_exclude = []
        done = HandoverOutcome.HANDED_OVER
        result.outcome = done if back.ok else passed_on(HandoverOutcome, back.status)
        result.reason = back.reason
        return result
