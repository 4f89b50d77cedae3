"""From a mission file to what the robot is given: its map, box model, settings and tasks.

This is the line between the mission (which also describes the simulated world) and the
robot's software: only the map, the storage box's model, the settings and the task list cross
it. Where the world's objects are stays on the simulator's side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from states.context import RobotMap, Waypoint
from top_app.missions.bin_checks import grid_cells
from top_app.missions.checks import fill_names, object_names
from top_app.missions.fixture_geometry import marker_centre, marker_side, post_box
from top_app.missions.loader import Mission
from top_app.missions.schema import MissionSpec
from top_app.planning.fixture_model import FixtureModel
from top_app.planning.scene import StorageBoxModel
from top_app.robot.part_models import part_model
from top_app.robot.types import AfterPick, Pose2D
from top_app.settings import Settings
from top_app.sim.object_catalog import object_type


@dataclass(frozen=True)
class TaskPlan:
    """One task as the robot gets it (``target`` is a detector class) and, for scoring only,
    the names of the world's objects it may mean."""

    spec: dict
    target: str
    then: AfterPick
    candidates: tuple[str, ...]
    problem: str | None = None  # why the robot cannot do it (no detector class for the type)
    #: a bin task's start for the BIN machine (:class:`states.bin_task.BinRecord`)
    bin_task: dict | None = None
    #: a two-stage task's for TWO_STAGE (:class:`states.two_stage_task.TwoStageRecord`)
    two_stage_task: dict | None = None

    @property
    def is_bin(self) -> bool:
        return self.bin_task is not None

    @property
    def is_two_stage(self) -> bool:
        return self.two_stage_task is not None

    def for_machine(self) -> dict:
        if self.bin_task is not None:
            return {"kind": "bin", **self.bin_task}
        if self.two_stage_task is not None:
            return {"kind": "two_stage", **self.two_stage_task}
        return {"target": self.target, "then": self.then}


def robot_map(spec: MissionSpec) -> RobotMap:
    m = spec.map
    waypoints = {
        name: Waypoint(
            name,
            Pose2D(wp.x, wp.y, math.radians(wp.yaw_deg)),
            None if wp.gaze is None else tuple(float(v) for v in wp.gaze),
        )
        for name, wp in m.waypoints.items()
    }
    return RobotMap(waypoints, tuple(m.viewpoints), m.drop_point, m.handover_point)


def box_model(spec: MissionSpec) -> StorageBoxModel | None:
    b = spec.world.storage_box
    if b is None:
        return None
    return StorageBoxModel(tuple(float(v) for v in b.size), b.marker_id, b.marker_side())


def bin_models(spec: MissionSpec) -> dict[str, StorageBoxModel]:
    """The robot's models of the bins (outer size, wall, marker), by name."""
    return {
        b.name: StorageBoxModel(
            tuple(float(v) for v in b.outer_size()), b.marker_id, b.marker_side(), b.wall_m
        )
        for b in spec.world.bins
    }


def fixture_models(spec: MissionSpec) -> dict[str, FixtureModel]:
    """The robot's models of the fixtures (block, holes, the marker on the post), by name."""
    out = {}
    for f in spec.world.fixtures:
        post = post_box(f)
        out[f.name] = FixtureModel(
            f.block_size(), tuple(f.hole_centres()), f.hole_m, f.marker_id, marker_side(f),
            tuple(float(v) for v in marker_centre(f)), post,
        )  # fmt: skip
    return out


def bin_plan(spec: MissionSpec, task) -> TaskPlan:
    """A bin task as the BIN machine gets it: the grid's cells in the map frame (the robot's
    map), and, for scoring only, the names of what fills the bin."""
    place = task.place_at
    grid = place.grid
    cells = tuple((float(x), float(y)) for x, y in grid_cells(grid))
    start = {
        "bin": task.pick_from,
        "stand_at": task.stand_at,
        "place_stand": place.stand_at,
        "cells": cells,
        "grid_yaw": math.radians(grid.yaw_deg),
        "orientation": place.orientation,
        "wanted": task.wanted,
        "order": spec.settings.bin_order,
    }
    fill = tuple(name for bin_name, _, name in fill_names(spec) if bin_name == task.pick_from)
    spec_dict = task.model_dump(exclude_none=True, exclude_unset=True)
    return TaskPlan(spec_dict, "pile", AfterPick.LAY_DOWN, fill, bin_task=start)


def two_stage_plan(spec: MissionSpec, task) -> TaskPlan:
    """A two-stage task as the TWO_STAGE machine gets it: the stands, the release point, the
    returnable box, and what the robot knows of the part (its model, learnt area); for scoring
    only, the names of the bin's parts."""
    two = task.two_stage
    (part,) = {f.type for b in spec.world.bins if b.name == task.pick_from for f in b.fill}
    model = part_model(part)
    start = {
        "bin": task.pick_from,
        "stand_at": task.stand_at,
        "table_stand": two.stand_at,
        "table": two.table,
        "release_at": (float(two.release_at[0]), float(two.release_at[1])),
        "into": two.into or two.fixture,
        "part": part,
        "part_kg": model.mass_kg,
        "part_height_m": model.lying_height_m,
        "single_area_m2": model.single_area_m2,
        "heap_factor": model.heap_factor,
        "wanted": int(task.count),
        "grab_force_n": two.grab_force_n,
        "release_height_m": two.release_height_m,
        "sweep_m": two.sweep_m,
        "fills": "box" if two.fixture is None else "fixture",
        "part_length_m": model.length_m,
        "head_h_m": model.head_h_m,
    }
    fill = tuple(name for bin_name, _, name in fill_names(spec) if bin_name == task.pick_from)
    spec_dict = task.model_dump(exclude_none=True, exclude_unset=True)
    return TaskPlan(spec_dict, part, AfterPick.LAY_DOWN, fill, two_stage_task=start)


def motion_settings(spec: MissionSpec, seed: int) -> Settings:
    return spec.settings.settings(seed)


def task_plans(mission: Mission) -> list[TaskPlan]:
    spec = mission.spec
    objects = list(spec.world.objects)
    names = object_names(spec)  # the simulator's body names
    plans = []
    for task in spec.tasks:
        if task.pick_from is not None:
            plans.append((two_stage_plan if task.two_stage else bin_plan)(spec, task))
            continue
        wanted = task.pick or task.find
        assert wanted is not None
        then = AfterPick(task.then) if task.pick else AfterPick.FIND
        pairs = [(n, o) for n, o in zip(names, objects, strict=True) if wanted in (o.type, n)]
        chosen = [n for n, _ in pairs]
        kinds = {object_type(o.type).detector_class for _, o in pairs}
        label = next(iter(kinds)) if len(kinds) == 1 else None
        problem = None
        if label is None:
            problem = f"{wanted!r} is not an object the detector knows (it finds card, box, coin)"
        spec_dict = task.model_dump(exclude_none=True, exclude_unset=True)
        plans.append(TaskPlan(spec_dict, label or str(wanted), then, tuple(chosen), problem))
    return plans
