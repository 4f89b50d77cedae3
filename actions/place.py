"""Putting the held object down on a table: at a grid cell, the hand turned as required.

Seed 001 places each object in a grid on a table, in the orientation the task requires; its
vacuum tool lets go when the valve opens. The HSR's cup keeps a residual vacuum after the pump
stops (a card for up to a minute: the thesis scrapes it off on the box's wall), and on an open
table there is no wall. So the object is lowered until the wrist feels it meet the top, the
pump is switched off, and the robot waits, the object pressed on the table, until the seal
has let go as far as the pressure sensor can tell, up to ``RELEASE_WAIT_S`` of robot time; then
the cup rises slowly along its axis. A load carried face down (the transport pose) goes to
its cell by joint-space lines that keep the cup's face down
(:mod:`top_app.planning.carried_approach`). What still hangs on then (a light card can) is reported
as ``still_attached``: the wrist's force change as the cup leaves tells it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from actions.motion import Motion, MovingWorker, ended_by, touch_monitor
from actions.outcomes import MotionOutcome, PlaceOutcome
from actions.thinking import charge_perception
from actions.worker import GoalContext
from top_app.perception.scene import perceive_scene
from top_app.perception.table_plane import TablePlane, find_tables
from top_app.planning.carried_approach import carried_approach
from top_app.planning.carry import needs_transport
from top_app.planning.cartesian import back_off, descend
from top_app.planning.planner import PlanResult
from top_app.planning.scene import TABLE
from top_app.robot.interface import Robot
from top_app.robot.seal_loads import GRAVITY, residual_hold_s
from top_app.robot.thinking import Thought
from top_app.robot.types import Stop, StopCause

HOVER_M = 0.06  # the held object's bottom this far above the top before it is lowered
OVERSHOOT_M = 0.02  # the lowering may go this far past the expected top
#: the held object may be this thin however thick it is modelled (its top's height above the
#: bin's floor, where it may have lain on others): the lowering goes on until it meets the top
MIN_THICKNESS_M = 0.005
LOWER_SPEED = 0.02
MEET_N = 0.8  # the wrist's change that says the object rests on the top
#: a tool holding less than twice that passes too little of a meeting to the wrist (it gives
#: way first): its lowering ends by position alone, this far short of where the held object
#: should meet the top seen (a pin on the 0.45 N nozzle gave way, and the nozzle met the bench
#: at 147 N; lowered to 2 mm past the top seen, which the head camera puts a few millimetres
#: off, it met the bench at 145 N once in eight tries; let go at a jolt that a threshold under
#: its hold took for the touch, another dropped from 4 cm)
BLIND_SHORT_M = 0.001
RELEASE_WAIT_S = 40.0  # the longest wait for the seal to let go, pressed on the top
RISE_M = 0.05
RISE_SPEED = 0.01
#: after the rise, the wrist reads at least this much less than it did above the cell: the
#: object's weight is off the cup (a gelatin box weighs 0.95 N). A card's 0.05 N is not felt,
#: and a card is still held by the residual vacuum then: it is reported still attached
LET_GO_N = 0.3
#: the longest hold after the sensor reads false, for the residual vacuum to let a light
#: object go (a card needs about 25 s, a packet about 20 s)
MAX_RESIDUAL_HOLD_S = 45.0
CELL_ON_TOP_M = 0.02  # the cell must lie this far inside the top the head camera saw


@dataclass(frozen=True)
class PlaceGoal:
    cell: tuple[float, float]  # map x, y
    yaws: tuple[float, ...]  # the hand's long side, map yaw, in order of preference
    thickness_m: float  # the held object's, as modelled on the cup (at most: it may be thinner)
    look_at_z: float = 0.7  # where the head first looks for the top (the stand's gaze)


@dataclass
class PlaceResult:
    outcome: PlaceOutcome
    reason: str = ""
    yaw: float | None = None  # the hand's yaw it was put down with
    top_z: float | None = None
    waited_s: float = 0.0
    steps: list[str] = field(default_factory=list)

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "yaw_deg": None if self.yaw is None else round(math.degrees(self.yaw), 1),
            "top_z": None if self.top_z is None else round(self.top_z, 4),
            "waited_s": round(self.waited_s, 2),
            "steps": self.steps,
        }


def table_under(tables: list[TablePlane], xy: np.ndarray) -> TablePlane | None:
    """The highest of ``tables`` whose seen outline holds ``xy`` (a tray on a table)."""
    holding = []
    for table in tables:
        point = np.array([xy[0], xy[1], float(table.height_at(np.asarray(xy)))])
        if table.inside(point[None, :], -CELL_ON_TOP_M)[0]:
            holding.append((float(point[2]), table))
    return max(holding, key=lambda item: item[0])[1] if holding else None


def _released(robot: Robot) -> Stop | None:
    return None if robot.suction().sucked else Stop(StopCause.TOUCHED)


def let_go(robot: Robot, mass_kg: float) -> float:
    """Pump off, and wait until the seal has let an object of ``mass_kg`` go: the pressure
    sensor's false, up to ``RELEASE_WAIT_S``, then, the sensor's false not being the seal's,
    until the residual vacuum is below the object's weight (the datasheet's decay). The
    robot time waited."""
    robot.set_suction(False)
    t0 = robot.now()
    robot.wait(RELEASE_WAIT_S, monitor=_released)
    residual = residual_hold_s(mass_kg, hold_n=robot.tool.hold_n)
    hold = min(residual, MAX_RESIDUAL_HOLD_S) if mass_kg > 0 else 0.0
    if not robot.suction().sucked and hold > 0:
        robot.wait(hold)
    return robot.now() - t0


def after_the_rise(mass_kg: float, came_off: bool, sucked: bool) -> str:
    """What the pressure sensor and the wrist say once the cup has risen off the placed object
    of ``mass_kg`` (as weighed): ``placed``; ``unfelt`` (too light for the wrist to weigh
    coming off: the wait is all there is); ``still_attached`` (the sensor still reads true); or
    ``weighed_wrong``: the sensor reads false, yet what the wrist weighed did not come off. At
    the sensor's false the residual vacuum holds a tenth of the cup's rating, less than
    anything the wrist can weigh: the object is lighter than it was weighed (an 11 g packet
    weighed 175 g after a lift and failed its task, seed 61's random bin_a try 2), and the
    residual may still hold it."""
    if sucked:
        return "still_attached"
    if mass_kg * -GRAVITY[2] <= 2 * LET_GO_N:
        return "unfelt"
    return "placed" if came_off else "weighed_wrong"


class PlaceWorker(MovingWorker):
    action = "place"

    def run(self, goal: PlaceGoal, ctx: GoalContext) -> PlaceResult:
        robot, mover = self.robot, self.mover
        if not robot.suction().sucked:
            return PlaceResult(PlaceOutcome.NOTHING_HELD, "the pressure sensor reads false")
        xy = np.asarray(goal.cell, float)
        robot.gaze_at(np.array([xy[0], xy[1], goal.look_at_z]), cancel=ctx.cancel_event)
        frame = robot.head_rgbd()
        tables = [] if frame.dropped else find_tables(frame)
        charge_perception(robot, Thought.TABLE)
        table = table_under(tables, xy)
        if table is None:
            return PlaceResult(PlaceOutcome.NO_TABLE, f"no table top seen under {list(goal.cell)}")
        self.scene.update(perceive_scene(frame, table=table), mover.q_now())
        charge_perception(robot, Thought.SCENE)
        top = np.array([xy[0], xy[1], float(table.height_at(xy))])
        result = PlaceResult(PlaceOutcome.NO_PLAN, top_z=float(top[2]))
        down = -np.asarray(table.normal, float)
        cup_at = top - down * (goal.thickness_m + HOVER_M)
        carried = None
        if self.scene.held is not None and needs_transport(
            mover.world, mover.q_now(), self.scene.held
        ):
            carried = carried_approach(
                mover.world, mover.q_now(), cup_at, goal.yaws, self._lowering_free
            )
            mover.charge_thinking()
        if carried is not None:
            path, yaw = carried
            motion = mover.execute(PlanResult(True, path), cancel=ctx.cancel_event)
            if not motion.ok:
                return self._failed(result, motion, ctx)
        else:
            for yaw in goal.yaws:
                ctx.check_cancel()
                planned = mover.plan_to_cup(cup_at, down, yaw, goal_ok=self._lowering_free)
                if planned.ok:
                    break
                result.reason = planned.reason
            else:
                return result
            motion = mover.execute(planned, cancel=ctx.cancel_event)
            if not motion.ok:
                return self._failed(result, motion, ctx)
        result.yaw, result.reason = yaw, ""
        result.steps.append("above_cell")
        before = robot.wrist_wrench().force.copy()
        # the table is left out: the object meets it, and the lowering stops at the touch
        if self._feels_the_meeting():
            reach = HOVER_M + max(0.0, goal.thickness_m - MIN_THICKNESS_M) + OVERSHOOT_M
        else:
            reach = HOVER_M - BLIND_SHORT_M
        motion = self._lower(reach, ctx)
        if motion.status in (MotionOutcome.COLLISION, MotionOutcome.ABORTED):
            return self._failed(result, motion, ctx)
        result.steps.append("lowered")
        held = self.scene.held
        mass = held.mass_kg if held is not None else 0.0
        # pressed on the top meanwhile: a light object hangs on after the sensor's false
        result.waited_s = let_go(robot, mass)
        ctx.check_cancel()
        self.scene.detach()
        motion = self._rise(ctx)
        result.steps.append("raised" if motion.ok else f"rise {motion.status}")
        # the object's weight came off the wrist as the cup rose: it stayed on the table
        came_off = float(np.linalg.norm(robot.wrist_wrench().force - before)) > LET_GO_N
        verdict = after_the_rise(mass, came_off, robot.suction().sucked)
        if verdict == "weighed_wrong":
            result.steps.append(self._let_go_again(ctx))
            verdict = "still_attached" if robot.suction().sucked else "unfelt"
        if verdict == "unfelt":
            result.steps.append("unfelt")  # too light to weigh: the wait is all there is
        elif verdict == "still_attached":
            if held is not None:
                self.scene.attach(held)
            result.outcome = PlaceOutcome.STILL_ATTACHED
            result.reason = "the pressure sensor still reads true"
            return result
        result.outcome = PlaceOutcome.PLACED
        return result

    def _let_go_again(self, ctx: GoalContext) -> str:
        """Down along the cup's axis until the wrist feels the top (the object on it, or on
        the cup), the residual vacuum's longest hold waited out, and up again: the step."""
        past = OVERSHOOT_M if self._feels_the_meeting() else -BLIND_SHORT_M
        motion = self._lower(RISE_M + past, ctx)
        self.robot.wait(MAX_RESIDUAL_HOLD_S)
        ctx.check_cancel()
        up = self._rise(ctx)
        return f"pressed again ({motion.reason or motion.status}, rise {up.status})"

    def _lower(self, distance: float, ctx: GoalContext) -> Motion:
        """Slowly down along the cup's axis, at most ``distance``, until the wrist feels the
        top (the table is left out of the checks: the object meets it); with a tool too weak
        for the wrist to feel that, the whole ``distance``."""
        mover = self.mover
        path = descend(mover.world, mover.q_now(), distance, speed=LOWER_SPEED, ignore=(TABLE,))
        if not self._feels_the_meeting():
            return mover.straight(path, cancel=ctx.cancel_event)
        meets = touch_monitor(self.robot, MEET_N, 0.2, axial=True)
        return mover.straight(path, monitor=meets, cancel=ctx.cancel_event)

    def _feels_the_meeting(self) -> bool:
        """Whether the tool's seal passes a meeting's ``MEET_N`` to the wrist before it gives."""
        return self.robot.tool.hold_n >= 2 * MEET_N

    def _rise(self, ctx: GoalContext) -> Motion:
        mover = self.mover
        rise = back_off(mover.world, mover.q_now(), RISE_M, speed=RISE_SPEED, ignore=(TABLE,))
        return mover.straight(rise, cancel=ctx.cancel_event)

    def _lowering_free(self, q: np.ndarray) -> bool:
        return descend(self.mover.world, q, HOVER_M, ignore=(TABLE,)).ok

    def _failed(self, result: PlaceResult, motion: Motion, ctx: GoalContext) -> PlaceResult:
        return ended_by(result, motion, ctx, PlaceOutcome.COLLISION, PlaceOutcome.ABORTED)
