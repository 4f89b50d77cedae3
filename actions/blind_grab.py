"""Stage one of the two-stage picking (seeds 000 and 002): a blind grab into a bin of steel
parts with the magnet (their release onto the work table: :mod:`actions.release`).

Neither seed looks at the pile: its depth is chipped and wrong on shiny parts. The bin is
located by its marker (its walls join the planning scene); the magnet, set to the grab's
force, goes down the bin's middle (an aim that goes round it grab by grab) until the
wrist senses contact (seed 000), dwells while the field draws parts on, and rises over the rim.
What it holds is weighed by the wrist: the grab's count is its weight over one part's (the
magnet has no pressure sensor; the wrist is its counterpart).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from actions.box_search import locate_box
from actions.motion import Motion, MovingWorker, ended_by, touch_monitor
from actions.outcomes import MotionOutcome, PickOutcome
from actions.weighing import WEIGH_S, weigh
from actions.worker import GoalContext
from top_app.planning.cartesian import CartesianFailure, by_arm_lift, descend, lift, move_cup
from top_app.planning.scene import (
    BIN_PREFIX,
    HIDDEN,
    TABLE,
    VOXELS,
    HeldObject,
    StorageBoxModel,
)
from top_app.robot.description import CUP_LINK, HAND_LINKS

DOWN = np.array([0.0, 0.0, -1.0])
HOVER_OVER_RIM_M = 0.04  # the face over the rim before the blind descent
FLOOR_MARGIN_M = 0.01  # the descent may end this far above the bin's floor at the most
DESCENT_SPEED = 0.03  # m/s: into a pile, slowly, for the wrist to feel it
TOUCH_N = 4.0  # the wrist's change that is the pile's touch
DWELL_S = 0.4  # the face rests on the pile for the field to draw parts on
CLUSTER_M = (0.07, 0.07, 0.05)  # what hangs under the face, as the planner sees it
RIM_CLEAR_M = 0.06  # the face this far over the rim when it has risen (a cluster hangs below)
TARGET_BELOW_M = 0.01  # a targeted descent ends this far under the point the depth gave
#: the aim's spread over the bin's floor (a share of its inner half size): grabs go where
#: the pile is, not at the walls
AIM_SHARE = 0.5
SHAKE_M, SHAKES = 0.015, 2  # over the bin, the hand shaken sideways: what only lies on the
#: cluster, held by nothing, falls back into the bin and not off it on the way
#: the hand's goals keep the base this near where it stands (the stand the mission chose):
#: free to go anywhere, a plan drove the base 40 cm aside, under the part of the bench the head
#: had not seen, and into it
MAX_BASE_SHIFT_M = 0.25


def near_the_stand(mover, stand: tuple[float, float] | None = None) -> dict:
    """``plan_to_cup``'s screening for goals that keep the base near the ``stand`` (the
    mission's waypoint; where it stands now if not given), the nearest first: the base drifts
    a little with every whole-body plan, and measured from where it stood last, the drift of
    a task's many moves added up (a drop into the box 0.4 m aside had no IK left)."""
    here = mover.q_now()[:2]
    base = here if stand is None else np.asarray(stand, float)

    def shift(q: np.ndarray) -> float:
        return float(np.hypot(*(q[:2] - base)))

    drift = float(np.hypot(*(here - base)))
    return {
        "goal_ok": lambda q: shift(q) <= MAX_BASE_SHIFT_M,
        "prefer": shift,
        # the IK's base bounded there too: its first few solutions, free to go anywhere, had
        # all gone farther (a release over the table had none left, the third time round)
        "max_base_travel": MAX_BASE_SHIFT_M + drift,
    }


@dataclass(frozen=True)
class BlindGrabGoal:
    bin: str
    model: StorageBoxModel
    look_at: np.ndarray  # where the bin is expected (the head looks there for its marker)
    force_n: float  # the grab's magnet force (seed 002: set per stage)
    part_kg: float  # one part's mass, the weighing's unit
    aim: tuple[float, float] = (0.0, 0.0)  # in [-1, 1]^2 of the floor's spread, bin frame
    stand: tuple[float, float] | None = None  # the waypoint the base keeps near (map x, y)
    #: a pick point of the pile seen in its depth (map frame): down onto it instead of the
    #: aim, no deeper than ``TARGET_BELOW_M`` under it (the single-stage baseline's pick)
    target: tuple[float, float, float] | None = None


@dataclass
class BlindGrabResult:
    outcome: PickOutcome
    reason: str = ""
    held_kg: float = 0.0  # weighed by the wrist over the rim
    empty_force: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the empty hand's, face down
    descent_stop: str = ""
    bin_pose: tuple[float, float, float, float] | None = None  # x, y, z, yaw of the bin
    attempts: list[dict] = field(default_factory=list)

    def count(self, part_kg: float) -> int:
        """The grab's parts by weight."""
        return max(0, round(self.held_kg / part_kg))

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "held_kg": round(self.held_kg, 4),
            "descent_stop": self.descent_stop,
            "bin_pose": None if self.bin_pose is None else [round(v, 3) for v in self.bin_pose],
        }


class BlindGrabWorker(MovingWorker):
    action = "blind_grab"

    def run(self, goal: BlindGrabGoal, ctx: GoalContext) -> BlindGrabResult:
        robot, scene = self.robot, self.scene
        result = BlindGrabResult(PickOutcome.NO_PLAN)
        located = locate_box(robot, goal.model, goal.look_at, cancel=ctx.cancel_event)
        ctx.check_cancel()
        known = scene.bins.get(goal.bin)
        if located is None and known is None:
            result.reason = f"bin {goal.bin}: marker {goal.model.marker_id} not seen"
            return result
        pose = located[0] if located is not None else known[1]
        scene.set_bin(goal.bin, goal.model, pose)
        scene.detach()
        yaw = float(pose.rotation.as_euler("xyz")[2])
        result.bin_pose = (*(float(v) for v in pose.position), yaw)
        model = goal.model
        inner = np.asarray(model.size[:2], float) - 2 * model.wall_m
        floor_z = float(pose.position[2]) - model.size[2] / 2 + model.wall_m
        rim_z = model.rim_height(pose)
        offset = np.clip(goal.aim, -1.0, 1.0) * AIM_SHARE * inner / 2
        at = pose.position[:2] + pose.rotation.as_matrix()[:2, :2] @ offset
        deepest = floor_z + FLOOR_MARGIN_M
        if goal.target is not None:
            at = np.asarray(goal.target[:2], float)
            deepest = max(deepest, float(goal.target[2]) - TARGET_BELOW_M)
        hover = np.array([at[0], at[1], rim_z + HOVER_OVER_RIM_M])
        blind = (VOXELS, HIDDEN)  # the pile's depth is not to be trusted, nor needed
        planned = self.mover.plan_to_cup(
            hover, DOWN, yaw + math.pi / 2, ignore=blind, **near_the_stand(self.mover, goal.stand)
        )
        result.attempts.append({"hover": [round(v, 3) for v in hover], "ok": planned.ok})
        if not planned.ok:
            result.reason = f"no plan over the bin: {planned.reason}"
            return result
        motion = self.mover.execute(planned, cancel=ctx.cancel_event)
        if not motion.ok:
            return ended_by(result, motion, ctx, PickOutcome.COLLISION, PickOutcome.ABORTED)
        robot.wait(WEIGH_S)
        empty = robot.wrist_wrench().force.copy()
        result.empty_force = (float(empty[0]), float(empty[1]), float(empty[2]))
        robot.set_magnet_force(goal.force_n)
        stop = self._descend(hover[2] - deepest, blind, goal.bin, ctx)
        if isinstance(stop, Motion):
            robot.set_magnet_force(0.0)
            return ended_by(result, stop, ctx, PickOutcome.COLLISION, PickOutcome.ABORTED)
        result.descent_stop = stop
        robot.wait(DWELL_S)
        scene.attach(HeldObject(*CLUSTER_M, mass_kg=0.0))
        # up the way the face came down, the cluster (modelled larger than it is) let through
        # the pile, the bin and the bench it stands on, as a real one is
        cup_z = float(robot.link_pose(CUP_LINK).position[2])
        bins = tuple(scene.names(f"{BIN_PREFIX}{goal.bin}"))
        up = lift(self.mover.world, self.mover.q_now(), rim_z + RIM_CLEAR_M - cup_z,
                  ignore=(*blind, *bins, TABLE, *scene.table_parts()), speed=0.06,
                  move_base=False)  # fmt: skip
        motion = self.mover.straight(up, cancel=ctx.cancel_event)
        if not motion.ok:
            return ended_by(result, motion, ctx, PickOutcome.COLLISION, PickOutcome.ABORTED)
        self._shake(yaw, ctx)
        result.held_kg = weigh(robot, empty)
        result.outcome = PickOutcome.PICKED
        return result

    def _shake(self, yaw: float, ctx: GoalContext) -> None:
        """Sideways and back over the bin, ``SHAKES`` times."""
        side = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        for k in range(2 * SHAKES):
            sign = 1.0 if k % 2 == 0 else -1.0
            path = move_cup(self.mover.world, self.mover.q_now(), sign * side,
                            SHAKE_M if k in (0, 2 * SHAKES - 1) else 2 * SHAKE_M, speed=0.2,
                            check_collisions=False, move_base=False)  # fmt: skip
            self.mover.straight(path, cancel=ctx.cancel_event)

    def _descend(self, distance: float, blind, bin_name: str, ctx: GoalContext) -> Motion | str:
        """Down the bin's middle until the wrist feels the pile (or near the floor): how it
        ended, or the motion that failed."""
        world = self.mover.world
        floor = [f"{BIN_PREFIX}{bin_name}#0", TABLE, *self.scene.table_parts()]
        q = self.mover.q_now()
        with world.touching(floor, HAND_LINKS):
            path = descend(world, q, distance, ignore=blind, speed=DESCENT_SPEED,
                           move_base=False)  # fmt: skip
            if path.reason is CartesianFailure.IK_FAILED:  # face down: the lift alone, exactly
                path = by_arm_lift(world, q, -distance, ignore=blind, speed=DESCENT_SPEED)
        touching = touch_monitor(self.robot, TOUCH_N)
        motion = self.mover.straight(path, monitor=touching, cancel=ctx.cancel_event)
        if motion.status in (MotionOutcome.COLLISION, MotionOutcome.ABORTED):
            return motion
        ctx.check_cancel()
        if motion.reason:
            return motion.reason
        return "end_of_descent" if path.ok else f"{path.reason} at {path.fraction:.0%}"
