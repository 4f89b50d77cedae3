"""The lay-down worker: find the box's marker, lower the object in, drag it off against a wall.

A card stays stuck to the cup for up to a minute after the pump stops (residual vacuum), so
switching suction off is not enough: as in the thesis, the object is lowered below the box's
rim and the cup is moved sideways until the object catches on the inner wall and peels off.
Success is judged by the robot's own sensor: the pressure switch must read false afterwards.
The box's pose comes from its ArUco marker; its size is the robot's model of its storage box.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from actions.box_search import SEARCH_PAN_RAD, locate_box
from actions.drag_reach import drag_reaches
from actions.motion import Motion, MovingWorker, combine, touch_monitor, until_sealed
from actions.outcomes import LayDownOutcome, MotionOutcome
from actions.thinking import charge_perception
from actions.worker import GoalContext
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.scene import perceive_scene
from top_app.planning.cartesian import back_off, descend, move_cup
from top_app.planning.planner import PlanFailure, PlanResult
from top_app.planning.scene import BOX, HeldObject, StorageBoxModel
from top_app.robot.description import CUP_LINK
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought
from top_app.robot.types import CameraFrame, Pose, Stop, StopCause

DOWN = np.array([0.0, 0.0, -1.0])
CLEARANCE_M = 0.06  # cup above the rim before lowering
BELOW_RIM_M = 0.04  # how deep the cup goes below the rim
#: wrist force that means the held object rests on the wall's top: a coin flat on the cup
#: meets it with a jump past 2.5 N, one the seal lets tilt with 0.3-0.5 N (wild seed 131
#: try 7 slid 2 mm down the wall's edge at 0.46 N); the arm at rest reads within 0.02 N
PRESS_N = 0.25
#: the drag stops once the wrist feels this much more than at rest: a card's residual seal
#: peels off against the wall at 1.5-2.5 N (lay_down experiment); a harder push is the hand,
#: or a seal the wall will not break, pressing into the box, and the scoring's 10 N is a
#: collision
DRAG_LIMIT_N = 5.0
#: how far inside the wall's inner face the held object's centre is when it feels the wall's
#: top: a seal the press breaks leaves it tipping into the box, not lying on the wall
RIM_OVERHANG_M = 0.007
SCRAPE_DEPTHS = (0.6, 0.9)  # a second, lower slide if the first left it on the cup
RIM_CLEARANCE_M = 0.02  # the held object above the rim while it moves over a wall
PEEL_M = 0.03  # a rise from a wall's top clears it (padding included) before it is checked
SLOW_M_S = 0.01  # feeling for the rim
#: the feel stops with the cup's face this far above the modelled rim: a held coin meets the
#: wall's top with the cup 5 mm above it (coin_smooth experiment), the box's modelled rim is
#: within 0.5 mm of the true one
FEEL_FLOOR_M = 0.002
#: the feel heeds the wrist only with the cup this near the modelled rim: starting to move
#: down lightens the hand's weight on the sensor by more than a touch's 0.25 N, and the feel
#: stopped 2 cm above the wall (a variant of wild seed 179 try 18); the object's bottom is
#: still some 6 mm above the rim there, more than the box's located height is off
FEEL_ARMED_M = 0.01
#: the pump on for up to this long tells an open cup from one still carrying
PUMP_CHECK_S = 0.3
#: a failed motion that the lay-down passes on as its own outcome (any other is no_plan)
PASSED_ON = {
    MotionOutcome.COLLISION: LayDownOutcome.COLLISION,
    MotionOutcome.ABORTED: LayDownOutcome.ABORTED,
}


@dataclass(frozen=True)
class LayDownGoal:
    box: StorageBoxModel
    search_pan_rad: tuple[float, ...] = SEARCH_PAN_RAD
    #: where the box is expected (map x, y; the drop point's gaze): the shape search looks
    #: for it within ``SHAPE_WITHIN_M`` of there, and the head first looks there
    expected: tuple[float, float] | None = None


@dataclass
class LayDownResult:
    """``outcome``: placed, nothing_held, box_not_found, no_plan, still_attached, collision,
    aborted."""

    outcome: LayDownOutcome
    reason: str = ""
    box_pose: Pose | None = None
    located_by: str = ""  # marker | shape
    planning_wall_s: float = 0.0
    released_after_m: float | None = None
    #: a controller fault that cut the release short (the mover resumes one fault itself; a
    #: second leaves the object on the cup): the state folds and lays down again
    fault: str = ""
    cup_open: bool = False  # the pump check found nothing on the cup: it stays so
    steps: list[str] = field(default_factory=list)
    path: list[np.ndarray] = field(default_factory=list)  # the planned path to above the box

    def summary(self) -> dict:
        pose = self.box_pose
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "box": None if pose is None else [round(float(v), 4) for v in pose.position],
            "located_by": self.located_by,
            "steps": self.steps,
        }


class LayDownWorker(MovingWorker):
    action = "lay_down"

    def find_box(self, goal: LayDownGoal, ctx: GoalContext) -> tuple[Pose, CameraFrame, str] | None:
        """The box's pose, the frame it was seen in and how (:func:`locate_box`)."""
        look_at = None
        if goal.expected is not None:
            look_at = np.array([*goal.expected, goal.box.size[2]])
        located = locate_box(self.robot, goal.box, look_at, goal.search_pan_rad, ctx.cancel_event)
        ctx.check_cancel()
        return located

    def run(self, goal: LayDownGoal, ctx: GoalContext) -> LayDownResult:
        robot, mover, box = self.robot, self.mover, goal.box
        if not robot.suction().sucked:  # lost on the way: placing nothing is no success
            return LayDownResult(LayDownOutcome.NOTHING_HELD, "the pressure sensor reads false")
        located = self.find_box(goal, ctx)
        if located is None:
            why = f"marker {box.marker_id} not seen, nor the box's shape"
            return LayDownResult(LayDownOutcome.BOX_NOT_FOUND, why)
        pose, frame, how = located
        result = LayDownResult(LayDownOutcome.NO_PLAN, box_pose=pose, located_by=how)
        ctx.feedback({"phase": "box", "at": [float(v) for v in pose.position], "by": how})
        region = ExcludeBox(pose.position, np.array(box.size) / 2, pose.heading, margin=0.03)
        self.scene.update(perceive_scene(frame, exclude=[region], find_table=False), mover.q_now())
        charge_perception(robot, Thought.SCENE)
        self.scene.set_storage_box(box, pose)
        along = np.array([math.cos(pose.heading), math.sin(pose.heading), 0.0])
        rim = box.rim_height(pose)
        above = np.array([pose.position[0], pose.position[1], rim + CLEARANCE_M])
        planned = self._plan_above_box(above, along, box, result)
        if not planned.ok:
            result.reason = planned.reason
            return result
        motion = mover.execute(planned, cancel=ctx.cancel_event)
        result.path = planned.path
        if not motion.ok:
            return self._failed(result, motion, motion.reason, ctx)
        result.steps.append("above_box")
        lower = descend(mover.world, mover.q_now(), CLEARANCE_M + BELOW_RIM_M, speed=0.05)
        motion = mover.straight(lower, cancel=ctx.cancel_event)
        if not motion.ok:
            why = motion.reason or f"{lower.reason}: {', '.join(lower.details)}"
            return self._failed(result, motion, why, ctx)
        result.steps.append("lowered")
        robot.set_suction(False)
        robot.wait(0.2)
        held = self.scene.held
        self.scene.detach()  # from here on the object may touch the walls; the hand may not
        if self._on_cup(result):
            self._drag(goal, along, result, ctx)
        if self._on_cup(result):
            # the front (-x) wall, nearest the robot: the far one is out of reach without
            # driving the base into the box
            self._scrape_on_rim(goal, pose, -along, f"{BOX}#2", held, result, ctx)
        if self._on_cup(result):
            if held is not None:  # still carried: the rise, the fold and a retry plan with it
                self.scene.attach(held)
            result.outcome = (
                LayDownOutcome.ABORTED if result.fault else LayDownOutcome.STILL_ATTACHED
            )
            result.reason = (
                f"the release: {result.fault}"
                if result.fault
                else "the pressure sensor still reads true"
            )
        motion = self._rise(rim + CLEARANCE_M - robot.link_pose(CUP_LINK).position[2], ctx)
        result.steps.append("raised" if motion.ok else f"rise {motion.status}")
        if result.outcome in (LayDownOutcome.STILL_ATTACHED, LayDownOutcome.ABORTED):
            return result
        # the object left the cup below the rim: it is in the box whether or not the rise
        # after it went through (a controller fault there made a retry find nothing held);
        # go-to-neutral plans out from wherever the arm stopped
        ctx.check_cancel()
        result.outcome = LayDownOutcome.PLACED
        result.reason = "" if motion.ok else f"the rise after the release: {motion.reason}"
        return result

    def _drag(
        self, goal: LayDownGoal, along: np.ndarray, result: LayDownResult, ctx: GoalContext
    ) -> None:
        """Sideways along the box until the pressure sensor reads false, the other way if
        need be. The move is checked for the hand and stops short of the wall (padding
        included): by then the held object's edge is well past the wall's inner face. It is
        force-limited: a push on the wall above ``DRAG_LIMIT_N`` ends that way's drag."""
        reach = goal.box.size[0] / 2 - goal.box.wall_m
        for direction, distance in ((along, reach), (-along, 2 * reach)):
            ctx.check_cancel()
            path = move_cup(self.mover.world, self.mover.q_now(), direction, distance, speed=0.05)
            cup0 = self.robot.link_pose(CUP_LINK).position
            travelled: list[float] = []

            def released(r: Robot, cup0=cup0, travelled=travelled) -> Stop | None:
                if r.suction().sucked:
                    return None
                cup = r.link_pose(CUP_LINK).position
                travelled.append(float(np.linalg.norm(cup - cup0)))
                return Stop(StopCause.RELEASED)

            pressing = touch_monitor(self.robot, DRAG_LIMIT_N)
            motion = self.mover.straight(
                path, monitor=combine(released, pressing), cancel=ctx.cancel_event
            )
            result.steps.append("drag_pressed" if motion.stopped_for(StopCause.TOUCHED) else "drag")
            self._note_fault(result, motion)
            if travelled:
                result.released_after_m = travelled[0]
                return

    def _rise(self, height: float, ctx: GoalContext) -> Motion:
        """Straight up by ``height``. Where the cup starts on a wall of the box (a rim feel
        ends with the object on the wall's top, inside the padded cup's reach of it), the
        first ``PEEL_M`` ignore the box: up from a top is away from it, and a rise refused
        there left the fold to sweep the cup across the wall (wild seed 179 try 18, 24 N)."""
        world, q = self.mover.world, self.mover.q_now()
        up = back_off(world, q, height, speed=0.08)
        box = set(self.scene.names(BOX))
        touching = world.contacts(q) if not up.ok and up.fraction == 0 else []
        if touching and all(c.other in box for c in touching) and height > PEEL_M:
            peel = back_off(world, q, PEEL_M, ignore=tuple(box), speed=0.05)
            motion = self.mover.straight(peel, cancel=ctx.cancel_event)
            if not motion.ok:
                return motion
            up = back_off(world, self.mover.q_now(), height - PEEL_M, speed=0.08)
        return self.mover.straight(up, cancel=ctx.cancel_event)

    def _plan_above_box(
        self, above: np.ndarray, along: np.ndarray, box: StorageBoxModel, result: LayDownResult
    ) -> PlanResult:
        """A plan to above the box, the hand's long side (and the object's) along the box's
        length: from a stand where the drag takes the object's edge past a wall, the hand
        turned half round if need be (the palm then trails), else any stand it can lower
        from."""
        heading = math.atan2(along[1], along[0])
        held, mover = self.scene.held, self.mover
        tries: list[tuple[float, Callable[[np.ndarray], bool]]] = []
        if held is not None:
            half_inner = box.size[0] / 2 - box.wall_m
            centre = above.copy()

            def reaches(q: np.ndarray) -> bool:
                if not self._lowering_free(q):
                    return False
                self.scene.detach()  # in the drag the object may touch the walls
                try:
                    lower = CLEARANCE_M + BELOW_RIM_M
                    return drag_reaches(mover.world, q, held, lower, centre, along, half_inner)
                finally:
                    self.scene.attach(held)

            tries += [(heading, reaches), (heading + math.pi, reaches)]
        tries.append((heading, self._lowering_free))
        planned = PlanResult(False, reason=PlanFailure.NO_IK)
        for k, (yaw, goal_ok) in enumerate(tries):
            planned = mover.plan_to_cup(above, DOWN, yaw, goal_ok=goal_ok)
            result.planning_wall_s += planned.planning_wall_s
            if planned.ok:
                if k == 1:
                    result.steps.append("hand_turned")
                break
        return planned

    def _lowering_free(self, q: np.ndarray) -> bool:
        """Whether the cup can go straight down from ``q`` into the box (an arm near its lift
        limit above the box could not)."""
        return descend(self.mover.world, q, CLEARANCE_M + BELOW_RIM_M).ok

    def _scrape_on_rim(
        self,
        goal: LayDownGoal,
        pose: Pose,
        toward: np.ndarray,
        wall: str,
        held: HeldObject | None,
        result: LayDownResult,
        ctx: GoalContext,
    ) -> None:
        """For an object that no wall can catch before the hand does (a coin lies within the
        hand's footprint), and a floor the arm cannot reach: feel the top of ``wall`` (ahead,
        along ``toward``) with the object, then, from just inside, slide it across the wall's
        inner edge so low that only the object hits it (its lower part, the cup face passing
        just above). The edge shears it off the weakened seal and it falls inside. The height
        comes from the touch, not the marker, because a millimetre decides it."""
        robot, mover, box = self.robot, self.mover, goal.box
        centre = np.asarray(pose.position, float)
        half_inner = box.size[0] / 2 - box.wall_m
        thickness = held.thickness if held is not None else 0.002
        radius = held.width / 2 if held is not None else 0.012
        rim = box.rim_height(pose)
        cup = robot.link_pose(CUP_LINK).position
        rise = rim + RIM_CLEARANCE_M - cup[2]
        steps = [
            ("rise", lambda q: back_off(mover.world, q, rise, speed=0.05)),
            (
                "over_wall",
                lambda q: self._cup_to(q, centre + toward * (half_inner - RIM_OVERHANG_M)),
            ),
        ]
        for name, make in steps:
            motion = mover.straight(make(mover.q_now()), cancel=ctx.cancel_event)
            if not motion.ok:
                result.steps.append(f"{name}_failed")
                self._note_fault(result, motion)
                return
        # no lower than just above the rim: an object that slipped in before the touch
        # leaves the cup itself to meet the wall (wild seed 179 try 18: 125 N)
        floor = max(0.0, robot.link_pose(CUP_LINK).position[2] - (rim + FEEL_FLOOR_M))
        down = descend(mover.world, mover.q_now(), floor, speed=SLOW_M_S, ignore=(wall,))
        touching = touch_monitor(robot, PRESS_N, axial=True)
        felt: list[float] = []

        def on_rim(r: Robot) -> Stop | None:
            if r.link_pose(CUP_LINK).position[2] > rim + FEEL_ARMED_M:
                return None  # the descent's start jolts the sensor like a touch
            hit = touching(r)
            if hit is not None:  # the height at the touch, not where the arm came to rest after it
                felt.append(float(r.link_pose(CUP_LINK).position[2]))
            return hit

        motion = mover.straight(down, monitor=on_rim, cancel=ctx.cancel_event)
        if not motion.stopped_for(StopCause.TOUCHED) or not felt:
            result.steps.append("rim_not_felt")
            return
        result.steps.append("rim_felt")
        back = radius - RIM_OVERHANG_M + 0.01  # the object's leading edge 1 cm inside
        # every scrape starts from the same place, ``back`` inside where the rim was felt:
        # measured from where the last slide ended, each began 12 mm further out, and the
        # second slid the coin over the wall's inner edge (wild seed 199 try 3)
        start = float(robot.link_pose(CUP_LINK).position @ toward) - back
        for depth in SCRAPE_DEPTHS:  # of the object's thickness below the felt height
            # the sensor reading false is not enough: the residual vacuum, under its
            # threshold, can still hold a coin (wild seed 131 try 7 stopped scraping so)
            if not self._on_cup(result):
                return
            low = felt[0] - depth * thickness
            for name, move in (
                ("up", lambda q: back_off(mover.world, q, 0.01, speed=0.05, ignore=(wall,))),
                (
                    "back",
                    lambda q: move_cup(
                        mover.world,
                        q,
                        -toward,
                        float(robot.link_pose(CUP_LINK).position @ toward) - start,
                        speed=0.05,
                        ignore=(wall,),
                    ),
                ),
                (
                    "down",
                    lambda q, low=low: descend(
                        mover.world,
                        q,
                        robot.link_pose(CUP_LINK).position[2] - low,
                        speed=SLOW_M_S,
                        ignore=(wall,),
                    ),
                ),
            ):
                motion = mover.straight(move(mover.q_now()), cancel=ctx.cancel_event)
                if not motion.ok:
                    result.steps.append(f"scrape_set_up_failed ({name}: {motion.reason})")
                    self._note_fault(result, motion)
                    return
            slide = move_cup(
                mover.world, mover.q_now(), toward, back + radius, speed=0.03, ignore=(wall,)
            )
            motion = mover.straight(
                slide,
                monitor=lambda r: None if r.suction().sucked else Stop(StopCause.RELEASED),
                cancel=ctx.cancel_event,
            )
            result.steps.append("scrape")
            self._note_fault(result, motion)

    def _on_cup(self, result: LayDownResult) -> bool:
        """Whether the object is still on the cup. A pressure sensor reading true says so; a
        false one may be the residual vacuum sunk below the sensor's threshold while it still
        holds a light object (a coin on a partial seal), so it is checked: the pump on for a
        moment seals a cup that carries something, and draws nothing through an open one; it
        stops as the switch closes, leaving the vacuum just over its threshold.
        Once the cup is found open, it stays open."""
        robot = self.robot
        if robot.suction().sucked:
            return True
        if result.cup_open:
            return False
        robot.set_suction(True)
        # off again as soon as the switch closes: pumped the whole time, the cup was back at
        # full vacuum, and no scrape sheared the coin off it (wild seed 179 try 18)
        robot.wait(PUMP_CHECK_S, monitor=until_sealed)
        still = robot.suction().sucked
        robot.set_suction(False)
        robot.wait(0.2)
        result.cup_open = not still
        result.steps.append("still_on_cup" if still else "cup_open")
        return still

    @staticmethod
    def _note_fault(result: LayDownResult, motion: Motion) -> None:
        if motion.status is MotionOutcome.ABORTED:
            result.fault = motion.reason

    def _cup_to(self, q: np.ndarray, target: np.ndarray):
        """A straight horizontal cup move to above ``target`` (its x and y)."""
        cup = self.robot.link_pose(CUP_LINK).position
        delta = np.array([target[0] - cup[0], target[1] - cup[1], 0.0])
        return move_cup(self.mover.world, q, delta, float(np.linalg.norm(delta)), speed=0.05)

    def _failed(
        self, result: LayDownResult, motion: Motion, reason: str, ctx: GoalContext
    ) -> LayDownResult:
        if motion.status is MotionOutcome.CANCELED:
            ctx.check_cancel()
        result.outcome = PASSED_ON.get(motion.status, LayDownOutcome.NO_PLAN)
        result.reason = reason
        return result
