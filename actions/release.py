"""The magnet's release (seeds 000 and 002): what it holds let go over a point of the work
table, or into a box located by its marker.

The hand over the point at a height (seed 000 releases 0.1 m above the table; the height sets
how far the parts scatter), optionally swept along the table while the force falls, then the
magnet off; parts held only by remanence (a bolt's 43 mN is less than the 80 mN the steel
keeps) are shed as seed 002 sheds them: down onto the table, and away at an angle, the table
holding them back. What went is weighed by the wrist.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from actions.blind_grab import DESCENT_SPEED, DOWN, TOUCH_N, near_the_stand
from actions.box_search import locate_box
from actions.motion import MovingWorker, touch_monitor
from actions.outcomes import MotionOutcome
from actions.weighing import weigh
from actions.worker import GoalContext
from top_app.planning.cartesian import descend, move_cup
from top_app.planning.scene import HIDDEN, TABLE, VOXELS, StorageBoxModel
from top_app.robot.description import HAND_LINKS

OFF_WAIT_S = 0.5  # after switching off, for the coil's field to die and the parts to fall
SHED_ANGLE_DEG = 45.0  # seed 002: away at an angle sheds what the remanence holds
SHED_M = 0.04
SWEEP_SPEED = 0.15  # m/s of the hand along a sweep release
SWEEP_END_N = 0.2  # the force at a sweep's end: under what holds one nut on the face


@dataclass(frozen=True)
class ReleaseGoal:
    point: np.ndarray  # the release's point on the table top (map frame)
    height_m: float  # the face's height over it when the magnet is switched off
    #: the empty hand's wrist force, face down (the grab's ``empty_force``): what is left on
    #: the hand is weighed against it (face down, the hand's turn does not change it)
    empty_force: tuple[float, float, float]
    yaw: float = 0.0  # the hand's long side (map yaw)
    #: a sweep: the hand moves this far along ``yaw`` through the point while the force
    #: (``force_n``, the grab's) ramps down to nothing, so the parts the chain holds least
    #: fall first and farthest back (0: switched off at the point, all at once)
    sweep_m: float = 0.0
    force_n: float = 0.0
    #: a box to release into instead, located by its marker (its name, model and where it is
    #: expected): the point is then its floor's centre and the height over its rim
    into: tuple[str, StorageBoxModel, np.ndarray] | None = None
    stand: tuple[float, float] | None = None  # the waypoint the base keeps near (map x, y)


@dataclass
class ReleaseResult:
    outcome: MotionOutcome
    reason: str = ""
    released_kg: float = 0.0  # the weight the hand lost
    left_kg: float = 0.0  # what still hung on after the shedding
    shed: bool = False  # the remanence held some: down onto the table and away at an angle

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "released_kg": round(self.released_kg, 4),
            "left_kg": round(self.left_kg, 4),
            "shed": self.shed,
        }


#: what is left on the hand after a release, below which it is taken for nothing (a third of
#: a bolt: the sensor's rest after a move)
LEFT_KG = 0.0015


class ReleaseWorker(MovingWorker):
    """What the magnet holds over a point of a table, released from a height."""

    action = "release"

    def run(self, goal: ReleaseGoal, ctx: GoalContext) -> ReleaseResult:
        robot, mover = self.robot, self.mover
        empty = np.asarray(goal.empty_force, float)
        along = np.array([math.cos(goal.yaw), math.sin(goal.yaw), 0.0])
        point = np.asarray(goal.point, float)
        if goal.into is not None:
            name, model, look_at = goal.into
            known = self.scene.bins.get(name)  # a box stays where its marker put it
            located = None if known else locate_box(robot, model, look_at, cancel=ctx.cancel_event)
            if located is None and known is None:
                return ReleaseResult(MotionOutcome.NO_PLAN, f"{name}: marker not seen")
            pose = located[0] if located is not None else known[1]
            self.scene.set_bin(name, model, pose)
            point = np.array([*pose.position[:2], model.rim_height(pose)])
        over = point + np.array([0.0, 0.0, goal.height_m])
        # the sweep's start, or, where the arm cannot hold the hand there, the point itself
        starts = [(over - along * goal.sweep_m / 2, goal.sweep_m)] if goal.sweep_m else []
        sweep_m = 0.0
        for at, length in [*starts, (over, 0.0)]:
            planned = mover.plan_to_cup(
                at, DOWN, goal.yaw, ignore=(VOXELS, HIDDEN), **near_the_stand(mover, goal.stand)
            )
            if planned.ok:
                sweep_m = length
                break
        if not planned.ok:
            return ReleaseResult(MotionOutcome.NO_PLAN, f"no plan over the table: {planned.reason}")
        motion = mover.execute(planned, cancel=ctx.cancel_event)
        if not motion.ok:
            return ReleaseResult(motion.status, motion.reason)
        held = weigh(robot, empty)
        if sweep_m > 0.0 and goal.force_n > 0.0:
            self._sweep(goal, along, sweep_m, ctx)
        robot.set_magnet_force(0.0)
        robot.wait(OFF_WAIT_S)
        self.scene.detach()
        result = ReleaseResult(MotionOutcome.SUCCEEDED)
        result.left_kg = weigh(robot, empty)
        if result.left_kg > LEFT_KG:
            result.shed = True
            self._shed(goal, ctx)
            result.left_kg = weigh(robot, empty)
        result.released_kg = max(0.0, held - result.left_kg)
        return result

    def _sweep(self, goal: ReleaseGoal, along: np.ndarray, length: float, ctx: GoalContext) -> None:
        """Along the sweep, the force falls exponentially to ``SWEEP_END_N``: a part ``d``
        links down the chain lets go where the force is its weight over ``through_share ** d``,
        so each link of the chain lands an even share of the way along."""
        mover = self.mover
        path = move_cup(mover.world, mover.q_now(), along, length, speed=SWEEP_SPEED,
                        ignore=(VOXELS, HIDDEN))  # fmt: skip
        if path.trajectory is None:
            return
        start, duration = self.robot.now(), max(path.trajectory.duration, 1e-3)

        def ramp(robot) -> None:
            done = min(1.0, (robot.now() - start) / duration)
            robot.set_magnet_force(goal.force_n * (SWEEP_END_N / goal.force_n) ** done)

        mover.straight(path, monitor=lambda r: ramp(r), cancel=ctx.cancel_event)

    def _shed(self, goal: ReleaseGoal, ctx: GoalContext) -> None:
        """Down until the table holds what hangs on, then away at an angle (seed 002)."""
        mover, world = self.mover, self.mover.world
        tables = [TABLE, *self.scene.table_parts()]
        with world.touching(tables, HAND_LINKS):
            down = descend(world, mover.q_now(), goal.height_m, speed=DESCENT_SPEED,
                           ignore=(VOXELS, HIDDEN), move_base=False)  # fmt: skip
        mover.straight(down, monitor=touch_monitor(self.robot, TOUCH_N), cancel=ctx.cancel_event)
        away_at_angle(mover, tables, goal.yaw, ctx)


def away_at_angle(mover, holding: list[str], yaw: float, ctx: GoalContext) -> None:
    """The hand up and away at ``SHED_ANGLE_DEG`` along ``yaw`` (seed 002): what holds a part
    back (the table under it, a hole's wall round it; ``holding``, which the hand may touch
    on the way) shears it off the face, where a straight rise would take it along."""
    world = mover.world
    a = math.radians(SHED_ANGLE_DEG)
    away = np.array([math.cos(yaw) * math.cos(a), math.sin(yaw) * math.cos(a), math.sin(a)])
    with world.touching(holding, HAND_LINKS):
        path = move_cup(world, mover.q_now(), away, SHED_M, speed=0.05, ignore=(VOXELS, HIDDEN))
    mover.straight(path, cancel=ctx.cancel_event)
