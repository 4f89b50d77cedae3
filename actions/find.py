"""The find worker: detect the requested object in the head camera and localise it.

As in the thesis's Find_Object_Action_Server: a missing object is a known outcome, not an
error, so the goal succeeds with ``found=False`` and says what was seen instead; before giving
up, the robot lowers its head for a second, slightly different look, then aims the head where
the table top has not been seen closely enough to find a coin (``TopCoverage``), until all of
it has been or no turn of the head shows more; what is left (too far, hidden behind
something) comes back as a suggested base pose. Over a high table top (a kitchen counter) it
first raises its torso, so that the top is not seen edge on. Among several objects of
the requested class it takes the one nearest the lower image edge (the thesis's rule), or the
best-scored or nearest one if the goal says so. An object the image's border cuts is looked at
again with the head turned to it: its mask was part of it, and so was its estimate (a box at
the desk's front corner came out 29 mm and 30 degrees off).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np

from actions.thinking import charge_perception
from actions.worker import GoalContext, Worker
from top_app.perception.coverage import TopCoverage
from top_app.perception.detector.infer import Detection
from top_app.perception.lies_on import carrier
from top_app.perception.localize import ObjectEstimate, localize
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.seen_well import cut_by_border, partly_hidden, partly_seen, smeared
from top_app.perception.table_plane import TablePlane, find_table
from top_app.robot.description import ARM_LIFT, HEAD_PAN, HEAD_TILT
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought
from top_app.robot.types import CameraFrame, Pose2D

Choice = Literal["lowest", "best", "nearest"]
Faint = tuple[float, Detection, ObjectEstimate, CameraFrame]  # score, detection, estimate, frame


class DetectorLike(Protocol):
    def detect(self, rgb: np.ndarray, threshold: float = ...) -> list[Detection]: ...


@dataclass(frozen=True)
class FindGoal:
    label: str  # detector class: card, box or coin
    threshold: float = 0.5
    #: detections under this (but over ``threshold``) are taken only when no look shows one
    #: at or over it, the best-scored of them then (off by default: with the shipped
    #: detector's look-alike coins at 0.6 it lost more than it won in the coin experiment)
    sure: float | None = None
    choose: Choice = "lowest"
    looks: int = 2  # the second look is with the head lowered
    look_down_rad: float = 0.2
    #: then the head is aimed at the parts of the table top not yet seen closely enough
    cover: bool = True
    max_looks: int = 8
    #: where no table top is in view, the head turns by these instead (rad, from the first)
    sweep_rad: tuple[float, ...] = (0.5, -0.5, 1.0, -1.0)
    #: places (map frame) a closer look found empty: detections located there are passed over
    ruled_out: tuple[tuple[float, float, float], ...] = ()
    ruled_out_m: float = 0.03
    #: regions whose objects are not for the taking: the storage box (what is in it is done)
    avoid: tuple[ExcludeBox, ...] = ()
    recentre: bool = True  # look again, the head turned to it, at an object the border cuts
    #: take an object something hides in part (its top seen less than ``PARTLY_SEEN``) or
    #: seen so obliquely that its estimate smeared (``SMEARED``): either is off by
    #: centimetres; the machine asks for them only at the last viewpoint
    partial: bool = True
    #: the object as a pick last saw it (it had no plan from there and suggested this
    #: standpoint): if no look shows it, the head turns to it and the find gives it back, with
    #: that frame for the planning scene (wild seed 137 try 10: a coin on a tilted top that
    #: no look from its standpoint detected)
    known: ObjectEstimate | None = None


@dataclass
class FindResult:
    found: bool
    label: str
    estimate: ObjectEstimate | None = None
    detection: Detection | None = None
    instead: list[str] = field(default_factory=list)  # what else was seen (thesis: "coin")
    looks: int = 0
    detection_wall_s: float = 0.0
    frame: CameraFrame | None = None
    recentred: bool = False  # the estimate is from a second look, the head turned to it
    remembered: bool = False  # the estimate is the goal's ``known`` one: no look showed it
    seen_fraction: float | None = None  # of the table top in view (None: no top in view)
    unseen_m2: float = 0.0
    standpoint: Pose2D | None = None  # where to stand to see the rest of the top
    unseen_at: np.ndarray | None = None  # the middle of that rest, to look at from there
    #: the table top as all the looks together showed it (the last frame may show a part)
    table: TablePlane | None = None

    def summary(self) -> dict[str, Any]:
        return {
            "found": self.found,
            "label": self.label,
            "looks": self.looks,
            "recentred": self.recentred,
            "remembered": self.remembered,
            "seen_fraction": None if self.seen_fraction is None else round(self.seen_fraction, 3),
            "unseen_m2": round(self.unseen_m2, 4),
            "standpoint": None
            if self.standpoint is None
            else [round(v, 3) for v in (self.standpoint.x, self.standpoint.y, self.standpoint.yaw)],
            "instead": self.instead,
            "detection_wall_s": round(self.detection_wall_s, 4),
            "estimate": None if self.estimate is None else self.estimate.to_dict(),
        }


#: the camera at least this high above the top (the thesis desk: 0.19; the head is 0.91 m up)
MIN_VIEW_HEIGHT_M = 0.12
MIN_TABLE_M = 0.25  # a plane smaller than this either way is an object's top, not a table
#: of the arm lift: the torso rises half as much (higher, the folded arm meets the head as it
#: tilts down)
LIFT_MAX_M = 0.2
RECENTRE_MATCH_M = 0.1  # the object seen again is the detection this near the first estimate


def table_from_frame(frame: CameraFrame) -> tuple[np.ndarray, np.ndarray] | None:
    """(point, normal) of the table under the objects, from the same frame's depth."""
    table = find_table(frame)
    return None if table is None else (table.centre, table.normal)


def _level_with_the_eye(frame: CameraFrame, share: float = 0.1) -> np.ndarray | None:
    """Where a surface level with the camera stands in front of it: at least ``share`` of the
    depth points within 1.5 m (across the floor) lie higher than ``MIN_VIEW_HEIGHT_M`` below
    the eye (a lectern's edge or apron). Their median point, or None."""
    from top_app.perception.pointcloud import depth_to_points

    if frame.depth is None:
        return None
    points = depth_to_points(frame, stride=4)
    eye = np.asarray(frame.pose.position, float)
    near = points[np.linalg.norm(points[:, :2] - eye[:2], axis=1) < 1.5]
    if len(near) < 50:
        return None
    high = near[(near[:, 2] > eye[2] - MIN_VIEW_HEIGHT_M) & (near[:, 2] < eye[2] + 0.3)]
    return np.median(high, axis=0) if len(high) >= share * len(near) else None


class FindWorker(Worker[FindGoal, FindResult]):
    def __init__(self, robot: Robot, detector: DetectorLike, table_finder=None) -> None:
        super().__init__(name="find", clock=robot.clock)
        self.robot = robot
        self.detector = detector
        self.table_finder = table_finder  # frame -> (point, normal) | None, for shiny objects

    def _remembered(self, known: ObjectEstimate, result: FindResult, ctx: GoalContext) -> None:
        """``known`` as the find's answer, with a frame of it (the head turned to it)."""
        ctx.check_cancel()
        self.robot.gaze_at(np.asarray(known.position, float), cancel=ctx.cancel_event)
        frame = self.robot.head_rgbd()
        if frame.dropped:
            return
        result.found, result.estimate, result.frame, result.remembered = True, known, frame, True
        ctx.feedback({"remembered": [round(float(v), 3) for v in known.position]})

    def _ranked(
        self, goal: FindGoal, matches: list[Detection], frame: CameraFrame
    ) -> list[Detection]:
        """The matches, the one ``goal.choose`` prefers first."""
        if goal.choose == "best":
            return sorted(matches, key=lambda d: -d.score)
        if goal.choose == "nearest":
            depth = frame.depth
            return sorted(
                matches,
                key=lambda d: (
                    float(np.nanmedian(depth[d.mask]))
                    if depth is not None and np.isfinite(depth[d.mask]).any()
                    else np.inf
                ),
            )
        return sorted(matches, key=lambda d: -d.box[3])  # lowest in the image: nearest the robot

    def _first_usable(
        self,
        goal: FindGoal,
        matches: list[Detection],
        frame: CameraFrame,
        table: tuple[np.ndarray, np.ndarray] | None,
        ctx: GoalContext,
        look: int,
    ) -> tuple[Detection, ObjectEstimate] | None:
        """The preferred match that localises and is not at a ruled-out place, with its
        estimate; None if there is none (each is localised only when its turn comes)."""
        passed = hidden = oblique = 0
        for detection in self._ranked(goal, matches, frame):
            estimate = localize(detection, frame, table)
            charge_perception(self.robot, Thought.LOCALISATION)
            if estimate is None:
                continue
            if not goal.partial and partly_hidden(estimate, detection.mask):
                hidden += 1
            elif not goal.partial and smeared(estimate):
                oblique += 1
            elif not self._ruled_out(goal, estimate):
                return detection, estimate
            else:
                passed += 1
        if passed or hidden or oblique:
            counts = {"passed_over": passed, "partly_hidden": hidden, "smeared": oblique}
            ctx.feedback({"look": look + 1, **counts})
        return None

    def _ruled_out(self, goal: FindGoal, estimate: ObjectEstimate) -> bool:
        at = np.asarray(estimate.position, float)
        if any(region.contains(at[None])[0] for region in goal.avoid):
            return True
        return any(np.linalg.norm(at - np.asarray(p)) < goal.ruled_out_m for p in goal.ruled_out)

    def _detect(self, goal: FindGoal, frame: CameraFrame, result: FindResult) -> list[Detection]:
        """The detector on ``frame``, its time added to ``result``."""
        start = time.perf_counter()
        detections = self.detector.detect(frame.rgb, threshold=goal.threshold)
        result.detection_wall_s += time.perf_counter() - start
        charge_perception(self.robot, Thought.DETECTION)
        return detections

    def _table(self, frame: CameraFrame) -> tuple[np.ndarray, np.ndarray] | None:
        if self.table_finder is None:
            return None
        charge_perception(self.robot, Thought.TABLE)
        return self.table_finder(frame)

    def _find_table(self, frame: CameraFrame) -> TablePlane | None:
        """The top in ``frame`` (None in a dropped one), its fit charged."""
        if frame.dropped:
            return None
        charge_perception(self.robot, Thought.TABLE)
        return find_table(frame)

    def _mark(self, cover: TopCoverage, frame: CameraFrame) -> None:
        if not frame.dropped:
            charge_perception(self.robot, Thought.COVERAGE)
        cover.mark(frame)

    def _look_again_at(
        self, goal: FindGoal, estimate: ObjectEstimate, result: FindResult, ctx: GoalContext
    ) -> tuple[Detection, ObjectEstimate, CameraFrame] | None:
        """The head turned to ``estimate``: the same object detected and localised again (the
        detection nearest the first estimate), or None where the second look shows none."""
        ctx.check_cancel()
        self.robot.gaze_at(np.asarray(estimate.position, float), cancel=ctx.cancel_event)
        frame = self.robot.head_rgbd()
        if frame.dropped:
            return None
        detections = self._detect(goal, frame, result)
        table = self._table(frame)
        best: tuple[float, Detection, ObjectEstimate] | None = None
        for d in (d for d in detections if d.label == goal.label):
            again = localize(d, frame, table)
            charge_perception(self.robot, Thought.LOCALISATION)
            if again is None or self._ruled_out(goal, again):
                continue
            off = float(np.linalg.norm(np.asarray(again.position) - estimate.position))
            if off < RECENTRE_MATCH_M and (best is None or off < best[0]):
                best = (off, d, again)
        ctx.feedback({"recentred": best is not None})
        return None if best is None else (best[1], best[2], frame)

    def _raise_over_a_high_top(
        self, frame: CameraFrame, table: TablePlane | None, ctx: GoalContext
    ) -> bool:
        """Raise the torso (the arm lift, which it follows by half) where the table top in
        ``frame`` is less than ``MIN_VIEW_HEIGHT_M`` below the camera: from a kitchen
        counter's height its objects are seen edge on. The head is aimed again at where it
        looked. ``table`` is the top found in ``frame``. Whether it rose."""
        if frame.dropped:
            return False
        eye = np.asarray(frame.pose.position, float)
        if table is None or min(table.size) < MIN_TABLE_M:
            top = _level_with_the_eye(frame)  # a top at eye height shows no plane at all
            if top is None:
                return False
            point, normal, aim = top, np.array([0.0, 0.0, 1.0]), top
        else:
            point, normal = table.centre, table.normal
            axis = frame.pose.rotation.apply([0.0, 0.0, 1.0])  # the optical axis
            along = float(axis @ normal)
            aim = eye + axis * float((point - eye) @ normal) / along if along < -1e-3 else point
            if not table.inside(aim[None], margin=0.05)[0]:
                # the view's axis meets the top's plane off the top (a tilted top seen edge on
                # fits a plane that passes the eye: its axis met it 15 cm ahead, and the
                # raised head looked at the floor under the table; wild seed 137 try 12)
                aim = point
        height = float((eye - point) @ normal)
        lift = self.robot.joint_state()[ARM_LIFT]
        want = min(LIFT_MAX_M, lift + 2.0 * (MIN_VIEW_HEIGHT_M - height))
        if height >= MIN_VIEW_HEIGHT_M or want - lift < 0.02:
            return False
        ctx.feedback({"phase": "raise torso", "above_top_m": round(height, 3), "lift": want})
        self.robot.move_joints({ARM_LIFT: want}, cancel=ctx.cancel_event)
        self.robot.gaze_at(aim, cancel=ctx.cancel_event)
        return True

    def _faintest_guess(
        self,
        goal: FindGoal,
        matches: list[Detection],
        frame: CameraFrame,
        ctx: GoalContext,
        look: int,
        best: Faint | None,
    ) -> Faint | None:
        """``best`` or the best-scored of ``matches`` (all under ``goal.sure``) that
        localises, whichever scores higher: taken if no look shows a sure one."""
        for d in sorted(matches, key=lambda d: -d.score):
            if best is not None and d.score <= best[0]:
                break
            picked = self._first_usable(goal, [d], frame, self._table(frame), ctx, look - 1)
            if picked is not None:
                return (d.score, picked[0], picked[1], frame)
        return best

    def _looks(
        self, goal: FindGoal, ctx: GoalContext
    ) -> Iterator[tuple[CameraFrame, TopCoverage | None]]:
        """Every look's frame and the coverage of the top so far: as the head is (the torso
        raised first over a high top), lowered (the thesis's second look), then aimed where
        the top is still unseen, or, with no top in view, turned by ``goal.sweep_rad``."""
        frame = self.robot.head_rgbd()
        table = self._find_table(frame)
        if self._raise_over_a_high_top(frame, table, ctx):
            frame = self.robot.head_rgbd()
            table = self._find_table(frame)
        js = self.robot.joint_state()
        pan, tilt = js[HEAD_PAN], js[HEAD_TILT]
        cover = TopCoverage.start(frame, table) if goal.cover else None
        if cover is not None:
            charge_perception(self.robot, Thought.COVERAGE)
        yield frame, cover
        for k in range(1, goal.looks):
            ctx.check_cancel()
            head = {HEAD_PAN: pan, HEAD_TILT: tilt - goal.look_down_rad * k}
            self.robot.move_joints(head, cancel=ctx.cancel_event)
            frame = self.robot.head_rgbd()
            if cover is not None:
                self._mark(cover, frame)
            yield frame, cover
        if cover is None:
            for d in goal.sweep_rad:
                ctx.check_cancel()
                head = {HEAD_PAN: pan + d, HEAD_TILT: tilt}
                self.robot.move_joints(head, cancel=ctx.cancel_event)
                yield self.robot.head_rgbd(), None
            return
        for _ in range(goal.looks, goal.max_looks):
            ctx.check_cancel()
            aim = cover.next_aim(np.asarray(frame.pose.position, float))
            if aim is None:
                return
            ctx.feedback({"phase": "cover", "seen_fraction": round(cover.fraction_seen(), 3)})
            self.robot.gaze_at(aim, cancel=ctx.cancel_event)
            frame = self.robot.head_rgbd()
            self._mark(cover, frame)
            yield frame, cover

    def run(self, goal: FindGoal, ctx: GoalContext) -> FindResult:
        result = FindResult(False, goal.label)
        seen: set[str] = set()
        coverage: TopCoverage | None = None
        faint: Faint | None = None
        for frame, cover in self._looks(goal, ctx):
            coverage = cover
            result.looks += 1
            look = result.looks
            if frame.dropped:
                ctx.feedback({"look": look, "dropped_frame": True})
                continue
            detections = self._detect(goal, frame, result)
            matches = [d for d in detections if d.label == goal.label]
            seen |= {d.label for d in detections if d.label != goal.label}
            ctx.feedback({"look": look, "seen": sorted(d.label for d in detections)})
            kept = [d for d in matches if carrier(d, detections) is None]
            if len(kept) < len(matches):
                ctx.feedback({"look": look, "part_of_another": len(matches) - len(kept)})
                matches = kept
            sure = [d for d in matches if goal.sure is None or d.score >= goal.sure]
            if not sure:
                faint = self._faintest_guess(goal, matches, frame, ctx, look, faint)
                continue
            picked = self._first_usable(goal, sure, frame, self._table(frame), ctx, look - 1)
            if picked is None:
                continue
            chosen, estimate = picked
            aside = look > goal.looks  # a coverage look: the head aimed at another part
            if goal.recentre and (aside or cut_by_border(chosen.mask)):
                again = self._look_again_at(goal, estimate, result, ctx)
                if again is not None:
                    chosen, estimate, frame = again
                    result.recentred = True
            if not goal.partial and partly_seen(estimate):  # the border cut it, and still
                ctx.feedback({"look": look, "partly_seen": True})
                continue
            result.found, result.estimate, result.detection, result.frame = (
                True,
                estimate,
                chosen,
                frame,
            )
            break
        if not result.found and faint is not None:
            _, result.detection, result.estimate, result.frame = faint
            result.found = True
            ctx.feedback({"faint": round(result.detection.score, 3)})
        if not result.found and goal.known is not None:
            self._remembered(goal.known, result, ctx)
        result.instead = sorted(seen)
        if coverage is not None:
            result.table = coverage.table
            result.seen_fraction = coverage.fraction_seen()
            result.unseen_m2 = coverage.unseen_m2()
            rest = None if result.found else coverage.standpoint(self.robot.base_pose())
            if rest is not None:
                result.standpoint, result.unseen_at = rest
        return result
