"""The neutral worker: fold the arm, to neutral empty-handed or with a light load, and to the
transport pose while the cup holds what neutral would peel off (gazing is :mod:`actions.gaze`,
driving :mod:`actions.drive`).

Go_To_Neutral folds after a pick, before a drive, and is the thesis's recovery after a
collision stop: the arm folds from wherever it stopped, planned in the scene (with the held
object, if any), so it does not sweep through what it just touched. Carrying a load that
neutral's upright face would lever too hard (the gelatin box; a card or a coin it carries at
neutral, compact among tables and clutter), it folds to the transport pose
(:mod:`top_app.planning.carry`: the cup's face down, tilted for a load held off its centre);
whether it carries is the pressure sensor's word and the planning scene's held object.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from actions.motion import Motion, MovingWorker
from actions.outcomes import MotionOutcome, MoveOutcome, passed_on
from actions.worker import GoalContext
from top_app.planning.carry import (
    keeps_hold,
    needs_transport,
    path_keeps,
    transport_configuration,
    with_arm,
)
from top_app.planning.cartesian import lift
from top_app.planning.planner import Keep, PlanFailure, PlanResult, motion_free
from top_app.robot.description import ARM_JOINTS, BASE_JOINTS, BASE_LINK, CUP_LINK, NEUTRAL_ARM

CLEAR_TRIES, CLEAR_WAIT_S = 5, 1.0  # folding waits this often, this long, for a clear path
FOLD_LOOK_AHEAD_M, FOLD_LOOK_Z_M = 0.5, 0.5  # where the head looks before folding the arm
BACK_AWAY_M = (0.1, 0.2, 0.3)  # the base backs off this far when the folded arm would collide
FOLDED_TOLERANCE = 0.02  # rad or m: an arm this close to neutral counts as folded
UNSTICK_BASE_M = 0.05  # a base found inside a table's padding backs off this far, unchecked
RISE_M, RISE_SPEED = 0.10, 0.08  # carrying, the cup first rises this far, this fast (m/s)


@dataclass(frozen=True)
class NeutralGoal:
    refresh_scene: bool = True  # look again before planning (the scene may have changed)


@dataclass
class MoveResult:
    outcome: MoveOutcome
    reason: str = ""
    duration_s: float = 0.0
    planning_wall_s: float = 0.0

    @staticmethod
    def of(motion: Motion) -> MoveResult:
        outcome = passed_on(MoveOutcome, motion.status)
        return MoveResult(outcome, motion.reason, motion.duration_s, motion.planning_wall_s)

    def summary(self) -> dict:
        return {"outcome": self.outcome, "reason": self.reason}


def neutral_configuration(q: np.ndarray) -> np.ndarray:
    """``q`` with the arm at :data:`NEUTRAL_ARM` (base and head unchanged)."""
    return with_arm(q, NEUTRAL_ARM)


def backed(q: np.ndarray, distance: float) -> np.ndarray:
    """``q`` with the base moved ``distance`` metres backwards along its heading."""
    out = np.asarray(q, dtype=float).copy()
    out[0] -= math.cos(out[2]) * distance
    out[1] -= math.sin(out[2]) * distance
    return out


def move_ended(ctx: GoalContext, motion: Motion) -> MoveResult:
    """A fold's or a drive's result from its motion; a cancelled one ends the goal preempted."""
    if motion.status is MotionOutcome.CANCELED:
        ctx.check_cancel()
    return MoveResult.of(motion)


class NeutralWorker(MovingWorker):
    action = "neutral"
    _transport: np.ndarray | None = None

    def run(self, goal: NeutralGoal, ctx: GoalContext) -> MoveResult:
        """Fold the arm; when something is in the way or was touched (a person still standing
        where the arm stopped, or walking into it), wait a moment and look again,
        ``CLEAR_TRIES`` times at most. An arm already folded has nothing to do."""
        q = self.mover.q_now()
        self._transport = None  # the transport arm for this goal's load, chosen once
        if np.abs(self._folded(q) - q).max() < FOLDED_TOLERANCE:
            return MoveResult(MoveOutcome.SUCCEEDED, "already folded")
        for attempt in range(CLEAR_TRIES):
            if goal.refresh_scene or attempt > 0:
                self._look_at_the_fold(ctx)
            motion = self._fold(ctx)
            # seen in the way, or touched: wait, retry
            blocked = motion.status is MotionOutcome.COLLISION
            if not blocked or attempt == CLEAR_TRIES - 1:
                break
            ctx.feedback({"phase": "waiting", "for": "the path to clear", "try": attempt + 1})
            self.robot.wait(CLEAR_WAIT_S, cancel=ctx.cancel_event)
            ctx.check_cancel()
        return move_ended(ctx, motion)

    def _carrying(self) -> bool:
        """Whether the cup holds something neutral's upright face would load too much (a
        card or a coin it carries at neutral; see :func:`needs_transport`)."""
        held = self.scene.held
        return self.robot.suction().sucked and needs_transport(
            self.mover.world, self.mover.q_now(), held
        )

    def _folded(self, q: np.ndarray) -> np.ndarray:
        """``q`` folded: the transport pose for a load neutral would peel off, else neutral.
        The transport arm does not depend on where the base stands (only the robot itself and
        the floor decide it), so it is chosen once per goal."""
        if not self._carrying():
            return neutral_configuration(q)
        if self._transport is None:
            self._transport = transport_configuration(self.mover.world, q, self.scene.held)
        out = np.asarray(q, dtype=float).copy()
        arm = slice(len(BASE_JOINTS), len(BASE_JOINTS) + len(ARM_JOINTS))
        out[arm] = self._transport[arm]
        return out

    def _look_at_the_fold(self, ctx: GoalContext) -> None:
        """Look where the folding arm will sweep, just in front of the base: after a reach
        across a table the base may stand beside a part of it (a corner) no earlier frame
        showed, and the find's frame, aimed at the target, may have left out a bottle beside
        the base the fold would sweep through; the planning scene knows only what was seen."""
        q = self.mover.q_now()
        c, s = math.cos(q[2]), math.sin(q[2])
        ahead = FOLD_LOOK_AHEAD_M
        self.robot.gaze_at(np.array([q[0] + c * ahead, q[1] + s * ahead, FOLD_LOOK_Z_M]),
                           cancel=ctx.cancel_event)  # fmt: skip
        self.look(keep_near_robot=True, keep_unseen=True)

    def _fold(self, ctx: GoalContext) -> Motion:
        mover = self.mover
        self._rise(ctx)
        planned = self._plan_fold(ctx)
        ctx.feedback({"phase": "move", "planned": planned.ok, "reason": planned.reason})
        return mover.execute(planned, cancel=ctx.cancel_event)

    def _rise(self, ctx: GoalContext) -> None:
        """Carrying out of a reach (a pick's lift, a stop over the box), raise the cup
        ``RISE_M`` straight up first, as far as the arm lift and the scene allow: the fold to
        the transport pose lowers the hand, and the object would sweep low over what stands
        beside it on the table (a spam can a box brushed at 2.5 N of shear tore it off)."""
        mover = self.mover
        q = mover.q_now()
        if not self._carrying():
            return
        if self.robot.link_pose(CUP_LINK).position[2] <= self._cup_height(self._folded(q)):
            return  # nothing to rise over: the cup is no higher than it will be carried
        up = lift(mover.world, q, RISE_M, speed=RISE_SPEED)
        if up.trajectory is not None:
            ctx.feedback({"phase": "rise", "fraction": round(up.fraction, 2)})
            mover.straight(up, contact=True, cancel=ctx.cancel_event)

    def _cup_height(self, q: np.ndarray) -> float:
        world = self.mover.world
        world.set_configuration(q)
        return float(world.link_pose(CUP_LINK)[0][2])

    def _straight_carry(self, q: np.ndarray) -> PlanResult | None:
        """A fold to the transport pose by straight joint-space moves, where the scene has
        room for one: in place, with the base backing away at the same time, or backing away
        first. Its ends both face the cup down, so the hand keeps its face down all the way
        (a planned path wanders: one swung a held box 45 cm sideways, tilted, into a can)."""
        world, keep = self.mover.world, self._keep(q)
        for back in (0.0, *BACK_AWAY_M):
            base = backed(q, back)
            goal = self._folded(base)
            ways = [[q, goal]] if back == 0.0 else [[q, goal], [q, base, goal]]
            for way in ways:
                if all(motion_free(world, a, b, keep=keep) for a, b in itertools.pairwise(way)):
                    return PlanResult(True, way, planner="straight")
        return None

    def _plan_fold(self, ctx: GoalContext) -> PlanResult:
        """The arm folded where the base stands, else with the base backed away from what the
        folded arm would hit; a start inside the padding (a reach that ended close to a
        table seen better since) is left the way it came, without the padding."""
        mover = self.mover
        q = mover.q_now()
        if self._carrying():
            way = self._straight_carry(q)
            if way is not None:
                return way
        planned = mover.plan_to(self._folded(q))
        if not planned.ok and planned.reason is PlanFailure.START_IN_COLLISION:
            mover.unstick(planned, ctx)  # stopped against something: the cup backed off
            q = mover.q_now()
            planned = mover.plan_to(self._folded(q))
            if not planned.ok and any(c.part == BASE_LINK for c in planned.contacts):
                # the base stands against a part of the table seen only now: back it away
                ctx.feedback({"phase": "unstick_base", "touching": list(planned.details)})
                mover.follow(self._drive([q, backed(q, UNSTICK_BASE_M)]), cancel=ctx.cancel_event)
                q = mover.q_now()
                planned = mover.plan_to(self._folded(q))
            if not planned.ok and planned.reason is PlanFailure.START_IN_COLLISION:
                with mover.world.padding_as(0.0):
                    planned = mover.plan_to(self._folded(q))
            if not planned.ok and planned.reason is PlanFailure.START_IN_COLLISION:
                planned = mover.plan_to(self._folded(q), ignore=self.scene.world.obstacles())
        for back in BACK_AWAY_M:
            if planned.ok or planned.reason is not PlanFailure.GOAL_IN_COLLISION:
                break
            planned = mover.plan_to(self._folded(backed(q, back)))
        return self._kept(planned, ctx)

    def _keep(self, q: np.ndarray) -> Keep | None:
        """Carrying, the seal's test of the fold's configurations (:func:`keeps_hold`)."""
        if not self._carrying() or self.scene.held is None:
            return None
        return keeps_hold(self.mover.world, self.scene.held, [q, self._folded(q)])

    def _kept(self, planned: PlanResult, ctx: GoalContext) -> PlanResult:
        """``planned``, or where it would load the seal past its limit on the way (a path
        that wanders tilts the cup: a box held by its end, its weight 4 cm under the cup,
        peeled off at 31 degrees and fell into the bin), planned again under that limit to
        the same goal; the first one stays where no such path is found."""
        keep = self._keep(self.mover.q_now())
        if not planned.ok or keep is None or path_keeps(planned.path, keep):
            return planned
        kept = self.mover.plan_to(planned.path[-1], keep=keep)
        ctx.feedback({"phase": "replanned for the seal", "planned": kept.ok})
        return kept if kept.ok else planned

    def _drive(self, path: list[np.ndarray]):
        return self.mover.timed(path)
