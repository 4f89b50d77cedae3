"""Planned, timed and watched motion: what every moving worker shares.

:class:`Mover` plans in the worker's :class:`PlanningScene` (OMPL), times the path with ruckig,
and follows it on the robot while :class:`PathWatch` looks for something new in depth on the
path still ahead; the controllers' own safety stop (their contact-force limit) covers contact
anywhere on the robot, and a wrist-force monitor can be switched on. The outcome (a
:class:`~actions.outcomes.MotionOutcome`) is one of the thesis's: ``succeeded``, ``collision``
(the states go to neutral and replan), ``aborted`` (a controller fault), ``canceled``
(preempted), or ``no_plan`` with the planner's reason; or ``stopped`` by the caller's monitor.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from actions.outcomes import MotionOutcome
from actions.path_watch import PathWatch
from actions.thinking import charge_perception, charge_planning
from actions.worker import Worker
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.scene import perceive_scene
from top_app.planning.cartesian import CartesianResult, back_off, lift
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.planner import Keep, PlanFailure, PlanResult, plan, plan_to_cup_pose
from top_app.planning.scene import PlanningScene
from top_app.planning.timing import resumed, time_path
from top_app.robot.description import CONTROLLED, MOVING
from top_app.robot.interface import Monitor, Robot
from top_app.robot.thinking import Thought
from top_app.robot.types import JointTrajectory, MotionResult, Stop, StopCause
from top_app.settings import Settings

N = len(MOVING)
FAULT_RESUMES = 1  # a controller fault's trajectory followed on from where it stopped
LIMIT_SLACK = 3e-3  # rad or m
UNSTICK_M = 0.03  # a plan's start inside the padding: the hand moved out this far first
CARRY_SPEED_SCALE = 0.5
NOISE_K = 5.0  # a touch departs from the rest force by this many times its noise at least
Listener = Callable[[Robot], None]


@dataclass
class Motion:
    """How one planned or straight motion went."""

    status: MotionOutcome
    reason: str = ""
    duration_s: float = 0.0
    planning_wall_s: float = 0.0
    path: list[np.ndarray] = field(default_factory=list)
    contacts: tuple[str, ...] = ()
    stop: Stop | None = None  # the monitor's stop, when one stopped it

    @property
    def ok(self) -> bool:
        return self.status is MotionOutcome.SUCCEEDED

    def stopped_for(self, cause: StopCause) -> bool:
        """Whether a monitor stopped it for ``cause`` (the descent's touch, say)."""
        return self.stop is not None and self.stop.cause is cause


def until_sealed(robot: Robot) -> Stop | None:
    """A monitor that stops as ``SEALED`` once the pressure sensor reads a seal."""
    return Stop(StopCause.SEALED) if robot.suction().sucked else None


def force_monitor(robot: Robot, limit_n: float) -> Monitor:
    """Stop when the wrist force departs from its value at the start by ``limit_n``."""
    baseline = robot.wrist_wrench().force.copy()

    def check(r: Robot) -> Stop | None:
        change = float(np.linalg.norm(r.wrist_wrench().force - baseline))
        if change <= limit_n:
            return None
        return Stop(StopCause.CONTACT, f"wrist force changed by {change:.1f} N")

    return check


def touch_monitor(
    robot: Robot, limit_n: float, settle_s: float = 0.25, axial: bool = False
) -> Monitor:
    """Stop as ``TOUCHED`` once the wrist force departs by ``limit_n`` from its mean over
    ``settle_s`` of rest first (the hand's own swing would otherwise read as a touch);
    ``axial``: only a push back into the cup along its axis (the sensor's +z, against the
    held load's weight), which a held object meeting a surface gives and neither the hand's
    sideways sway after a move nor the jolt as a descent starts does. A sensor noisier than
    that at rest raises the limit to ``NOISE_K`` times its spread, so a real wrist sensor's
    noise is not taken for a touch."""
    pick = (lambda f: f[2:]) if axial else (lambda f: f)
    samples: list[np.ndarray] = []
    robot.wait(settle_s, monitor=lambda r: samples.append(pick(r.wrist_wrench().force)))
    if samples:
        baseline = np.mean(samples, axis=0)
        spread = np.linalg.norm(samples - baseline, axis=1)
        limit_n = max(limit_n, NOISE_K * float(np.sqrt(np.mean(spread**2))))
    else:
        baseline = pick(robot.wrist_wrench().force)

    def check(r: Robot) -> Stop | None:
        change = pick(r.wrist_wrench().force) - baseline
        touching = (change[0] if axial else np.linalg.norm(change)) > limit_n
        return Stop(StopCause.TOUCHED) if touching else None

    return check


def combine(*monitors: Monitor | None) -> Monitor:
    """One monitor from several: the first stop wins."""
    active = [m for m in monitors if m is not None]

    def check(r: Robot) -> Stop | None:
        for m in active:
            stop = m(r)
            if stop is not None:
                return stop
        return None

    return check


class Mover:
    """Plans and executes in one planning scene for one robot."""

    def __init__(self, robot: Robot, scene: PlanningScene, settings: Settings) -> None:
        self.robot, self.scene, self.settings = robot, scene, settings
        self.listeners: list[Listener] = []  # called at every control tick (telemetry)
        self.watch_exclude: list[ExcludeBox] = []
        self.watch_unseen = False  # the path watch stops for what no look had shown, too
        self.watch_known_margin_m = 0.015  # a new point this near a known voxel is not new
        self.last_watch: PathWatch | None = None

    @property
    def world(self):
        return self.scene.world

    def q_now(self) -> np.ndarray:
        """The measured configuration (CONTROLLED order); a joint that tracking left a hair
        beyond its limit (up to ``LIMIT_SLACK``) is read as on it, so plans can start there."""
        js = self.robot.joint_state()
        q = np.array([js[name] for name in CONTROLLED], dtype=float)
        clipped = self.world.limits.clip(q)
        near = np.abs(clipped - q) <= LIMIT_SLACK
        q[near] = clipped[near]
        return q

    # -- planning ----------------------------------------------------------------------------
    def charge_thinking(self) -> float:
        """Charge the planning work done since the last charge to the robot's time."""
        return charge_planning(self.robot, self.world)

    def plan_to(
        self, q_goal: np.ndarray, ignore: Sequence[str] = (), keep: Keep | None = None
    ) -> PlanResult:
        """A plan from where the arm is to ``q_goal``; ``keep``: a test every configuration
        of it must pass besides the collisions (:func:`~top_app.planning.planner.plan`)."""
        q0 = self.q_now()
        kwargs = self.settings.plan_kwargs()
        result = plan(self.world, q0, q_goal, ignore=ignore, keep=keep, **kwargs)
        self.charge_thinking()
        return result

    def plan_to_cup(
        self,
        position: np.ndarray,
        axis: np.ndarray,
        yaw: float,
        ignore: Sequence[str] = (),
        goal_ok: Callable[[np.ndarray], bool] | None = None,
        max_goals: int = 3,
        prefer: Callable[[np.ndarray], float] | None = None,
        max_base_travel: float | None = None,
    ) -> PlanResult:
        """Plan to a cup pose. ``goal_ok`` screens the IK solutions first (the pick keeps only
        those from which the straight descent is free); ``no_ik`` says the IK found none,
        ``goal_rejected`` that ``goal_ok`` refused every one.
        ``prefer``: the solutions are planned to in its ascending order (else the IK's).
        ``max_base_travel``: the IK's base stays this near where it stands (with ``goal_ok``)."""
        if goal_ok is None:
            result = plan_to_cup_pose(
                self.world,
                self.q_now(),
                position,
                axis,
                yaw,
                ignore=ignore,
                **self.settings.plan_kwargs(),
            )
            self.charge_thinking()
            return result
        t0 = time.perf_counter()
        q0 = self.q_now()
        travel = {} if max_base_travel is None else {"max_base_travel": max_base_travel}
        # the IK leaves out what the plan leaves out: a magnet's release over parts whose
        # voxels the head saw on the table had no IK at all (the shipped nut mission)
        solutions = solve_cup_pose(self.world, position, axis, yaw, q0, ignore=ignore, **travel)
        goals = [g for g in solutions if goal_ok(g)]
        if prefer is not None:
            goals.sort(key=prefer)
        why = PlanFailure.GOAL_REJECTED if solutions else PlanFailure.NO_IK
        last = PlanResult(False, reason=why)
        checks = 0
        for goal in goals[:max_goals]:
            last = plan(self.world, q0, goal, ignore=ignore, **self.settings.plan_kwargs())
            checks += last.checks
            if last.ok or last.reason is PlanFailure.WALL_CAP:
                break
        self.charge_thinking()
        return dataclasses.replace(last, planning_wall_s=time.perf_counter() - t0, checks=checks)

    def timed(self, path: Sequence[np.ndarray]) -> JointTrajectory:
        """``path`` timed with ruckig at the joints' limits and :meth:`speed_scale`."""
        return time_path(path, self.world.limits, speed_scale=self.speed_scale())

    def speed_scale(self) -> float:
        """Full speed, or ``CARRY_SPEED_SCALE`` of it with an object on the cup: the suction
        holds 3 N at most, and a fast swing peels a 97 g box off."""
        scale = self.settings.speed_scale
        return min(scale, CARRY_SPEED_SCALE) if self.world.holding else scale

    # -- execution ---------------------------------------------------------------------------
    def _ticking(self, monitor: Monitor | None) -> Monitor:
        listeners = self.listeners

        def check(r: Robot) -> Stop | None:
            for listen in listeners:
                listen(r)
            return monitor(r) if monitor is not None else None

        return check

    def _watch(self, trajectory: JointTrajectory) -> PathWatch | None:
        if not self.settings.watch_path:
            return None
        world = self.world
        tables = list(self.scene.tables)
        watch = PathWatch(
            world,
            trajectory,
            self.q_now()[N:],
            known=self.scene.voxels,
            tables=tables,
            exclude=[*self.watch_exclude, *self.scene.known_regions()],
            reference=self.scene.frame,
            reference_q=self.scene.frame_q,
            period_s=self.settings.watch_period_s,
            unseen_is_new=self.watch_unseen,
            known_margin_m=self.watch_known_margin_m,
        )
        self.last_watch = watch
        return watch.start(self.robot.now())

    def follow(
        self,
        trajectory: JointTrajectory,
        *,
        monitor: Monitor | None = None,
        watch: bool = True,
        contact: bool = True,
        cancel: threading.Event | None = None,
    ) -> Motion:
        """Follow a trajectory with the monitors; the outcome as a :class:`Motion`. A
        controller fault is transient: the rest of the trajectory is followed from where the
        joints stopped (``FAULT_RESUMES`` times), the same checked path at the same speeds."""
        self.charge_thinking()  # the robot stands still for what was thought before it moves
        done = 0.0
        for resumes in range(FAULT_RESUMES + 1):
            monitors: list[Monitor | None] = [monitor]
            if contact and self.settings.contact_force_n > 0:
                monitors.append(force_monitor(self.robot, self.settings.contact_force_n))
            if watch:
                monitors.append(self._watch(trajectory))
            result = self.robot.follow_trajectory(
                trajectory, monitor=self._ticking(combine(*monitors)), cancel=cancel
            )
            motion = motion_from(result, monitor_stops_are_collisions=monitor is None)
            motion.duration_s += done
            if motion.status is not MotionOutcome.ABORTED or resumes == FAULT_RESUMES:
                return motion
            rest = resumed(trajectory, result.duration, self.q_now())
            if rest is None:
                return motion
            done, trajectory = motion.duration_s, rest
        return motion

    def execute(
        self, planned: PlanResult, *, cancel: threading.Event | None = None, watch: bool = True
    ) -> Motion:
        """Time a planned path with ruckig and follow it, watched."""
        if not planned.ok:
            wall_s = planned.planning_wall_s
            return Motion(MotionOutcome.NO_PLAN, planned.reason, planning_wall_s=wall_s)
        trajectory = self.timed(planned.path)
        motion = self.follow(trajectory, watch=watch, cancel=cancel)
        motion.planning_wall_s, motion.path = planned.planning_wall_s, planned.path
        return motion

    def move_to(
        self,
        q_goal: np.ndarray,
        *,
        ignore: Sequence[str] = (),
        cancel: threading.Event | None = None,
    ) -> Motion:
        return self.execute(self.plan_to(q_goal, ignore), cancel=cancel)

    def unstick(self, planned: PlanResult, ctx, up: bool = False) -> Motion:
        """A plan whose start lies inside the padding (a collision stop; the hand left close
        to what it worked at): ``UNSTICK_M`` out, back along the cup's axis or (``up``)
        straight up, unchecked because it starts in contact, but short. The caller plans
        again from where it ends."""
        ctx.feedback({"phase": "unstick", "touching": list(planned.details)})
        q = self.q_now()
        if up:
            move = lift(self.world, q, UNSTICK_M, check_collisions=False, move_base=False)
        else:
            move = back_off(self.world, q, UNSTICK_M, check_collisions=False)
        return self.straight(move, cancel=ctx.cancel_event)

    def straight(
        self,
        result: CartesianResult,
        *,
        monitor: Monitor | None = None,
        contact: bool = False,
        watch: bool = False,
        cancel: threading.Event | None = None,
    ) -> Motion:
        """Follow a Cartesian cup move (descend, lift, drag); a partial one too, if it got
        anywhere (the caller decides whether a fraction is enough)."""
        if result.trajectory is None:
            why = result.reason or "cartesian move impossible"
            if result.details:
                why += ": " + ", ".join(result.details)
            return Motion(MotionOutcome.NO_PLAN, why)
        motion = self.follow(
            result.trajectory, monitor=monitor, watch=watch, contact=contact, cancel=cancel
        )
        motion.path = result.configurations
        return motion


def motion_from(result: MotionResult, monitor_stops_are_collisions: bool = True) -> Motion:
    """A robot motion result as a worker outcome. A stop by the path watch or the force
    monitor is a collision (the thesis's outcome for "the motion was stopped"); a stop the
    caller asked for (a seal during the descent) is ``stopped``."""
    status = MotionOutcome.of(result.status)
    in_the_way = result.stop is not None and result.stop.cause.in_the_way
    if status is MotionOutcome.STOPPED and (monitor_stops_are_collisions or in_the_way):
        status = MotionOutcome.COLLISION
    return Motion(
        status, result.reason, result.duration, contacts=result.contacts, stop=result.stop
    )


class MovingWorker(Worker):
    """A worker that moves the robot: its own :class:`Mover` in the shared planning scene."""

    #: the worker's name (the action's name), set by each subclass
    action = "move"

    def __init__(
        self, robot: Robot, scene: PlanningScene, settings: Settings | None = None
    ) -> None:
        super().__init__(name=self.action, clock=robot.clock)
        self.robot, self.scene = robot, scene
        self.mover = Mover(robot, scene, settings or Settings())

    @property
    def settings(self) -> Settings:
        return self.mover.settings

    def settle(self) -> None:
        self.mover.charge_thinking()

    def look(self, keep_near_robot: bool = False, keep_unseen: bool = False) -> None:
        """Refresh the planning scene's table and voxels from the head camera (see
        :meth:`PlanningScene.update` for ``keep_near_robot`` and ``keep_unseen``)."""
        frame = self.robot.head_rgbd()
        if not frame.dropped:
            q = self.mover.q_now()
            self.scene.update(
                perceive_scene(frame), q, keep_near_robot=keep_near_robot, keep_unseen=keep_unseen
            )
            charge_perception(self.robot, Thought.SCENE)


def ended_by(result, motion: Motion, ctx, collision, aborted):
    """``result`` of a worker whose motion failed: ``collision`` for a collision stop, else
    ``aborted`` (a controller fault), with the motion's reason; a cancel ends the goal as
    preempted instead."""
    ctx.check_cancel()
    result.outcome = collision if motion.status is MotionOutcome.COLLISION else aborted
    result.reason = motion.reason
    return result
