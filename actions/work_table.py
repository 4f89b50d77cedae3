"""Stage two of seed 000 on the work table: the scan before and after a release, and the
magnet's path through the regions whose counts add up to the number wanted.

The scan: the hand camera square to the table over the release point (the seed's camera
looks down from a fixed height; here the arm holds the hand there). Every scan of a round is
taken from the same joint configuration, the first one's, so the pictures before and after
differ only where parts now lie: the difference of two views 1 px apart is the table's
grain everywhere.

The path: the magnet over each region in turn, down until the wrist feels the parts (or to
their height over the table), a dwell, and up; the force stays on between regions, so the
parts of the ones before ride along (the path's edges keep clear of the other regions, so the
field draws nothing else in on the way).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial.transform import Rotation

from actions.blind_grab import (
    DESCENT_SPEED,
    DOWN,
    DWELL_S,
    TOUCH_N,
    near_the_stand,
)
from actions.box_search import locate_marked
from actions.motion import Motion, MovingWorker, touch_monitor
from actions.outcomes import MotionOutcome
from actions.weighing import WEIGH_S, weigh
from actions.worker import GoalContext
from top_app.perception.work_table.bolts import bolt_on_table
from top_app.perception.work_table.counting import SingleAreaModel
from top_app.perception.work_table.on_table import TableRegion, on_table
from top_app.perception.work_table.regions import table_regions
from top_app.perception.work_table.standing import standing_bolts
from top_app.planning.cartesian import CartesianFailure, by_arm_lift, descend, lift
from top_app.planning.fixture_model import FixtureModel
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.planner import PlanFailure, PlanResult
from top_app.planning.region_path import RegionGraph, plan_path
from top_app.planning.scene import HIDDEN, TABLE, VOXELS, StorageBoxModel
from top_app.robot.description import CUP_LINK, HAND_CAMERA_FRAME, HAND_LINKS, NEUTRAL
from top_app.robot.types import CameraFrame

BLIND = (VOXELS, HIDDEN)  # the parts' depth is not to be trusted: the table's scene only
PATH_HOVER_M = 0.05  # the face over the table between regions: the seed's reach, no less
GAZE_Z_M = 0.6  # the head looks this high over the point for the table (tops 0.4 to 0.8 m)
SPECK_SHARE = 0.5  # a region under half a part's area is a speck, not a part
WORK_RADIUS_M = 0.15  # the work area round the release point: a sweep spreads parts 10 cm
#: an edge of the path passing this near a third region's centre is blocked. The seed's 5 cm
#: is its magnet's reach on a path along the table with the magnet on; here the magnet takes
#: one region a trip and rises between regions (``PATH_HOVER_M``), so what an edge must keep
#: clear of is only what the face's weak field draws in as it comes down onto a region: a nut
#: whose edge is a centimetre beyond the face's. At 5 cm, seven single nuts strewn 4 to 8 cm
#: apart (a random pile's first release) had no path at all, and every later grab crowded
#: the table more.
TRIP_REACH_M = 0.03
CENTRE_TRIES = 2  # moves to put a centred view's optical axis on its point
CENTRED_M = 0.003  # near enough


def regions_near(
    frame: CameraFrame, bare_rgb: np.ndarray, table_z: float, around: tuple[float, float]
) -> list[TableRegion]:
    """What lies on the table in ``frame`` against the bare table's picture, within
    ``WORK_RADIUS_M`` of the release point ``around`` (the camera sees into the bins beside
    the work area, where the pile has moved since the bare scan)."""
    found = on_table(frame, table_regions(bare_rgb, frame.rgb), table_z)
    return [t for t in found if np.hypot(*np.subtract(t.centre, around)) <= WORK_RADIUS_M]


def standing_near(
    frame: CameraFrame,
    bare_rgb: np.ndarray,
    table_z: float,
    around: tuple[float, float],
    head_d_m: float,
) -> tuple[dict, ...]:
    """The bolts standing on their heads within ``WORK_RADIUS_M`` of the release point."""
    return standing_bolts(frame, bare_rgb, table_z, head_d_m, around, WORK_RADIUS_M)


def not_specks(near: list[TableRegion], single_area_m2: float) -> list[TableRegion]:
    """The regions of at least ``SPECK_SHARE`` of a single part's area."""
    model = SingleAreaModel.from_samples([single_area_m2], unit="m2")
    return [t for t in near if model.ratio(t.area_m2) >= SPECK_SHARE]


def counted(
    near: list[TableRegion], single_area_m2: float, heap_factor: float = 1.0
) -> tuple[dict, ...]:
    """The regions' summaries with their counts, specks left out."""
    model = replace(SingleAreaModel.from_samples([single_area_m2], unit="m2"),
                    heap_factor=heap_factor)  # fmt: skip
    parts = not_specks(near, single_area_m2)
    return tuple({**t.summary(), "count": model.count(t.area_m2)} for t in parts)


def single_bolts(
    frame: CameraFrame,
    near: list[TableRegion],
    single_area_m2: float,
    table_z: float,
    length_m: float,
    head_h_m: float,
    axis_h_m: float = 0.0,
) -> tuple[tuple[dict, ...], int]:
    """Seed 002's detection on a scan: each region that is one bolt lying on the table (its
    head's centre and angle, map frame; its axis ``axis_h_m`` over the table), and how many
    regions were not one bolt."""
    found = [bolt_on_table(frame, t.region, table_z, length_m, head_h_m, axis_h_m)
             for t in not_specks(near, single_area_m2)]  # fmt: skip
    bolts = tuple(b.summary() for b in found if b is not None)
    return bolts, len(found) - len(bolts)


def path_through(regions: tuple[dict, ...], wanted: int, seed: int) -> dict | None:
    """The magnet's path through regions whose counts add up to ``wanted`` (the regions'
    order, their centres), single-part regions first (the seed's insight: a several-part
    region's count is the one to doubt), or None where no set of them does."""
    if not regions:
        return None
    path = plan_path(region_graph(regions), wanted, seed=seed, prefer_singles=True)
    if path is None:
        return None
    return {**path.summary(), "stops": [regions[i]["centre"] for i in path.indices]}


def region_graph(regions: tuple[dict, ...]) -> RegionGraph:
    """The graph over a scan's regions the path is planned in (and the recording draws)."""
    centres = np.array([r["centre"] for r in regions], float).reshape(-1, 2)
    return RegionGraph(centres, [r["count"] for r in regions], reach_m=TRIP_REACH_M)


@dataclass(frozen=True)
class PlannedPath:
    """A path through a scan's regions (:func:`path_through`'s: its indices are into
    ``regions``), as the recording draws it."""

    regions: tuple[dict, ...]
    path: dict


@dataclass(frozen=True)
class ScanGoal:
    point: tuple[float, float]  # on the table (map x, y), the scan's centre
    height_m: float  # the magnet's face over the table (the camera is a little higher)
    yaw: float = 0.0
    #: the round's first scan's configuration and the table's height it found, to scan from
    #: again: the pictures of a round must be taken from one pose
    q: np.ndarray | None = None
    table_z: float | None = None
    #: boxes (or fixtures) to locate by their markers while the arm is folded (name, model),
    #: before the first scan: where the load goes later, when the arm over the table hides them
    locate: tuple[tuple[str, StorageBoxModel | FixtureModel], ...] = ()
    stand: tuple[float, float] | None = None  # the waypoint the base keeps near (map x, y)
    #: the camera's optical axis through the point (the picture centred on it), not the
    #: camera over it: the hand camera looks a little askew of the face's axis
    centre_view: bool = False


@dataclass
class ScanResult:
    outcome: MotionOutcome
    reason: str = ""
    frame: CameraFrame | None = None
    q: np.ndarray | None = None  # where it was taken from
    table_z: float | None = None  # the table's top under the point, as the head saw it


class TableScanWorker(MovingWorker):
    action = "table_scan"

    def _plan_scan(self, goal: ScanGoal, table_z: float) -> tuple[PlanResult, np.ndarray]:
        """The plan to the scan's pose (the goal's joints, or the camera over the point) and
        where the face is to be (None for the joints)."""
        mover = self.mover
        if goal.q is not None:
            return mover.plan_to(goal.q, ignore=BLIND), None
        # the camera, not the magnet, over the point: the camera's offset from the face in
        # the map is the model's at the configuration the IK finds for the face there
        at = np.array([*goal.point, table_z + goal.height_m])
        for q in solve_cup_pose(mover.world, at, DOWN, goal.yaw, mover.q_now())[:1]:
            mover.world.set_configuration(q)
            at[:2] += np.asarray(goal.point) - self._seen_at(table_z, False)
        planned = mover.plan_to_cup(at, DOWN, goal.yaw, ignore=BLIND,
                                    **near_the_stand(mover, goal.stand))  # fmt: skip
        return planned, at

    def run(self, goal: ScanGoal, ctx: GoalContext) -> ScanResult:
        mover = self.mover
        table_z = goal.table_z
        if table_z is None:
            table_z = self._table_under(goal.point)
            if table_z is None:
                return ScanResult(MotionOutcome.NO_PLAN, f"no table seen under {goal.point}")
        for name, model in goal.locate:
            located = locate_marked(self.robot, model, None, cancel=ctx.cancel_event)
            if located is None:
                return ScanResult(MotionOutcome.NO_PLAN, f"{name}: marker not seen")
            self.scene.set_bin(name, model, located)
        planned, at = self._plan_scan(goal, table_z)
        if not planned.ok and planned.reason is PlanFailure.START_IN_COLLISION:
            # the hand ended inside the padding of what it worked at (the fixture's block
            # after an insertion, the bench after a put-back): straight up, and again (a
            # random try ended there, its fixture not yet full)
            mover.unstick(planned, ctx, up=True)
            planned, at = self._plan_scan(goal, table_z)
        if not planned.ok:
            return ScanResult(MotionOutcome.NO_PLAN, f"no scan pose: {planned.reason}")
        motion = mover.execute(planned, cancel=ctx.cancel_event)
        if not motion.ok:
            return ScanResult(motion.status, motion.reason)
        if goal.centre_view and goal.q is None:
            motion = self._centre_on(goal, at, table_z, ctx)
            if not motion.ok:
                return ScanResult(motion.status, motion.reason)
        self.robot.wait(0.3)  # the arm at rest: a sharp, repeatable picture
        q = goal.q if goal.q is not None else mover.q_now()
        frame = self.robot.hand_camera()
        return ScanResult(MotionOutcome.SUCCEEDED, frame=frame, q=q, table_z=table_z)

    def _centre_on(self, goal: ScanGoal, at: np.ndarray, table_z: float, ctx: GoalContext):
        """Moves that bring the optical axis onto the point, from where the arm is (its
        joint states): the plan's configuration puts the camera where its IK guess did not."""
        mover = self.mover
        motion = None
        for _ in range(CENTRE_TRIES):
            mover.world.set_configuration(mover.q_now())
            miss = np.asarray(goal.point) - self._seen_at(table_z, True)
            if float(np.hypot(*miss)) <= CENTRED_M:
                break
            at = at + np.array([*miss, 0.0])
            planned = mover.plan_to_cup(at, DOWN, goal.yaw, ignore=BLIND,
                                        **near_the_stand(mover, goal.stand))  # fmt: skip
            if not planned.ok:
                break  # the first pose's picture will do
            motion = mover.execute(planned, cancel=ctx.cancel_event)
            if not motion.ok:
                return motion
        return motion or Motion(MotionOutcome.SUCCEEDED)

    def _seen_at(self, table_z: float, on_axis: bool) -> np.ndarray:
        """Where the camera is over the table (map x, y) at the planning world's
        configuration, or where its optical axis (+z) meets the table's plane."""
        position, quat = self.mover.world.link_pose(HAND_CAMERA_FRAME)
        if not on_axis:
            return np.asarray(position[:2], float)
        axis = Rotation.from_quat(quat).as_matrix()[:, 2]
        if axis[2] > -1e-3:
            return np.asarray(position[:2], float)
        return np.asarray(position[:2] + axis[:2] * (table_z - position[2]) / axis[2], float)

    def _table_under(self, xy: tuple[float, float]) -> float | None:
        """The height of the table top the head sees under ``xy`` (a look from where the
        robot stands, the arm folded out of the view first)."""
        self.robot.move_joints(dict(NEUTRAL))
        self.robot.gaze_at(np.array([xy[0], xy[1], GAZE_Z_M]))
        self.look()
        point = np.array([[xy[0], xy[1], 0.0]])
        for table in self.scene.tables:
            if table.inside(point, margin=0.02)[0]:
                return float(table.height_at(np.asarray(xy, float)))
        return None


@dataclass(frozen=True)
class PathGoal:
    stops: tuple[tuple[float, float], ...]  # the regions' centres in the path's order (map)
    table_z: float
    part_height_m: float  # a part lying on the table: how low the face may go
    force_n: float
    yaw: float = 0.0
    stand: tuple[float, float] | None = None  # the waypoint the base keeps near (map x, y)


@dataclass
class PathResult:
    outcome: MotionOutcome
    reason: str = ""
    held_kg: float = 0.0
    stops: list[dict] = field(default_factory=list)

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "held_kg": round(self.held_kg, 4),
            "stops": self.stops,
        }


class MagnetPathWorker(MovingWorker):
    action = "magnet_path"

    def run(self, goal: PathGoal, ctx: GoalContext) -> PathResult:
        robot, mover = self.robot, self.mover
        result = PathResult(MotionOutcome.SUCCEEDED)
        hover_z = goal.table_z + goal.part_height_m + PATH_HOVER_M
        for k, (x, y) in enumerate(goal.stops):
            ctx.check_cancel()
            planned = mover.plan_to_cup(np.array([x, y, hover_z]), DOWN, goal.yaw, ignore=BLIND,
                                        **near_the_stand(mover, goal.stand))  # fmt: skip
            if not planned.ok:
                result.outcome, result.reason = MotionOutcome.NO_PLAN, f"stop {k}: no plan"
                break
            motion = mover.execute(planned, cancel=ctx.cancel_event)
            if not motion.ok:
                result.outcome, result.reason = motion.status, f"stop {k}: {motion.reason}"
                break
            # what each stop adds, weighed over it before and after: the hand's tare taken
            # over the bin read up to two bolts (4.4 g each) too many or too few here, the
            # wrist a degree differently tilted (the hand's 0.57 kg turned by 1 degree: 10 g)
            robot.wait(WEIGH_S)
            before = robot.wrist_wrench().force.copy()
            robot.set_magnet_force(goal.force_n)
            stop = self._down_and_up(goal, hover_z, ctx)
            result.held_kg += weigh(robot, before)
            result.stops.append({"at": [round(x, 4), round(y, 4)], "descent": stop})
        return result

    def _down_and_up(self, goal: PathGoal, hover_z: float, ctx: GoalContext) -> str:
        """Down onto the region's parts until the wrist feels them, a dwell, and back up."""
        mover, world = self.mover, self.mover.world
        tables = [TABLE, *self.scene.table_parts()]
        depth = hover_z - (goal.table_z + goal.part_height_m / 2)
        q = mover.q_now()
        with world.touching(tables, HAND_LINKS):
            path = descend(world, q, depth, ignore=BLIND, speed=DESCENT_SPEED, move_base=False)
            if path.reason is CartesianFailure.IK_FAILED:
                path = by_arm_lift(world, q, -depth, ignore=BLIND, speed=DESCENT_SPEED)
        # axial: the face meeting the parts pushes back along the cup's axis; the jolt as
        # the descent starts does not (read as a touch, it stopped picks 7 mm into a 58 mm
        # descent, the face 5 cm over the bolt: a third of a mission's single-bolt picks)
        monitor = touch_monitor(self.robot, TOUCH_N, axial=True)
        motion = mover.straight(path, monitor=monitor, cancel=ctx.cancel_event)
        self.robot.wait(DWELL_S)
        rise = hover_z - float(self.robot.link_pose(CUP_LINK).position[2])
        with world.touching(tables, HAND_LINKS):
            up = lift(world, mover.q_now(), max(rise, 0.0), ignore=(*BLIND, *tables),
                      speed=0.06, move_base=False)  # fmt: skip
        mover.straight(up, cancel=ctx.cancel_event)
        return motion.reason or ("end_of_descent" if path.ok else str(path.reason))
