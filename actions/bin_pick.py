"""The pick from a bin: the cup onto one pick point of the pile, sealed, lifted over the rim.

The look (:mod:`actions.bin_look`) chose the point and its object; this worker plans the
cup onto it with the bin's walls and the rest of the pile in the planning scene, the target
left out. Seed 001 tilts its tool in 5-degree steps away from a wall that a straight approach
would touch; here the straight approach comes first with the hand turned all round, then the
tilted ones (the hand leaning in from the bin's middle), up to ``TILT_LIMIT_DEG``: the most
the HSR's flat 18 mm cup seals at, pressed onto a flat face tilted to its axis (at 15 degrees
the far side of its lip stands 4.7 mm off the face when the near side touches, and nothing
seals: three of seed 41's random bin_d picks). The collision test is the
planner's own model of the arm's links, not the seed's two spheres: on the HSR the wrist sits
19 cm up the cup's axis, above the rim wherever the cup can be (docs/bin-picking.md).

The descent stops at a seal or a touch, as the table pick's does; the lift takes the object
straight up until its bottom clears the rim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from actions.bin_candidates import Candidate
from actions.bin_close_look import centre_over
from actions.bin_look import BinLookResult
from actions.bin_slide import MIN_SLIDE_M, Tip
from actions.descent import descend_to_seal, descent_reaches
from actions.grasps import Grasp, tilted_axis
from actions.motion import Motion, MovingWorker, ended_by
from actions.outcomes import MotionOutcome, PickOutcome
from actions.pick import PEEL_M, held_object
from actions.place import let_go
from actions.thinking import charge_perception
from actions.weighing import weigh
from actions.worker import GoalContext
from top_app.perception.localize import ObjectEstimate
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.scene import perceive_scene
from top_app.planning.cartesian import CartesianResult, lift, move_cup, tip_cup
from top_app.planning.planner import CHECKS_PER_S, PlanFailure
from top_app.planning.scene import BIN_PREFIX, HIDDEN, TABLE, VOXELS
from top_app.robot.description import CUP_LINK, HAND_LINKS
from top_app.robot.thinking import Thought

HOVER_M = 0.08  # the pre-grasp above the pick point, along the approach, at least
#: and at least this far above the rim: the planner's goal in the free space over the bin, the
#: way down between the walls the descent's straight line (checked), not the planner's search
HOVER_OVER_RIM_M = 0.03
TILT_STEP_DEG = 5.0  # seed 001's step
TILT_LIMIT_DEG = 10.0  # tests/sim/test_suction_physics.py: sealed at 10, not at 12 or 15
#: the hand's long side from the object's major axis, all round: the cup sits on one finger,
#: 29 mm off the palm's middle, so a half turn puts the palm on the other side of the point
#: (a box leaning into a corner met the wall with the palm at every one of the first four:
#: fresh seed 83's random bin_c try 2)
HAND_TURNS_DEG = (0.0, 90.0, 45.0, 135.0, 180.0, 270.0, 225.0, 315.0)
RIM_CLEAR_M = 0.04  # the held object's bottom this far over the rim at the end of the lift
SEARCH_PLANS = 8  # the search's bounded work, in plans' worth of collision checks
#: a pick's base pose stays this near the stand the bin was seen from, the nearest planned
#: first: the whole-body IK also offers poses behind the bench, facing back, 1.2 m away,
#: which no plan within the budget reaches (five of them timed out for one box and spent the
#: search's budget: random bin_c try 3); the bench's end, 0.9 m away, is a stand a plan
#: reaches (seed 41's random bin_c try 5: nothing nearer reached the pile's top box)
MAX_BASE_SHIFT_M = 1.0
#: the held object is modelled as thick as its model where it was registered, else as its top
#: stood above the bin's floor (it may lie on others and be thinner: the placement lowers it
#: until it meets the table), at most this
MAX_THICKNESS_M = 0.15
WEIGH_S = 0.3  # the arm rests this long before the wrist's force is read for a weight
MIN_TIP = 0.5  # the share of a tip's turn that must be free for it to be made
SLIDE_SPEED = 0.03  # m/s of the cup in a slide: slow, the object dragged over what it lies on
SLIDE_RISE_M = 0.03  # the cup raised this far off a slid object once it let go
MAX_MASS_KG = 1.2  # the HSR's payload


@dataclass(frozen=True)
class BinPickGoal:
    look: BinLookResult
    candidate: Candidate
    rim_z: float  # the bin's rim, map frame
    #: where sealed, slide the object by this (map x, y) and let it go rather than lift it
    #: (:func:`actions.bin_slide.slide_for`)
    slide: tuple[float, float] | None = None
    #: where sealed, tip the standing object over by the first of these with room, and let it
    #: go (:func:`~actions.bin_slide.tip_for`)
    tips: tuple[Tip, ...] = ()


@dataclass
class BinPickResult:
    outcome: PickOutcome
    reason: str = ""
    sucked: bool = False
    grasp: str = ""
    tilt_deg: float = 0.0
    descent_stop: str = ""
    attempts: list[dict] = field(default_factory=list)
    planning_wall_s: float = 0.0
    cup_yaw: float = 0.0  # the hand's long side when it sealed (map yaw)
    held_kg: float | None = None  # the held object's mass, weighed by the wrist after the lift
    slid_m: float = 0.0  # how far the object was slid (outcome ``slid``)
    tipped_deg: float = 0.0  # how far its top was turned to tip it over (outcome ``slid``)
    close_look: dict | None = None  # the hand camera's centring over a round object
    #: with no plan: a base pose (x, y, yaw) beyond ``MAX_BASE_SHIFT_M`` from which the IK
    #: reaches the point, descends and lifts (the bench's far side, for a far corner): a
    #: stand the drive can take the robot to, round the bench
    far_base: tuple[float, float, float] | None = None

    @property
    def planned(self) -> bool:
        return self.outcome != PickOutcome.NO_PLAN

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "sucked": self.sucked,
            "grasp": self.grasp,
            "tilt_deg": self.tilt_deg,
            "descent_stop": self.descent_stop,
            "attempts": self.attempts,
            "planning_wall_s": round(self.planning_wall_s, 4),
            "held_kg": None if self.held_kg is None else round(self.held_kg, 4),
            "slid_m": round(self.slid_m, 3),
            "tipped_deg": self.tipped_deg,
            "close_look": self.close_look,
            "far_base": None if self.far_base is None else [round(v, 3) for v in self.far_base],
        }


def target_region(c: Candidate) -> ExcludeBox:
    """The chosen object as the voxels leave it out: its top's rectangle round its centre,
    from the floor to its top. Not round the pick point, nor up to it: a point part way to
    an end left the rest of a box in the scene, and a top tilted 21 degrees rose 11 mm over
    its point; the cup met its own target's voxels 1 cm above it (seed 41's random bin_box
    try 2, from both sides of the bench)."""
    major, minor, _ = c.size
    top = max(float(c.blob.top_m), float(c.pick.z))  # over the floor (``size``: a model's own)
    floor_z = float(c.point[2]) - float(c.pick.z)  # the pick point's height over the floor
    centre = np.array([c.centre[0], c.centre[1], floor_z + top / 2])
    return ExcludeBox(centre, np.array([major / 2, minor / 2, top / 2 + 0.01]), c.yaw, 0.012)


def estimate_of(c: Candidate) -> ObjectEstimate:
    """The chosen object as a pick estimate (no class: the slices do not know one), centred
    where its top is: a pick point off the centre holds it off the cup's axis, and the fold's
    transport pose is chosen for where its weight hangs."""
    return ObjectEstimate(
        "pile_object", np.asarray(c.centre, float), np.asarray(c.normal, float), c.yaw,
        (c.size[0], c.size[1]), 0, "slices", float(c.pick.score),
    )  # fmt: skip


def grasps(c: Candidate, centre: np.ndarray) -> list[tuple[Grasp, float]]:
    """Straight approaches with the hand turned all round, then tilted ones leaning in from
    the bin's middle ``centre``, 5 degrees a step: (grasp, tilt)."""
    normal = np.asarray(c.normal, float)
    towards = np.asarray(centre, float) - np.asarray(c.point, float)
    towards[2] = 0.0
    out = []
    steps = int(TILT_LIMIT_DEG / TILT_STEP_DEG)
    for k in range(steps + 1):
        tilt = k * TILT_STEP_DEG
        if k and np.linalg.norm(towards) < 1e-6:
            break
        axis = tilted_axis(normal, towards, tilt) if k else -normal / np.linalg.norm(normal)
        for turn in HAND_TURNS_DEG:
            yaw = c.yaw + math.radians(turn)
            label = f"turned {turn:.0f}" + (f", tilted {tilt:.0f}" if k else "")
            grasp = Grasp(np.asarray(c.point, float), axis, yaw, tilt + turn / 100, label)
            out.append((grasp, tilt))
    return out


class BinPickWorker(MovingWorker):
    action = "bin_pick"
    hover_m = HOVER_M

    def run(self, goal: BinPickGoal, ctx: GoalContext) -> BinPickResult:
        look, cand = goal.look, goal.candidate
        self.scene.detach()
        assert look.frame is not None and look.pose is not None
        region = target_region(cand)
        scene = perceive_scene(look.frame, exclude=[*look.exclude, region])
        self.scene.update(scene, self.mover.q_now())
        charge_perception(self.robot, Thought.SCENE)
        self.mover.watch_exclude = [region]
        result = BinPickResult(PickOutcome.NO_PLAN)
        tries = grasps(cand, look.pose.position)
        if not self.settings.bin_tilts:
            tries = [(g, tilt) for g, tilt in tries if tilt == 0.0]
        thickness = min(cand.size[2], MAX_THICKNESS_M)
        self.hover_m = max(HOVER_M, goal.rim_z + HOVER_OVER_RIM_M - float(cand.point[2]))
        motion, grasp = self._approach(tries, result, ctx, goal.rim_z + RIM_CLEAR_M + thickness)
        if motion is None or grasp is None:
            return result
        if not motion.ok:
            return self._failed(result, motion, ctx)
        look = centre_over(self.robot, self.mover, cand, ctx)
        if look is not None:
            result.close_look = look.summary()
            if not look.ok:
                return self._failed(result, look.motion, ctx)
            if look.absent:  # no round top there: a pushpin on its side, or nothing
                result.outcome, result.reason = PickOutcome.NOT_THERE, look.reason
                return result
        return self._descend_and_lift(goal, grasp, result, ctx)

    def _approach(self, tries, result: BinPickResult, ctx: GoalContext, clear_z: float):
        """The first grasp of ``tries`` with a plan to its hover, from a base pose near the
        stand (the nearest first), from which the descent is free and the cup can be lifted
        back up to ``clear_z`` (the held object over the rim)."""
        spent, budget = 0, SEARCH_PLANS * self.settings.planning_time_s * CHECKS_PER_S

        base = self.mover.q_now()[:2]

        def shift(q: np.ndarray) -> float:
            return float(np.hypot(*(q[:2] - base)))

        def pickable(q: np.ndarray) -> bool:
            with self._onto_floor():
                down = descent_reaches(self.mover.world, q, self.hover_m)
            return down is not None and self._liftable(down, clear_z)

        def goal_ok(q: np.ndarray) -> bool:
            if shift(q) <= MAX_BASE_SHIFT_M:
                return pickable(q)
            if result.far_base is None and pickable(q):
                result.far_base = (float(q[0]), float(q[1]), float(q[2]))
            return False

        for k, (grasp, tilt) in enumerate(tries):
            ctx.check_cancel()
            if spent >= budget:
                result.reason = f"{result.reason} (the grasp search spent {spent} checks)"
                break
            planned = self.mover.plan_to_cup(
                grasp.hover(self.hover_m),
                grasp.axis,
                grasp.yaw,
                goal_ok=goal_ok,
                max_goals=2 if k == 0 else 1,
                prefer=shift,
            )
            spent += planned.checks
            result.planning_wall_s += planned.planning_wall_s
            result.attempts.append(
                {"grasp": grasp.label, "ok": planned.ok, "reason": planned.reason}
            )
            if planned.ok:
                result.grasp, result.tilt_deg, result.cup_yaw = grasp.label, tilt, grasp.yaw
                result.reason = ""
                return self.mover.execute(planned, cancel=ctx.cancel_event), grasp
            result.reason = planned.reason
            if planned.reason is PlanFailure.WALL_CAP:
                break
        return None, None

    def _liftable(self, q: np.ndarray, clear_z: float) -> bool:
        """Whether the arm can raise the cup from the pick point (``q``, the descent's end)
        straight up to ``clear_z`` with the base still (the lift's own terms): a pick reached
        with the arm flexed far down left 1.5 cm of lift, and the held box stayed below the
        rim (random bin_c try 2)."""
        world = self.mover.world
        world.set_configuration(q)
        height = clear_z - float(world.link_pose(CUP_LINK)[0][2])
        if height <= 0.0:
            return True
        return lift(world, q, height, check_collisions=False, move_base=False).ok

    def _bin_parts(self) -> list[str]:
        """The planning scene's names of every bin's floor and walls."""
        return [n for name in self.scene.bins for n in self.scene.names(f"{BIN_PREFIX}{name}")]

    def _onto_floor(self):
        """The descent's checks let the hand touch the bins' floors: a packet 5 mm thick lies
        within the scene's padding of the floor, and the straight line down stopped 1 cm
        short of it (random bin_a try 1: three picks that did not reach the packet)."""
        floors = [f"{BIN_PREFIX}{name}#0" for name in self.scene.bins]
        # and the bench under a bin's floor, which its padding reaches through the floor
        under = [TABLE, *self.scene.table_parts()]
        return self.mover.world.touching([*floors, *under], HAND_LINKS)

    def _failed(self, result: BinPickResult, motion: Motion, ctx: GoalContext) -> BinPickResult:
        return ended_by(result, motion, ctx, PickOutcome.COLLISION, PickOutcome.ABORTED)

    def _descend_and_lift(
        self, goal: BinPickGoal, grasp: Grasp, result: BinPickResult, ctx: GoalContext
    ) -> BinPickResult:
        robot = self.robot
        robot.wait(WEIGH_S)
        empty = robot.wrist_wrench().force.copy()  # the hand's own weight, at the hover
        failed, result.descent_stop = descend_to_seal(
            robot, self.mover, self.hover_m, ctx.cancel_event, self._onto_floor
        )
        if failed is not None:
            return self._failed(result, failed, ctx)
        result.sucked = robot.suction().sucked
        if result.sucked and goal.tips and self._tip(goal, result, ctx):
            return result
        if result.sucked and goal.slide is not None and self._slide(goal, result, ctx):
            return result
        if result.sucked:
            reached = robot.link_pose(CUP_LINK).rotation.as_matrix()
            held = held_object(estimate_of(goal.candidate), grasp, reached)
            thickness = min(goal.candidate.size[2], MAX_THICKNESS_M)
            self.scene.attach(replace(held, thickness=thickness))
        motion = self._lift(goal, ctx)
        if not motion.ok and motion.status is not MotionOutcome.NO_PLAN:
            return self._failed(result, motion, ctx)
        if not motion.ok:
            result.reason = f"the lift: {motion.reason}"
        if self.scene.held is not None and robot.suction().sucked:
            result.held_kg = self._weigh(empty)
        result.outcome = PickOutcome.PICKED
        return result

    def _slide(self, goal: BinPickGoal, result: BinPickResult, ctx: GoalContext) -> bool:
        """Slide the sealed object along ``goal.slide`` (the base may move, the cup keeps its
        height and turn; the hand checked against the walls and the rest of the pile, the
        floor under the cup allowed), let it go and raise the cup clear of it: the outcome
        ``slid``. False (nothing done) where no slide of ``MIN_SLIDE_M`` is free."""
        assert goal.slide is not None
        mover = self.mover
        vector = np.array([*goal.slide, 0.0])
        distance = float(np.linalg.norm(vector))
        with self._onto_floor():
            path = move_cup(mover.world, mover.q_now(), vector, distance, speed=SLIDE_SPEED)
        if path.fraction * distance < MIN_SLIDE_M:
            return False
        return self._move_and_let_go(path, goal, result, ctx, path.fraction * distance)

    def _tip(self, goal: BinPickGoal, result: BinPickResult, ctx: GoalContext) -> bool:
        """Tip the standing object over (the first of ``goal.tips`` with room): the sealed top
        turned about its foot's edge, checked as the slide is, let go to fall the rest of the
        way and looked at again (the outcome ``slid``). False (nothing done) where no tip has
        ``MIN_TIP`` of its turn free."""
        mover = self.mover
        for tip in goal.tips:
            with self._onto_floor():
                path = tip_cup(mover.world, mover.q_now(), tip.pivot, tip.axis, tip.angle,
                               speed=SLIDE_SPEED)  # fmt: skip
            ctx.feedback({"phase": "tip", "free": round(path.fraction, 2), "why": path.reason,
                          "touching": list(path.details)})  # fmt: skip
            if path.fraction >= MIN_TIP:
                result.tipped_deg = round(math.degrees(path.fraction * tip.angle), 1)
                return self._move_and_let_go(path, goal, result, ctx, 0.0)
        return False

    def _move_and_let_go(
        self,
        path: CartesianResult,
        goal: BinPickGoal,
        result: BinPickResult,
        ctx: GoalContext,
        slid_m: float,
    ) -> bool:
        mover = self.mover
        motion = mover.straight(path, cancel=ctx.cancel_event)
        if not motion.ok:
            self._failed(result, motion, ctx)
            return True
        let_go(self.robot, goal.candidate.mass_kg or 0.0)
        up = lift(mover.world, mover.q_now(), SLIDE_RISE_M,
                  ignore=(VOXELS, HIDDEN, *self._bin_parts()), move_base=False)  # fmt: skip
        mover.straight(up, cancel=ctx.cancel_event)
        result.outcome, result.slid_m = PickOutcome.SLID, slid_m
        return True

    def _weigh(self, empty: np.ndarray) -> float:
        """The held object's mass from the wrist: its force over the lift, the hand turned as
        at the hover (a straight move keeps the orientation). The fold's transport pose is
        chosen for that weight: a box carried as if weightless, cup up, peeled off in the
        fold (random bin tries)."""
        mass = min(MAX_MASS_KG, max(0.0, weigh(self.robot, empty, WEIGH_S)))
        held = replace(self.scene.held, mass_kg=mass)
        self.scene.detach()
        self.scene.attach(held)
        return mass

    def _lift(self, goal: BinPickGoal, ctx: GoalContext) -> Motion:
        """Straight up until the held object's bottom clears the rim: the way the hand came
        down (checked for the hand), and on above the hover, where only the arm's own
        approach was. The held object is left out of the check against the pile, the bin and
        the tables: modelled as thick as its top's height and as wide as its silhouette
        (both more than it may be), it starts among what it lay on and beside, and rises
        along a wall it leaned on, as a real one slides up it."""
        mover = self.mover
        cup_z = float(self.robot.link_pose(CUP_LINK).position[2])
        thickness = self.scene.held.thickness if self.scene.held is not None else 0.0
        height = max(PEEL_M, goal.rim_z + RIM_CLEAR_M + thickness - cup_z)
        ignore = (VOXELS, HIDDEN, *self.scene.table_parts(), *self._bin_parts())
        # the base stays: the lift ignores the tables, and a base let drift (the straight move
        # may use it) drove into the bench the bin stands on (missions/bin_pick.yaml)
        up = lift(mover.world, mover.q_now(), height, ignore=ignore, speed=0.08, move_base=False)
        motion = mover.straight(up, cancel=ctx.cancel_event)
        if motion.ok and not up.ok:  # the part it could do, done: the rest is the fold's
            motion.status = MotionOutcome.NO_PLAN
            motion.reason = f"{up.reason} at {up.fraction:.0%}"
        return motion
