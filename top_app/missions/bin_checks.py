"""The checks of a bin task (``{pick_from, stand_at, count, place_at}``) and its grid's cells,
which the robot is given in the map frame (:func:`grid_cells`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from top_app.missions.errors import MissionError
from top_app.missions.schema import GridSpec, MissionSpec, TaskSpec

#: a grid cell's centre keeps this far inside its table's top (a card is 86 mm long)
CELL_INSIDE_M = 0.05


def check_bin_task(spec: MissionSpec, task: TaskSpec, key: str, path: Path) -> None:
    """The bin, both waypoints and the table exist, the count fits the grid, and every cell
    of the grid lies on the table's top (``CELL_INSIDE_M`` in from its edges); a two-stage
    task's own checks where it is one."""
    if task.two_stage is not None:
        from top_app.missions.two_stage_checks import check_two_stage_task

        check_two_stage_task(spec, task, key, path)
        return
    bins = {b.name for b in spec.world.bins}
    if task.pick_from not in bins:
        raise MissionError(
            path,
            f"no bin {task.pick_from!r} in the world (bins: {', '.join(sorted(bins)) or 'none'})",
            f"{key}.pick_from",
        )
    place = task.place_at
    for wkey, name in (
        (f"{key}.stand_at", task.stand_at),
        (f"{key}.place_at.stand_at", place.stand_at),
    ):
        if name not in spec.map.waypoints:
            raise MissionError(
                path,
                f"unknown waypoint {name!r} (waypoints: {', '.join(sorted(spec.map.waypoints))})",
                wkey,
            )
    tables = {t.name: t for t in spec.world.tables}
    table = tables.get(place.table)
    if table is None:
        raise MissionError(
            path,
            f"no table {place.table!r} (tables: {', '.join(sorted(tables)) or 'none'})",
            f"{key}.place_at.table",
        )
    grid = place.grid
    if task.wanted is not None and task.wanted > grid.capacity:
        raise MissionError(
            path,
            f"count {task.wanted} does not fit the grid's {grid.columns} x {grid.rows} cells",
            f"{key}.count",
        )
    yaw = math.radians(table.yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    half = np.array(table.size[:2]) / 2 - CELL_INSIDE_M
    for k, cell in enumerate(grid_cells(grid)):
        d = cell - np.array([table.x, table.y])
        local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
        if (np.abs(local) > half).any():
            raise MissionError(
                path,
                f"grid cell {k} at [{cell[0]:.3f}, {cell[1]:.3f}] is not on {place.table!r}'s top "
                f"(more than {CELL_INSIDE_M} m inside its edges)",
                f"{key}.place_at.grid",
            )


def grid_cells(grid: GridSpec) -> np.ndarray:
    """(rows x columns, 2) map-frame centres of a :class:`GridSpec`'s cells, row by row."""
    yaw = math.radians(grid.yaw_deg)
    along = np.array([math.cos(yaw), math.sin(yaw)])
    left = np.array([-along[1], along[0]])
    origin = np.array(grid.origin, float)
    return np.array(
        [
            origin + grid.spacing_m * (col * along + row * left)
            for row in range(grid.rows)
            for col in range(grid.columns)
        ]
    )
