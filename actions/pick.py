"""The pick worker: plan to the pre-grasp, suction on, descend until seal or contact, lift.

The thesis's Pick_Object_Action_Server planned for the gripper centre only, so the hand pushed
the card away. Here the planning scene holds the hand, fingers and cup, built from the frame the
object was found in; the pre-grasp is the cup ``approach_offset_m`` back along the approach
from where it touches the top. The grasps are tried cheapest first until one plans
(:mod:`actions.grasps`): the thesis's two (the top's centre, along its normal, the hand's long
side along the object's, then turned by 90 degrees), the hand turned all round, the cup off
the centre, the approach tilted; each with the whole-body IK's base poses round the table
(the nearest first). The descent is a straight
line along the cup axis that stops the moment the pressure sensor reports a seal or the wrist
feels the surface: it never pushes through. Whether the grasp holds is Check_Pick's question.
"""

from __future__ import annotations

import math
from contextlib import AbstractContextManager
from dataclasses import dataclass, field, replace

import numpy as np

from actions import grasps
from actions.close_look import gets_close_look, take_close_look
from actions.descent import descend_to_seal, descent_path
from actions.grasps import Grasp
from actions.knee_look import look_under, step_back, worth_a_look
from actions.motion import Motion, MovingWorker, ended_by
from actions.neutral import backed
from actions.outcomes import MotionOutcome, PickOutcome
from actions.standpoint import standpoint
from actions.thinking import charge_perception
from actions.worker import GoalContext
from top_app.perception.localize import FOOTPRINT, MASS_KG, THICKNESS, ObjectEstimate
from top_app.perception.scene import perceive_scene, target_exclusion
from top_app.perception.seen_well import seen_in_part, smeared
from top_app.perception.table_plane import TablePlane
from top_app.planning.cartesian import CartesianFailure, back_off
from top_app.planning.kinematics import target_rotation
from top_app.planning.planner import CHECKS_PER_S, UNREACHABLE, PlanFailure, motion_free
from top_app.planning.scene import HIDDEN, TABLE, VOXELS, HeldObject
from top_app.robot.description import CUP_LINK, HAND_LINKS, HEAD_CAMERA_LINK
from top_app.robot.thinking import Thought
from top_app.robot.types import CameraFrame, Pose2D

#: a top seen at a lower elevation than this gets the close look (the thesis desk's far end:
#: 11 degrees; a card on a 0.83 m counter 0.8 m away: 6)
EDGE_ON_DEG = 8.0
#: a top tilted more than this from level gets the close look: the head camera's estimate of a
#: card on a tilted top came out 5 to 6 mm off in wild tries (the clause: within 5 mm)
TILTED_DEG = 3.0
#: the grasp search may spend the checks of this many plans in all (then the next viewpoint
#: or a standpoint is tried, as the thesis would)
SEARCH_PLANS = 6
LOW_HOVER = 0.5  # of the approach offset: the pre-grasp where the usual one is out of reach
#: a lift whose start meets the voxels where the object lay peels off this far without them
PEEL_M = 0.03


@dataclass(frozen=True)
class PickGoal:
    estimate: ObjectEstimate
    frame: CameraFrame  # the frame the object was found in: the planning scene comes from it
    mask: np.ndarray | None = None  # the detector's mask of the target in that frame
    table: TablePlane | None = None  # the top as the find's looks showed it, all together
    #: the close look whatever the class: a pick before this one lost the object (its
    #: estimate may be what failed the seal, and the lost object may lie elsewhere now)
    look_closely: bool = False


@dataclass
class PickResult:
    """``outcome``: picked (the motion completed; the seal is Check_Pick's to judge),
    no_plan (both grasp yaws failed; ``reason`` says why), not_there (the hand camera's close
    look found no such object under the hover), collision, aborted."""

    outcome: PickOutcome
    reason: str = ""
    sucked: bool = False
    planning_wall_s: float = 0.0
    attempts: list[dict] = field(default_factory=list)
    path: list[np.ndarray] = field(default_factory=list)
    descent_stop: str = ""
    cup_error_m: float | None = None  # planned pre-grasp vs the cup where it got
    grasp: str = ""  # which grasp (of :func:`actions.grasps.candidates`) was made
    standpoint: Pose2D | None = None  # no plan from here: where the base could stand instead
    close_look: dict | None = None  # the hand camera's close look, when it was made
    knee_look: dict | None = None  # the look under the table's edge, when it was made

    @property
    def planned(self) -> bool:
        """Whether a grasp had a plan (whatever came of it): the thesis's "planned"."""
        return self.outcome != PickOutcome.NO_PLAN

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "sucked": self.sucked,
            "planning_wall_s": round(self.planning_wall_s, 4),
            "descent_stop": self.descent_stop,
            "grasp": self.grasp,
            "standpoint": None
            if self.standpoint is None
            else [round(v, 3) for v in (self.standpoint.x, self.standpoint.y, self.standpoint.yaw)],
            "attempts": self.attempts,
            "close_look": self.close_look,
            "knee_look": self.knee_look,
        }


def held_object(
    estimate: ObjectEstimate, grasp: Grasp | None = None, cup_rotation: np.ndarray | None = None
) -> HeldObject:
    """The object as it hangs on the cup (its class's size where known, else the size seen):
    centred, or off the axis and turned as ``grasp``
    holds it, in the cup frame the arm reached (``cup_rotation``, from the joint states; the
    grasp's own when not given). The cup is round, so the arm may reach the grasp's yaw
    half a turn round: taken from the grasp, a 12 mm offset came out on the wrong side, the
    transport pose tilted the box away from under the cup and the seal broke in the fold
    (wild seed 193 try 4)."""
    # the class's own size where it is known: a seen extent may be smeared or cut (a card seen
    # 105 x 68 mm made the drag in the box look 10 mm longer than it was: wild seed 229 try 5)
    length, width = FOOTPRINT.get(estimate.label, estimate.extent)
    thickness = THICKNESS.get(estimate.label, 0.01)
    mass = MASS_KG.get(estimate.label, 0.0)
    if grasp is None:
        return HeldObject(float(length), float(width), thickness, mass_kg=mass)
    # columns: the cup frame's axes, map frame
    cup = target_rotation(grasp.axis, grasp.yaw) if cup_rotation is None else cup_rotation
    centre = np.asarray(estimate.position, float) - grasp.point
    ox, oy = float(cup[:, 0] @ centre), float(cup[:, 1] @ centre)
    long_side = np.array([math.cos(estimate.yaw), math.sin(estimate.yaw), 0.0])
    vx, vy = float(cup[:, 0] @ long_side), float(cup[:, 1] @ long_side)
    turn = math.atan2(-vx, vy)
    return HeldObject(float(length), float(width), thickness, (ox, oy), turn, mass)


def seen_edge_on(estimate: ObjectEstimate, frame: CameraFrame) -> bool:
    """Whether the head camera saw the top face at less than ``EDGE_ON_DEG`` (a high counter,
    a far one): its estimate can be centimetres off, so the pick takes the close look."""
    ray = np.asarray(estimate.position, float) - np.asarray(frame.pose.position, float)
    normal = np.asarray(estimate.normal, float)
    sine = abs(float(ray @ normal)) / max(float(np.linalg.norm(ray)), 1e-9)
    return math.degrees(math.asin(min(1.0, sine))) < EDGE_ON_DEG


def tilted(estimate: ObjectEstimate) -> bool:
    """Whether the estimate's top is tilted more than ``TILTED_DEG`` from level."""
    normal = np.asarray(estimate.normal, float)
    cosine = abs(float(normal[2])) / max(float(np.linalg.norm(normal)), 1e-9)
    return math.degrees(math.acos(min(1.0, cosine))) > TILTED_DEG


class PickWorker(MovingWorker):
    action = "pick"
    #: how far above the touch point the current pre-grasp is (the approach offset, or less
    #: where that is out of reach)
    hover_m = 0.10

    def run(self, goal: PickGoal, ctx: GoalContext) -> PickResult:
        est = goal.estimate
        self.scene.detach()
        seen_at = self.mover.q_now()  # where the robot stands as the frame was taken
        self._perceive(goal, est, seen_at)
        result = PickResult(PickOutcome.NO_PLAN)
        candidates = grasps.chosen(self.settings.grasp_chooser, est, seen_at[:2])
        motion, grasp = self._approach(candidates, result, ctx)
        if motion is None and self._looked_under_edge(goal, est, seen_at, result, ctx):
            motion, grasp = self._approach(candidates, result, ctx)
        if motion is None or grasp is None:
            q, offset = self.mover.q_now(), self.settings.approach_offset_m
            result.standpoint = standpoint(self.scene, candidates, q, (offset, offset * LOW_HOVER))
            return result
        if not motion.ok:
            return self._failed(result, motion, ctx)
        result.grasp = grasp.label
        cup = self.robot.link_pose(CUP_LINK).position
        result.cup_error_m = float(np.linalg.norm(cup - grasp.hover(self.hover_m)))
        if self._looks_closely(goal):
            chosen = grasp

            def replan(centre: np.ndarray) -> Motion:
                moved = replace(chosen, point=chosen.point + (centre - est.position))
                turned = replace(moved, yaw=moved.yaw + math.pi / 2)
                again, _ = self._approach([moved, turned], result, ctx)
                return again or Motion(MotionOutcome.NO_PLAN, result.reason)

            look = take_close_look(self.robot, self.mover, est, replan, ctx)
            result.close_look = look.summary()
            if not look.ok:
                return self._failed(result, look.motion, ctx)
            if look.absent:  # nothing there to descend on: the head camera saw something else
                result.outcome, result.reason = PickOutcome.NOT_THERE, look.reason
                return result
            grasp = replace(grasp, point=grasp.point + (look.estimate.position - est.position))
            goal = replace(goal, estimate=look.estimate)
            if look.seen:  # the planning scene leaves out the object where it really is
                self._perceive(goal, look.estimate, seen_at)
        return self._descend_and_lift(goal, grasp, result, ctx)

    def _looks_closely(self, goal: PickGoal) -> bool:
        """Whether the hand camera checks the estimate from the hover: a small object, a top
        seen edge on, in part or smeared, a tilted top, or a pick again after the object was
        lost."""
        est = goal.estimate
        small = gets_close_look(est.label, self.settings.close_look_below_m, max(est.extent))
        poorly = seen_in_part(est) or smeared(est) or seen_edge_on(est, goal.frame) or tilted(est)
        return small or poorly or goal.look_closely

    def _lift(self, ctx: GoalContext) -> Motion:
        """Away from the top along the cup axis, the object on the cup still touching it.
        Where the held object's model meets the seen voxels where it lay (what a partial
        mask left of it, the shadow behind it), it first peels ``PEEL_M`` off regardless:
        the hand came down through the space above it (wild seed 149 try 2: no lift at
        all, and the fold from the top swept the box into a can)."""
        world, offset = self.mover.world, self.settings.approach_offset_m
        up = back_off(world, self.mover.q_now(), offset, ignore=(TABLE,), speed=0.08)
        if up.trajectory is None and up.reason is CartesianFailure.COLLISION:
            peel = back_off(
                world, self.mover.q_now(), PEEL_M, ignore=(TABLE, VOXELS, HIDDEN), speed=0.08
            )
            motion = self.mover.straight(peel, contact=False, cancel=ctx.cancel_event)
            if not motion.ok:
                return motion
            up = back_off(world, self.mover.q_now(), offset - PEEL_M, ignore=(TABLE,), speed=0.08)
        return self.mover.straight(up, contact=False, cancel=ctx.cancel_event)

    def _perceive(self, goal: PickGoal, est: ObjectEstimate, seen_at: np.ndarray) -> None:
        """The planning scene from the frame the object was found in, the object left out: by
        its mask and by its footprint where ``est`` puts it (a partial mask leaves the rest of
        a box in the voxels, where the descent would stop on it, until a close look corrects
        the estimate). ``seen_at``: the robot's configuration when the frame was taken (its
        own body is left out there, and the fold looks again once the base has moved)."""
        if goal.table is not None:  # the frame may show only part of it: a look aside
            self.scene.remember(goal.table)
        self.scene.update(perceive_scene(goal.frame, target=est, target_mask=goal.mask), seen_at)
        charge_perception(self.robot, Thought.SCENE)
        self.mover.watch_exclude = [target_exclusion(est, margin=0.03)]

    def _approach(
        self, candidates: list[Grasp], result: PickResult, ctx: GoalContext
    ) -> tuple[Motion | None, Grasp | None]:
        """Plan to each grasp's pre-grasp in turn (cheapest first) and go with the first
        plan; (None, None) when none has a plan, ``result`` keeps every attempt. Where no
        grasp's pre-grasp is within reach at all (a high counter: the hand cannot point down
        10 cm above it), they are tried again with the pre-grasp half as high."""
        offset = self.settings.approach_offset_m
        tries = [(g, offset) for g in candidates]
        spent = 0  # collision checks of the search so far: it is bounded, like every plan
        budget = SEARCH_PLANS * self.settings.planning_time_s * CHECKS_PER_S
        for k, (grasp, hover) in enumerate(tries):
            ctx.check_cancel()
            if spent >= budget:
                result.reason = f"{result.reason} (the grasp search spent {spent} checks)"
                break
            self.hover_m = hover  # the descent from the pre-grasp is this long
            planned = self.mover.plan_to_cup(
                grasp.hover(hover),
                grasp.axis,
                grasp.yaw,
                goal_ok=self._descent_free,
                max_goals=3 if k == 0 else 1,  # the first grasp gets more base poses
            )
            spent += planned.checks
            result.planning_wall_s += planned.planning_wall_s
            result.attempts.append(
                {
                    "grasp": grasp.label + ("" if hover == offset else ", low hover"),
                    "yaw_deg": round(math.degrees(grasp.yaw), 1),
                    "ok": planned.ok,
                    "reason": planned.reason,
                    "planning_wall_s": round(planned.planning_wall_s, 4),
                }
            )
            ctx.feedback({"phase": "plan", "grasp": grasp.label, "ok": planned.ok})
            if planned.ok:
                ctx.feedback({"phase": "approach", "waypoints": len(planned.path)})
                result.path, result.reason = planned.path, ""
                return self.mover.execute(planned, cancel=ctx.cancel_event), grasp
            result.reason = planned.reason
            if planned.reason is PlanFailure.WALL_CAP:
                break  # a broken solve: no more tries on the clock's word
            first_pass_done = k == len(candidates) - 1
            if first_pass_done and all(a["reason"] in UNREACHABLE for a in result.attempts):
                tries += [(g, offset * LOW_HOVER) for g in candidates]
        return None, None

    def _looked_under_edge(
        self,
        goal: PickGoal,
        est: ObjectEstimate,
        seen_at: np.ndarray,
        result: PickResult,
        ctx: GoalContext,
    ) -> bool:
        """When no grasp had a configuration at all, look under the table's near edge for
        knee space (:mod:`actions.knee_look`); True if it showed more, so the search is worth
        repeating."""
        table = self.scene.table
        if not result.attempts or any(a["reason"] not in UNREACHABLE for a in result.attempts):
            return False
        if not worth_a_look(table):
            return False
        assert table is not None
        eye = self.robot.link_pose(HEAD_CAMERA_LINK).position
        back = self._step_back(step_back(table, eye, seen_at[:2]), ctx)
        ctx.feedback({"phase": "look under the edge", "stepped_back_m": back})
        look = look_under(
            self.robot, table, seen_at[:2], np.asarray(est.position, float), ctx.cancel_event
        )
        result.knee_look = {**look.summary(), "stepped_back_m": round(back, 3)}
        if look.free_m2 <= look.free_before_m2:
            return False
        self.scene.remember(look.table)  # the views of one table merge, knee space and all
        self._perceive(goal, est, seen_at)
        result.knee_look["grasps_before"] = len(result.attempts)
        result.attempts.clear()  # the search starts again in the scene with the knee space
        return True

    def _step_back(self, distance: float, ctx: GoalContext) -> float:
        """Move the base ``distance`` back along its heading if the planning scene has room
        (the controllers' safety stop still guards it); how far it went."""
        q = self.mover.q_now()
        target = backed(q, distance)
        if distance <= 0 or not motion_free(self.mover.world, q, target):
            return 0.0
        trajectory = self.mover.timed([q, target])
        motion = self.mover.follow(trajectory, watch=False, cancel=ctx.cancel_event)
        return float(np.linalg.norm(self.mover.q_now()[:2] - q[:2])) if motion.ok else 0.0

    def _descent_free(self, q: np.ndarray) -> bool:
        """Whether the cup can go straight down from ``q`` to the object (table ignored)."""
        with self._onto_table():
            return descent_path(self.mover.world, q, self.hover_m).ok

    def _onto_table(self) -> AbstractContextManager[None]:
        """The cup and the hand may touch the table top the object lies on; the arm may not
        (a tilted approach from a base under the edge swings the arm's elbow over it)."""
        return self.mover.world.touching(TABLE, HAND_LINKS)

    def _failed(self, result: PickResult, motion: Motion, ctx: GoalContext) -> PickResult:
        return ended_by(result, motion, ctx, PickOutcome.COLLISION, PickOutcome.ABORTED)

    def _descend_and_lift(
        self, goal: PickGoal, grasp: Grasp, result: PickResult, ctx: GoalContext
    ) -> PickResult:
        robot = self.robot
        ctx.feedback({"phase": "descend"})
        failed, result.descent_stop = descend_to_seal(
            robot, self.mover, self.hover_m, ctx.cancel_event, self._onto_table
        )
        if failed is not None:
            return self._failed(result, failed, ctx)
        result.sucked = robot.suction().sucked
        if result.sucked:
            reached = robot.link_pose(CUP_LINK).rotation.as_matrix()
            self.scene.attach(held_object(goal.estimate, grasp, reached))
        ctx.feedback({"phase": "lift", "sucked": result.sucked})
        motion = self._lift(ctx)
        if not motion.ok and motion.status is not MotionOutcome.NO_PLAN:
            return self._failed(result, motion, ctx)
        result.outcome = PickOutcome.PICKED
        return result
