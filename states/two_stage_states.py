"""The TWO_STAGE machine's states (seed 000): scan the bare table, grab blind from the bin,
release onto the table, scan and count, plan the magnet's path, pick along it, weigh, drop
into the returnable box, and round again until the box holds what was asked.

Each calls the workers through the action client like the other machines' states; every loop
is bounded (``Bounds.two_stage_grabs`` grabs, ``two_stage_paths`` paths, ``bin_misses`` empty
grabs in a row), so no pile keeps the robot forever. The counts the states go by are the
robot's own: the regions' areas over the learnt single part's, and the wrist's weighing.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from actions.blind_grab import MAX_BASE_SHIFT_M, BlindGrabGoal, BlindGrabResult
from actions.gaze import GazeGoal
from actions.outcomes import MotionOutcome, MoveOutcome, PickOutcome
from actions.release import ReleaseGoal, ReleaseResult
from actions.work_table import (
    PathGoal,
    PathResult,
    PlannedPath,
    ScanGoal,
    ScanResult,
    counted,
    path_through,
    regions_near,
    single_bolts,
    standing_near,
)
from states.base import TopState
from states.bin_states import MoveToStand
from states.context import TopContext
from states.viewpoints import DrivingState

SCAN_HEIGHT_M = 0.3  # the magnet's face over the table when the hand camera scans it
#: the grabs' aims over the bin's floor in turn (shares of its spread, bin frame): the middle
#: first, then round it, so a grab does not go where the last one left a hollow
AIMS = ((0.0, 0.0), (0.5, 0.5), (-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.0, 0.6), (0.0, -0.6))
BOX_OVER_RIM_M = 0.05  # the magnet's face over the box's rim when it lets go


def parts_by_weight(weight_kg: float, part_kg: float) -> int:
    return max(0, round(weight_kg / part_kg))


def stand_of(ctx: TopContext, name: str) -> tuple[float, float]:
    """The waypoint's base position (map x, y): where the workers keep the base near."""
    pose = ctx.map.waypoints[name].pose
    return (pose.x, pose.y)


#: a base turned this far or less from its stand's heading stays (see :class:`NearStand`)
NEAR_STAND_RAD = math.radians(30.0)


class NearStand(MoveToStand):
    """reached | blocked: :class:`MoveToStand` for a loaded magnet: a base already near the
    stand stays where it is. Every two-stage worker plans its moves with the base kept within
    ``MAX_BASE_SHIFT_M`` of the stand, so the drive back would only re-centre it, and with a
    cluster hanging on the magnet over the bin the fold before the drive had no plan and the
    drive, with the arm still out, no way (a random pile's bench at 0.55 m). Staying, the head
    looks at the stand's gaze point as after a drive. The empty magnet's moves (to the bin,
    to the table at the start) drive back as before: the fold is free, and the grab's hover
    over the bin wants the base where the stand puts it."""

    def step(self, ud: Any) -> str:
        wp = self.ctx.map.waypoints[ud[self.key]]
        here = self.ctx.tools.robot.base_pose()
        turn = abs(math.remainder(here.yaw - wp.pose.yaw, 2 * math.pi))
        if here.distance_to(wp.pose) > MAX_BASE_SHIFT_M or turn > NEAR_STAND_RAD:
            return super().step(ud)
        gaze = wp.gaze_in_map()
        if gaze is not None:
            self.call(self.ctx.tools.gaze, GazeGoal(gaze))
        return "reached"


def weighed(ud: Any, grab: BlindGrabResult) -> int:
    """What a grab came up with, by the wrist's weighing, into the record; its count."""
    ud.empty_force = grab.empty_force
    count = grab.count(ud.part_kg)
    ud.grabbed, ud.held = (*ud.grabbed, count), count
    return count


class FoldedToStand(MoveToStand):
    """reached | blocked: :class:`MoveToStand` with the empty arm folded first, even where
    the base is already there: the grab finds the bin by its marker, and the arm left out
    over the work table by the scan hid it from the head (two random piles on low benches,
    the base not moved, no fold: the marker not seen)."""

    def step(self, ud: Any) -> str:
        self.fold_arm()
        return super().step(ud)


class GrabFromBin(DrivingState):
    """grabbed | missed (nothing came up: grab again) | failed (no plan, a stop, or
    ``Bounds.bin_misses`` empty grabs in a row)."""

    def __init__(self, ctx: TopContext) -> None:
        keys = ("grabs", "missed_grabs", "grabbed", "held", "empty_force")
        super().__init__(ctx, ("grabbed", "missed", "failed"),
                         reads=("bin", "stand_at", "grab_force_n", "part_kg", *keys),
                         writes=keys)  # fmt: skip

    def step(self, ud: Any) -> str:
        model = self.ctx.bins[ud.bin]
        gaze = self.ctx.map.waypoints[ud.stand_at].gaze_in_map()
        look_at = np.asarray(gaze if gaze is not None else (0.0, 0.0, 0.0), float)
        aim = AIMS[ud.grabs % len(AIMS)]
        goal = BlindGrabGoal(ud.bin, model, look_at, ud.grab_force_n, ud.part_kg, aim,
                             stand=stand_of(self.ctx, ud.stand_at))  # fmt: skip
        grab: BlindGrabResult = self.call(self.ctx.tools.blind_grab, goal)
        self.ctx.note(self.label, grab.summary(), grab)
        ud.grabs = ud.grabs + 1
        if grab.outcome != PickOutcome.PICKED:
            return self.fail(ud, f"grab {ud.grabs}: {grab.outcome}: {grab.reason}")
        count = weighed(ud, grab)
        if count == 0:
            ud.missed_grabs = ud.missed_grabs + 1
            if ud.missed_grabs >= self.ctx.bounds.bin_misses:
                return self.fail(ud, f"{ud.missed_grabs} grabs in a row came up empty")
            self.ctx.tools.robot.set_magnet_force(0.0)
            return "missed"
        ud.missed_grabs = 0
        return "grabbed"


class ReleaseOnTable(DrivingState):
    """released | failed: what the magnet holds, swept off over the release point. Where the
    arm has no way there from where the base stayed (:class:`NearStand`), the base drives
    back to the stand and the release is planned again from there."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("released", "failed"),
                         reads=("release_at", "table_z", "release_height_m", "sweep_m",
                                "grab_force_n", "empty_force", "part_kg", "released", "held",
                                "table_stand"),
                         writes=("released", "held"))  # fmt: skip

    def step(self, ud: Any) -> str:
        point = np.array([*ud.release_at, ud.table_z])
        stand = stand_of(self.ctx, ud.table_stand)
        goal = ReleaseGoal(point, ud.release_height_m, ud.empty_force, sweep_m=ud.sweep_m,
                           force_n=ud.grab_force_n, stand=stand)  # fmt: skip
        result: ReleaseResult = self.call(self.ctx.tools.release, goal)
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome == MotionOutcome.NO_PLAN:
            wp = self.ctx.map.waypoints[ud.table_stand]
            if self.drive(wp) == MoveOutcome.SUCCEEDED:
                result = self.call(self.ctx.tools.release, goal)
                self.ctx.note(self.label, {"from_the_stand": result.summary()}, result)
        if result.outcome != MotionOutcome.SUCCEEDED:
            return self.fail(ud, f"release: {result.outcome}: {result.reason}")
        ud.released = (*ud.released, parts_by_weight(result.released_kg, ud.part_kg))
        ud.held = parts_by_weight(result.left_kg, ud.part_kg)
        return "released"


class ScanTable(DrivingState):
    """bare (the first scan: the background, before anything was released) | counted (the
    regions of what lies on the table now, and their counts) | failed."""

    def __init__(self, ctx: TopContext) -> None:
        keys = ("bare_q", "table_z", "bare_rgb", "bare_frame", "scans", "on_table", "regions",
                "bolts", "not_one_bolt", "standing")  # fmt: skip
        super().__init__(ctx, ("bare", "counted", "failed"),
                         reads=("release_at", "single_area_m2", "heap_factor", "into",
                                "table_stand", "fills",
                                "part_length_m", "head_h_m", "part_height_m", *keys),
                         writes=keys)  # fmt: skip

    def step(self, ud: Any) -> str:
        q = None if ud.bare_q is None else np.asarray(ud.bare_q, float)
        first = ud.bare_q is None  # the returnable box located while the arm is folded
        target = self.ctx.bins.get(ud.into) or self.ctx.fixtures[ud.into]
        locate = ((ud.into, target),) if first else ()
        goal = ScanGoal(tuple(ud.release_at), SCAN_HEIGHT_M, q=q, table_z=ud.table_z,
                        locate=locate, stand=stand_of(self.ctx, ud.table_stand))  # fmt: skip
        scan: ScanResult = self.call(self.ctx.tools.table_scan, goal)
        if scan.outcome != MotionOutcome.SUCCEEDED or scan.frame is None:
            return self.fail(ud, f"scan: {scan.outcome}: {scan.reason}")
        if ud.bare_q is None:
            ud.bare_q, ud.bare_rgb = tuple(float(v) for v in scan.q), scan.frame.rgb
            ud.bare_frame = scan.frame
            ud.table_z = scan.table_z
            self.ctx.note(self.label, {"bare": True}, scan)
            return "bare"
        near = regions_near(scan.frame, ud.bare_rgb, ud.table_z, tuple(ud.release_at))
        regions = counted(near, ud.single_area_m2, ud.heap_factor)
        ud.regions, ud.on_table = regions, sum(r["count"] for r in regions)
        if ud.fills == "fixture":
            ud.bolts, ud.not_one_bolt = single_bolts(
                scan.frame,
                near,
                ud.single_area_m2,
                ud.table_z,
                ud.part_length_m,
                ud.head_h_m,
                ud.part_height_m / 2,  # a lying bolt's axis, on its head's radius
            )
            # a lying bolt's height is its head's diameter: a standing one shows that disc
            ud.standing = standing_near(scan.frame, ud.bare_rgb, ud.table_z,
                                        tuple(ud.release_at), ud.part_height_m)  # fmt: skip
        # each region's centre and count: what the scoring sets the parts truly there against
        counts = [[*r["centre"], r["count"]] for r in regions]
        outlines = [r["outline"] for r in regions]
        ud.scans = (*ud.scans, {"regions": len(regions), "parts": ud.on_table, "counts": counts,
                                "outlines": outlines})  # fmt: skip
        self.ctx.note(self.label, {"regions": list(regions), "parts": ud.on_table}, scan)
        return "counted"


class PlanPickPath(TopState):
    """path (regions whose counts add up to what is still wanted) | more_parts (too few on
    the table, or no set of regions that adds up: another grab) | failed (the bounds)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("path", "more_parts", "failed"),
                         reads=("regions", "on_table", "wanted", "delivered", "grabs", "paths",
                                "unreachable"),
                         writes=("path", "paths"))  # fmt: skip

    def step(self, ud: Any) -> str:
        bounds = self.ctx.bounds
        wanted = ud.wanted - ud.delivered
        if ud.paths >= bounds.two_stage_paths:
            return self.fail(ud, f"{ud.paths} paths planned, {ud.delivered}/{ud.wanted} delivered")
        regions = reachable(ud.regions, ud.unreachable)
        on_table = sum(r["count"] for r in regions)
        path = path_through(regions, wanted, ud.paths) if on_table >= wanted else None
        if path is None:
            if ud.grabs >= bounds.two_stage_grabs:
                why = f"{ud.on_table} parts on the table in {len(ud.regions)} regions"
                return self.fail(ud, f"no path of {wanted} parts ({why}) after {ud.grabs} grabs")
            return "more_parts"
        ud.path = path
        ud.paths = ud.paths + 1
        self.ctx.note(self.label, path, PlannedPath(regions, path))
        return "path"


#: a region whose centre lies this near one the arm could not reach is left out of paths
UNREACHABLE_NEAR_M = 0.02


def reachable(regions: tuple[dict, ...], unreachable: tuple[tuple[float, float], ...]):
    """The regions not at a place the magnet's path found no plan to."""
    if not unreachable:
        return tuple(regions)
    far = np.asarray(unreachable, float).reshape(-1, 2)

    def clear(r: dict) -> bool:
        return np.hypot(*(far - np.asarray(r["centre"], float)).T).min() > UNREACHABLE_NEAR_M

    return tuple(r for r in regions if clear(r))


class PickAlongPath(DrivingState):
    """picked (what the magnet holds now, weighed) | unreachable (no plan to the region: it
    is left out of the next paths) | failed.

    One region a trip, the path's first: the HSR's 25 mm face holds one nut, and a second
    region's parts would only cling to it (a quarter of its hold, a sixteenth for a third
    region's), so a load of several regions fell apart on the way or, at the force that held
    it, drew in the neighbours of every stop. A lone part is taken at a force a few times its
    weight (seed 002's force set for exactly one), whose field reaches about a centimetre; a
    cluster at the grab's force. The rest of the path is planned again from the next scan.

    The lone force's first guess takes the face a nut covers lying flat; a part that covers
    less of it (a bolt on its side touches the face along a strip) comes up with nothing, and
    the force is doubled for the next lone pick, as the wrist's weighing says (seed 002 set
    its force for one bolt by trial)."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("picked", "unreachable", "failed"),
                         reads=("path", "table_z", "part_height_m", "grab_force_n",
                                "empty_force", "part_kg", "table_stand", "single_force_n",
                                "unreachable"),
                         writes=("held", "single_force_n", "unreachable"))  # fmt: skip

    def step(self, ud: Any) -> str:
        stop, count = ud.path["stops"][0], ud.path["counts"][0]
        lone = ud.single_force_n or single_force(ud.part_kg)
        force = ud.grab_force_n if count > 1 else min(ud.grab_force_n, lone)
        ended, held = take_up(self, ud, stop, force, "path")
        if ended:
            return ended
        ud.held = held
        if count == 1 and held == 0:
            ud.single_force_n = min(ud.grab_force_n, 2.0 * force)
        return "picked"


def take_up(state: DrivingState, ud: Any, xy, force: float, what: str) -> tuple[str | None, int]:
    """The magnet down onto ``xy`` of the table at ``force`` and up again: the outcome to end
    the state with (unreachable: no plan to it, left out of later picks; failed), or None,
    and what the magnet holds by the wrist's weighing."""
    x, y = float(xy[0]), float(xy[1])
    goal = PathGoal(((x, y),), ud.table_z, ud.part_height_m, force,
                    stand=stand_of(state.ctx, ud.table_stand))  # fmt: skip
    result: PathResult = state.call(state.ctx.tools.magnet_path, goal)
    state.ctx.note(state.label, {**result.summary(), "force_n": round(force, 2)}, result)
    held = parts_by_weight(result.held_kg, ud.part_kg)
    if result.outcome == MotionOutcome.NO_PLAN and not held:
        ud.unreachable = (*ud.unreachable, (x, y))
        return "unreachable", 0
    if result.outcome != MotionOutcome.SUCCEEDED:
        return state.fail(ud, f"{what}: {result.outcome}: {result.reason}"), held
    return None, held


#: a lone part's force: this many times its weight over the face it covers lying flat (a
#: nut's 0.6), so it holds through the moves and reaches no neighbour a centimetre off
SINGLE_HOLD_FACTOR = 4.0
SINGLE_SHARE = 0.6


def single_force(part_kg: float) -> float:
    return SINGLE_HOLD_FACTOR * part_kg * 9.81 / SINGLE_SHARE


def check_load(ud: Any) -> str:
    """drop (no more than still wanted on the magnet) | put_back (more: back onto the table,
    counted again) | rescan (nothing came up)."""
    if ud.held == 0:
        return "rescan"
    return "drop" if ud.held <= ud.wanted - ud.delivered else "put_back"


class DropIntoBox(DrivingState):
    """dropped | failed: the load over the returnable box (located by its marker), let go."""

    def __init__(self, ctx: TopContext) -> None:
        super().__init__(ctx, ("dropped", "failed"),
                         reads=("into", "table_stand", "empty_force", "part_kg", "delivered",
                                "held"),
                         writes=("delivered", "held"))  # fmt: skip

    def step(self, ud: Any) -> str:
        model = self.ctx.bins[ud.into]
        gaze = self.ctx.map.waypoints[ud.table_stand].gaze_in_map()
        look_at = np.asarray(gaze if gaze is not None else (0.0, 0.0, 0.0), float)
        goal = ReleaseGoal(np.zeros(3), BOX_OVER_RIM_M, ud.empty_force,
                           into=(ud.into, model, look_at),
                           stand=stand_of(self.ctx, ud.table_stand))  # fmt: skip
        result: ReleaseResult = self.call(self.ctx.tools.release, goal)
        self.ctx.note(self.label, result.summary(), result)
        if result.outcome != MotionOutcome.SUCCEEDED:
            return self.fail(ud, f"drop: {result.outcome}: {result.reason}")
        ud.delivered = ud.delivered + parts_by_weight(result.released_kg, ud.part_kg)
        ud.held = parts_by_weight(result.left_kg, ud.part_kg)
        return "dropped"


def delivered_all(ud: Any) -> str:
    """done (the box holds what was wanted) | more (pick again) | over (more went in)."""
    if ud.delivered == ud.wanted:
        return "done"
    if ud.delivered > ud.wanted:
        ud.failure = f"{ud.delivered} parts went into the box, {ud.wanted} wanted"
        return "over"
    return "more"


def count_return(ud: Any) -> str:
    ud.returned = ud.returned + 1
    return "ok"
