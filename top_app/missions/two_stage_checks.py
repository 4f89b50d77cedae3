"""The checks of a two-stage task (``{pick_from, stand_at, count, two_stage: {...}}``): the
bins, the waypoints and the work table exist, the hand carries the magnet, the bin holds one
kind of steel part, and the release point lies on the table's top."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from top_app.missions.errors import MissionError
from top_app.missions.schema import MissionSpec, TaskSpec
from top_app.sim.object_catalog import object_type

#: the release point keeps this far inside its table's top (a sweep spreads parts 10 cm)
RELEASE_INSIDE_M = 0.1


def check_two_stage_task(spec: MissionSpec, task: TaskSpec, key: str, path: Path) -> None:
    two = task.two_stage
    assert two is not None
    bins = {b.name: b for b in spec.world.bins}
    names = ", ".join(sorted(bins)) or "none"
    targets = [] if two.into is None else [(f"{key}.two_stage.into", two.into)]
    for bkey, name in ((f"{key}.pick_from", task.pick_from), *targets):
        if name not in bins:
            raise MissionError(path, f"no bin {name!r} in the world (bins: {names})", bkey)
    if two.into == task.pick_from:
        raise MissionError(path, "the returnable box must be another bin", f"{key}.two_stage.into")
    for wkey, name in ((f"{key}.stand_at", task.stand_at),
                       (f"{key}.two_stage.stand_at", two.stand_at)):  # fmt: skip
        if name not in spec.map.waypoints:
            waypoints = ", ".join(sorted(spec.map.waypoints))
            raise MissionError(path, f"unknown waypoint {name!r} (waypoints: {waypoints})", wkey)
    if spec.tool != "magnet":
        raise MissionError(path, f"a two-stage task needs tool: magnet, not {spec.tool!r}", "tool")
    types = {f.type for f in bins[task.pick_from].fill}
    if len(types) != 1:
        raise MissionError(
            path, f"the bin holds {sorted(types) or 'nothing'}: one kind of part, for the count",
            f"{key}.pick_from",
        )  # fmt: skip
    (part,) = types
    if object_type(part).magnet_share <= 0.0:
        raise MissionError(path, f"{part!r} is not steel: the magnet holds nothing of it",
                           f"{key}.pick_from")  # fmt: skip
    if two.fixture is not None:
        _check_fixture_target(spec, task, part, key, path)
    held = sum(f.count for f in bins[task.pick_from].fill)
    if isinstance(task.count, int) and task.count > held:
        raise MissionError(path, f"count {task.count}: the bin holds {held}", f"{key}.count")
    tables = {t.name: t for t in spec.world.tables}
    table = tables.get(two.table)
    if table is None:
        raise MissionError(path, f"no table {two.table!r} (tables: {', '.join(sorted(tables))})",
                           f"{key}.two_stage.table")  # fmt: skip
    yaw = math.radians(table.yaw_deg)
    d = np.array(two.release_at, float) - np.array([table.x, table.y])
    local = np.array([math.cos(yaw) * d[0] + math.sin(yaw) * d[1],
                      -math.sin(yaw) * d[0] + math.cos(yaw) * d[1]])  # fmt: skip
    if (np.abs(local) > np.array(table.size[:2]) / 2 - RELEASE_INSIDE_M).any():
        raise MissionError(
            path,
            f"release_at {list(two.release_at)} is not on {two.table!r}'s top (more than "
            f"{RELEASE_INSIDE_M} m inside its edges)",
            f"{key}.two_stage.release_at",
        )


def _check_fixture_target(spec: MissionSpec, task: TaskSpec, part: str, key: str, path: Path):
    """Seed 002's target: a fixture of the world, on the work table, as many holes as the
    count, and parts that hang from the magnet by a head (bolts) to go into them."""
    two = task.two_stage
    assert two is not None and two.fixture is not None
    fixtures = {f.name: f for f in spec.world.fixtures}
    fkey = f"{key}.two_stage.fixture"
    fixture = fixtures.get(two.fixture)
    if fixture is None:
        known = ", ".join(sorted(fixtures)) or "none"
        raise MissionError(path, f"no fixture {two.fixture!r} in the world (fixtures: {known})",
                           fkey)  # fmt: skip
    if object_type(part).hang_top_m is None:
        raise MissionError(path, f"{part!r} has no head to hang from the magnet by: a fixture "
                                 "takes bolts", f"{key}.pick_from")  # fmt: skip
    holes = fixture.holes[0] * fixture.holes[1]
    if isinstance(task.count, int) and task.count > holes:
        raise MissionError(path, f"count {task.count}: the fixture has {holes} holes",
                           f"{key}.count")  # fmt: skip
