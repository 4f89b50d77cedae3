"""Driving the base to a waypoint: look along the way, plan round what was seen, watch, replan.

The robot is given its map's waypoints, not the furniture between them, and it knows only what
its head camera has shown it. So before a drive it looks along the way: the head turns to points
on the straight line to the goal and to the goal itself (the base turns on the spot first where
the head cannot turn far enough), and what each look shows joins the planning scene (tables are
remembered for the whole run, see :class:`PlanningScene`). A goal pose that is occupied is the
thesis's "viewpoint blocked". The straight drive is taken when it is free, or backing away first
and then straight (the base left beside a table after a reach); else the planner plans the base
round, the arm held folded, and the robot looks along that way too before it goes (what the
looks show may change the plan). The head keeps looking the way the base goes, so the path watch
sees what comes into the way; a drive stopped by it (a person walking in, a part of a table no
look had shown) looks from where it stopped, so that what stopped it joins the scene, and
replans, ``REPLANS`` times at most. A drive goes ``LEG_M`` at most before it looks along the way
again: depth reaches 3 m, and what stands further along is unknown when it is planned. A drive
to meet a person (the handover point) does not stop for what is ahead of its goal, where they
stand. What a look shows is taken to reach ``DRIVE_SHADOW_M`` behind its seen face: a person or
a box is that deep, and a base driving round its front must not cut its back.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from actions.motion import MovingWorker
from actions.neutral import BACK_AWAY_M, MoveResult, backed, move_ended
from actions.outcomes import MoveOutcome
from actions.thinking import charge_perception
from actions.worker import GoalContext
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.scene import perceive_scene
from top_app.planning.planner import motion_free, plan
from top_app.planning.robot_model import wrap_near
from top_app.planning.scene import HIDDEN
from top_app.robot.description import BASE_LINKS, MOVING
from top_app.robot.thinking import Thought
from top_app.robot.types import Pose2D

DRIVE_PLAN_S = 3.0  # planning budget of a drive around a table (a long way, a big space)
#: a drive round a table is planned with RRT-Connect, its path simplified: the way round is
#: far longer than the straight line, so an optimising planner's stop at a cost near it
#: never comes and it would spend its whole budget (seconds of it, every drive)
DRIVE_PLANNER, DRIVE_ATTEMPTS = "RRTConnect", 1
SURVEY_STEP_M = 0.8  # looks along the way this far apart
SURVEY_NEAR_M = 0.6  # the first look this far ahead
SURVEY_LOOKS = 4  # at most, the goal's own look included
LOOK_Z_M = 0.4  # the height looked at: table tops and what stands on the floor are in view
HEAD_PAN_REACH_RAD = math.radians(95.0)  # the base turns first for a look farther round
REPLANS = 2
#: the drive's path watch takes a point this near a known voxel for that obstacle seen again
KNOWN_MARGIN_M = 0.045
#: a drive goes this far at most before it looks along the way again (depth reaches 3 m)
LEG_M, MAX_LEGS = 2.0, 6
#: where a person met at the goal may be: ahead of the base's front (0.23 m) and a margin
PERSON_FROM_M, PERSON_TO_M, PERSON_HALF_M = 0.32, 1.5, 0.45
#: a person waiting for a handover stands within arm's reach of the held object: at least
#: this far ahead of the goal is theirs (a body of 0.18 m radius 0.6 m ahead, and a margin)
PERSON_KEEP_MIN_M = 0.9
PATH_LOOKS = 3  # rounds of looking along a planned path and planning again
PERSON_SPACE = "person_space"  # the obstacle a drive to meet a person keeps its base out of
PERSON_SPACE_TOP_M = 0.4  # up to the base's top (0.35 m): what the base would sweep
LOOKED_M = 0.6  # a point of the path this near an earlier look counts as seen
DRIVE_SHADOW_M = 0.3  # the depth taken behind what a drive's look shows
BACK_OFF_M = 0.06  # after a stop, this far back the way the base came
DRIVE_PADDING_M = 0.05  # round the robot for a drive, where the start and the goal allow it
FACE_BEYOND_M = 0.5  # a drive longer than this starts with the base turned towards its goal
RESOLUTION_M = 0.02
#: a start or goal in the hidden space clears it this far round (the base's radius, 0.21 m,
#: the wide padding and a margin) before the drive leaves all of it out
OPEN_ENDS_M = 0.35
N = len(MOVING)


@dataclass(frozen=True)
class BaseGoal:
    pose: Pose2D
    name: str = ""
    check: bool = True  # look along the way and check the drive first
    #: a person waits ahead of the goal (the handover point): the path watch leaves out the
    #: space ahead of the goal pose, where they stand and reach; contact still stops the drive
    meets_person: bool = False


def first_leg(path: list[np.ndarray], length: float) -> tuple[list[np.ndarray], bool]:
    """``path`` up to ``length`` metres of base travel (the rest is driven after another
    survey), and whether that is all of it."""
    out = [path[0]]
    left = length
    for a, b in itertools.pairwise(path):
        step = float(np.linalg.norm(b[:2] - a[:2]))
        if step <= left:
            out.append(b)
            left -= step
            continue
        out.append(a + (b - a) * (left / step))
        return out, False
    return out, True


def space_ahead(pose: Pose2D) -> ExcludeBox:
    """The space ahead of ``pose`` from ``PERSON_FROM_M`` to ``PERSON_TO_M``, ``PERSON_HALF_M``
    to each side, floor to above a person's head."""
    middle = (PERSON_FROM_M + PERSON_TO_M) / 2
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    centre = np.array([pose.x + c * middle, pose.y + s * middle, 1.0])
    half = np.array([(PERSON_TO_M - PERSON_FROM_M) / 2, PERSON_HALF_M, 1.0])
    return ExcludeBox(centre, half, pose.yaw, 0.0)


class BaseMoveWorker(MovingWorker):
    action = "base"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.mover.watch_unseen = True  # a drive goes where no look may have been
        self.mover.watch_known_margin_m = KNOWN_MARGIN_M
        self._ignored: tuple[str, ...] = ()  # what the last path was planned without
        self._opened: tuple[np.ndarray, ...] = ()  # the ends it cleared the hidden space round
        self._looked: list[np.ndarray] = []  # where this drive's looks went

    def run(self, goal: BaseGoal, ctx: GoalContext) -> MoveResult:
        if not goal.check:
            return self._straight(goal, ctx, watch=False)
        self.mover.watch_exclude = [space_ahead(goal.pose)] if goal.meets_person else []
        kept_out = goal.meets_person and self._keep_out(space_ahead(goal.pose))
        try:
            return self._replanning(goal, ctx)
        finally:
            self.mover.watch_exclude = []
            if kept_out:
                self.mover.world.remove(PERSON_SPACE)

    def _keep_out(self, space: ExcludeBox) -> bool:
        """The space where the person met at the goal stands, as an obstacle to the base for
        the drive's planning: the path watch does not stop for what is there, so the way in
        must not pass through it (wild seed 131 try 1: planned round a table, the way came
        through the person and the base met them at 57 N). Only up to the base's height: the
        arm may carry a load over it. Where the base stands in its far part already (a pick
        beside the handover point), it ends ``PERSON_KEEP_MIN_M`` ahead of the goal, the
        nearest a person waits to be handed something; where the base is in that, there is
        none (wild seed 149 try 4: the start in the space, the drive had no plan)."""
        here = self.mover.q_now()
        world = self.mover.world
        c, s = math.cos(space.yaw / 2), math.sin(space.yaw / 2)
        heading = np.array([math.cos(space.yaw), math.sin(space.yaw)])
        for far in (PERSON_TO_M, PERSON_KEEP_MIN_M):
            # the space from PERSON_FROM_M to ``far`` ahead of the goal: its centre moves back
            # from the whole space's by half the part cut off
            centre_xy = np.asarray(space.centre[:2], float) + (far - PERSON_TO_M) / 2 * heading
            up = PERSON_SPACE_TOP_M / 2
            centre = np.array([*centre_xy, up])
            half = np.array([(far - PERSON_FROM_M) / 2, space.half_extents[1], up])
            world.add_box(PERSON_SPACE, centre, half, (0.0, 0.0, s, c))
            if not any(hit.other == PERSON_SPACE for hit in world.contacts(here)):
                return True
            world.remove(PERSON_SPACE)
        return False

    def _replanning(self, goal: BaseGoal, ctx: GoalContext) -> MoveResult:
        """Survey, plan and drive, a leg of at most ``LEG_M`` at a time (depth reaches 3 m:
        what stands further along the way is unknown when the drive is planned); after a
        stop, look, back off and do it again."""
        last = MoveResult(MoveOutcome.BLOCKED, "not tried")
        attempt, legs = 0, 0
        while True:
            self._survey(goal, ctx, fresh=attempt == 0 and legs == 0)  # later: keep the looks
            target, bad = self._free_target(goal)
            if bad:
                where = goal.name or goal.pose
                return MoveResult(MoveOutcome.BLOCKED, f"waypoint {where} occupied: {bad[0]}")
            before = self.mover.q_now()
            last, arrived = self._drive(goal, target, ctx, legs < MAX_LEGS)
            if last.outcome is MoveOutcome.SUCCEEDED and not arrived:
                legs += 1
                ctx.feedback({"phase": "leg", "done": legs})
                continue
            if last.outcome is not MoveOutcome.COLLISION or attempt == REPLANS:
                break
            attempt += 1
            ctx.feedback({"phase": "replan", "after": last.reason, "try": attempt})
            self._look(accumulate=True)  # what stopped it, from where it stopped: known now
            self._back_off(before, ctx)
        return last

    def _back_off(self, towards: np.ndarray, ctx: GoalContext) -> None:
        """After a stop, a few centimetres back the way the base came (unchecked: it came
        from there), so the next plan does not start against what stopped it."""
        q = self.mover.q_now()
        d = towards[:2] - q[:2]
        if np.linalg.norm(d) < 1e-3:
            return
        back = q.copy()
        back[:2] += d / np.linalg.norm(d) * min(BACK_OFF_M, float(np.linalg.norm(d)))
        trajectory = self.mover.timed([q, back])
        self.mover.follow(trajectory, watch=False, contact=False, cancel=ctx.cancel_event)

    # -- looking along the way ---------------------------------------------------------------
    def _free_target(self, goal: BaseGoal) -> tuple[np.ndarray, list[str]]:
        """The goal pose, checked against what was seen; where only the arm or what it
        carries would touch (the transport pose's hand under a table's edge beside the
        waypoint), or the base only a table's top or legs (a tilted top seen from afar, its
        near edge modelled 0.26 m too near: wild seed 167 try 7), the base stands back along
        its heading ``BACK_AWAY_M`` at most instead: a viewpoint or a handover point a step
        further back serves the same. The target and the collisions that still block it."""
        world = self.mover.world
        target = self._target(goal)
        bad = world.contacts(target, ignore=(HIDDEN,))  # only what was seen
        tables = self.scene.table_parts()
        if not bad or any(c.part in BASE_LINKS and c.other not in tables for c in bad):
            return target, [str(c) for c in bad]
        for back in BACK_AWAY_M:
            behind = backed(target, back)
            if not world.contacts(behind, ignore=(HIDDEN,)):
                return behind, []
        return target, [str(c) for c in bad]

    def _target(self, goal: BaseGoal) -> np.ndarray:
        start = self.mover.q_now()
        target = start.copy()
        target[0], target[1] = goal.pose.x, goal.pose.y
        target[2] = wrap_near(goal.pose.yaw, float(start[2]))
        limits = self.mover.world.limits
        target[3:] = limits.clip(target)[3:]  # sensor noise on the arm
        target[N:] = 0.0  # the head looking ahead (the drive sets where it really looks)
        return target

    def _survey(self, goal: BaseGoal, ctx: GoalContext, fresh: bool = True) -> None:
        """Look at points along the straight way to the goal, and at the goal, gathering what
        each look shows into the planning scene (after the voxels of earlier looks, unless
        ``fresh``)."""
        here = self.robot.base_pose()
        start, end = np.array([here.x, here.y]), np.array([goal.pose.x, goal.pose.y])
        length = float(np.linalg.norm(end - start))
        points = []
        if length > 1e-3:
            along = np.arange(SURVEY_NEAR_M, length, SURVEY_STEP_M)[: SURVEY_LOOKS - 1]
            points = [start + (end - start) * (d / length) for d in along]
        points.append(end + 0.5 * np.array([math.cos(goal.pose.yaw), math.sin(goal.pose.yaw)]))
        first = fresh
        self._looked = []
        for point in points:
            ctx.check_cancel()
            if np.linalg.norm(point - start) < 0.3:
                continue
            self._face(point, ctx)
            self.robot.gaze_at(np.array([point[0], point[1], LOOK_Z_M]), cancel=ctx.cancel_event)
            self._look(accumulate=not first)
            self._looked.append(point)
            first = False
        if not self._looked:  # nothing far enough to look at: what the head sees now
            self._look(accumulate=not fresh)

    def _look(self, accumulate: bool) -> None:
        frame = self.robot.head_rgbd()
        if not frame.dropped:
            perceived = perceive_scene(frame, shadow_m=DRIVE_SHADOW_M)
            charge_perception(self.robot, Thought.SCENE)
            self.scene.update(perceived, self.mover.q_now(), accumulate=accumulate)

    def _face(self, point: np.ndarray, ctx: GoalContext) -> None:
        """Turn the base on the spot until ``point`` is within the head's comfortable pan (a
        turn on the spot sweeps nothing new: the folded robot is about round)."""
        q = self.mover.q_now()
        bearing = math.atan2(point[1] - q[1], point[0] - q[0])
        off = math.remainder(bearing - q[2], 2 * math.pi)
        if abs(off) <= HEAD_PAN_REACH_RAD:
            return
        turn = q.copy()
        turn[2] = q[2] + off - math.copysign(HEAD_PAN_REACH_RAD * 0.5, off)
        if not motion_free(self.mover.world, q, turn, resolution=RESOLUTION_M):
            return  # the turn would touch something: look as far as the head turns
        trajectory = self.mover.timed([q, turn])
        self.mover.follow(trajectory, watch=False, cancel=ctx.cancel_event)

    # -- driving -----------------------------------------------------------------------------
    def _drive(
        self, goal: BaseGoal, target: np.ndarray, ctx: GoalContext, in_legs: bool = True
    ) -> tuple[MoveResult, bool]:
        """The drive's path (straight, backing away first, or planned round), checked again
        after the head has turned to where it leads first; then followed, watched, its first
        ``LEG_M`` only if ``in_legs``. The outcome, and whether the goal was reached."""
        path: list[np.ndarray] | None = None
        here = self.mover.q_now()
        if np.linalg.norm(target[:2] - here[:2]) > FACE_BEYOND_M:
            self._face(target[:2], ctx)  # face the way: the head then looks along it
        self._look_ahead(target)
        for _ in range(PATH_LOOKS):
            path, why = self._path(target)
            if path is None:
                why = f"the drive to {goal.name} is obstructed ({why})"
                return MoveResult(MoveOutcome.BLOCKED, why), False
            if self._look_along(path, ctx):
                continue  # new looks: check the path again in what they showed
            self._look_ahead(path[1])
            head = self.mover.q_now()[N:]  # where the look left the head: it stays there
            path = [np.concatenate([q[:N], head]) for q in path]
            if self._free(path):
                break
        assert path is not None
        mover = self.mover
        path[0] = mover.q_now()
        whole = True
        if in_legs:
            path, whole = first_leg(path, LEG_M)
        trajectory = mover.timed(path)
        ctx.feedback({"phase": "drive", "to": goal.name, "waypoints": len(path),
                      "duration_s": trajectory.duration, "whole": whole})  # fmt: skip
        return move_ended(ctx, mover.follow(trajectory, watch=True, cancel=ctx.cancel_event)), whole

    def _look_along(self, path: list[np.ndarray], ctx: GoalContext) -> bool:
        """Look at the points of a planned path the survey did not look at (a way round a
        table leaves the straight line); whether any look was taken."""
        points = []
        for a, b in itertools.pairwise(path):
            length = float(np.linalg.norm(b[:2] - a[:2]))
            for d in np.arange(0.0, length, SURVEY_STEP_M):
                points.append(a[:2] + (b[:2] - a[:2]) * (d / max(length, 1e-9)))
        points.append(path[-1][:2])
        here = self.mover.q_now()[:2]
        new = [
            p for p in points
            if np.linalg.norm(p - here) > 0.5
            and all(np.linalg.norm(p - seen) > LOOKED_M for seen in self._looked)
        ][:SURVEY_LOOKS]  # fmt: skip
        for point in new:
            ctx.check_cancel()
            self._face(point, ctx)
            self.robot.gaze_at(np.array([point[0], point[1], LOOK_Z_M]), cancel=ctx.cancel_event)
            self._look(accumulate=True)
            self._looked.append(point)
        return bool(new)

    def _path(self, target: np.ndarray) -> tuple[list[np.ndarray] | None, str]:
        """With ``DRIVE_PADDING_M`` round the robot where start and goal allow it (a base
        tracks its path to a few centimetres), else with the usual padding."""
        mover = self.mover
        start = mover.q_now()
        start[3:] = mover.world.limits.clip(start)[3:]
        target = np.concatenate([target[:N], start[N:]])
        world = mover.world
        why = ""
        # the hidden space behind what was seen counts; where start or goal stand in it, all
        # but its part round them, and only then none of it
        wide = max(DRIVE_PADDING_M, world.padding)
        ends = (start, target)
        tries = [
            (wide, (), ()),
            (world.padding, (), ()),
            (world.padding, (), ends),
            (world.padding, (HIDDEN,), ()),
        ]
        if world.collisions(start, (HIDDEN,)):
            # a base left inside a table's padding by a reach (a standpoint at its edge): the
            # way out is planned in the robot's exact model, no padding
            tries.append((0.0, (HIDDEN,), ()))
        for padding, ignore, opened in tries:
            with world.padding_as(padding), self.scene.hidden_cleared(opened, OPEN_ENDS_M):
                if world.collisions(start, ignore) or world.collisions(target, ignore):
                    continue
                path = self._free_drive(start, target, ignore)
                if path is None:
                    kwargs = mover.settings.plan_kwargs()  # round the table: the base only
                    kwargs["time_s"] = max(kwargs["time_s"], DRIVE_PLAN_S)  # long ways round
                    kwargs |= {"planner": DRIVE_PLANNER, "attempts": DRIVE_ATTEMPTS}
                    planned = plan(world, start, target, base_only=True, ignore=ignore, **kwargs)
                    path, why = (planned.path, "") if planned.ok else (None, planned.reason)
                if path is not None:
                    self._ignored, self._opened = ignore, opened
                    return path, ""
        if not why:
            bad = world.collisions(start) or world.collisions(target)
            why = f"start or goal in collision: {bad[0]}" if bad else "no way"
        return None, why

    def _free(self, path: list[np.ndarray]) -> bool:
        """The path checked again as it was planned (hidden space left out, all or round its
        ends, if it was)."""
        world, ignore = self.mover.world, self._ignored
        with self.scene.hidden_cleared([path[0], path[-1]] if self._opened else (), OPEN_ENDS_M):
            return all(
                motion_free(world, a, b, RESOLUTION_M, ignore) for a, b in itertools.pairwise(path)
            )

    def _look_ahead(self, towards: np.ndarray) -> None:
        """The head towards where the base goes first (straight ahead for a short move or
        one behind), so the path watch sees it coming (the last look is the watch's
        reference for what was free)."""
        q = self.mover.q_now()
        d = np.asarray(towards[:2], float) - q[:2]
        heading = np.array([math.cos(q[2]), math.sin(q[2])])
        bearing = math.atan2(d[1], d[0])
        if np.linalg.norm(d) < 0.2 or abs(math.remainder(bearing - q[2], 2 * math.pi)) > (
            HEAD_PAN_REACH_RAD
        ):
            d = heading
        point = q[:2] + d / np.linalg.norm(d) * 1.2
        self.robot.gaze_at(np.array([point[0], point[1], LOOK_Z_M]))
        self._look(accumulate=True)

    def _straight(self, goal: BaseGoal, ctx: GoalContext, watch: bool) -> MoveResult:
        mover = self.mover
        start, target = mover.q_now(), self._target(goal)
        trajectory = mover.timed([start, target])
        ctx.feedback({"phase": "drive", "to": goal.name, "duration_s": trajectory.duration})
        return move_ended(ctx, mover.follow(trajectory, watch=watch, cancel=ctx.cancel_event))

    def _free_drive(
        self, start: np.ndarray, target: np.ndarray, ignore: tuple[str, ...] = ()
    ) -> list[np.ndarray] | None:
        """The straight drive, or, when a table is in the way (the base left beside it after
        a reach), backing away first and then straight: checked in the planning scene."""
        world = self.mover.world
        if motion_free(world, start, target, RESOLUTION_M, ignore):
            return [start, target]
        for back in BACK_AWAY_M:
            via = backed(start, back)
            if motion_free(world, start, via, RESOLUTION_M, ignore) and motion_free(
                world, via, target, RESOLUTION_M, ignore
            ):
                return [start, via, target]
        return None
