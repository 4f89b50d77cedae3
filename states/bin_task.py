"""One bin task's userdata: the keys the BIN states read and write, their start values, and
the record a finished bin task files for the report.

A bin task is many picks: the pile's objects one by one into the cells of a grid until the
count is met, the grid is full or the bin is empty (seeds 001 and 003). Like the TOP task's
(:mod:`states.task`), the values are immutable and each state declares what it reads and
writes, so the machine's ``validate()`` checks the wiring before anything runs.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

from actions.bin_look import BinLookResult
from actions.bin_pick import BinPickResult

Cell = tuple[float, float]


@dataclass(frozen=True)
class BinRecord:
    bin: str  # the bin's name (its model is the robot's: TopContext.bins)
    stand_at: str  # the waypoint the robot sees into the bin from
    place_stand: str  # the waypoint it puts objects down from
    cells: tuple[Cell, ...]  # the grid's cells, map frame, in the order they are filled
    grid_yaw: float  # the grid's columns, map yaw
    orientation: str  # required | free
    wanted: int | None  # how many to place (None: all the bin has, as the grid has room)
    order: str = "highest_first"  # the look's order of the pile's objects
    # -- written during the task
    look: BinLookResult | None = None  # the last look into the bin
    pick: BinPickResult | None = None  # the last pick
    held_turn: float | None = None  # the held object's major axis from the hand's long side
    held_class: str | None = None  # the detector's class of the region it was picked from
    held_at: tuple[float, float, float] | None = None  # the picked object's top centre, map
    held_point: tuple[float, float, float] | None = None  # the last pick's point, map
    failure: str | None = None
    tried: int = 0  # candidates of the last look tried so far
    looks: int = 0
    picks: int = 0
    missed: int = 0  # picks in a row that did not hold or had no plan
    dropped: int = 0  # objects the seal let go of in the fold (back into the bin or not)
    slides: int = 0  # objects slid towards the bin's middle since the last one was placed
    #: the objects (their tops' centres, map frame) of the picks that missed: a new look
    #: tries every other object before these again
    avoid: tuple[tuple[float, float, float], ...] = ()
    #: the points (map frame) of the picks that missed: an object's other points are tried
    #: before these (a pick point between two touching workpieces, one region to the look,
    #: touched and sealed nothing three times in a row: fresh seed 83's random bin_d try 1)
    missed_points: tuple[tuple[float, float, float], ...] = ()
    #: a base pose (x, y, yaw) beyond the pick's reach from the stand from which the last
    #: look's points are reached (the bench's far side): where STEP_ROUND drives
    far_stand: tuple[float, float, float] | None = None
    placed: tuple[dict, ...] = ()  # per object put down: its cell, the yaw, how it went
    next_cell: int = 0  # the first cell not yet filled nor passed over
    planning_wall_s: float = 0.0

    @classmethod
    def start(cls, task: dict[str, Any]) -> dict[str, Any]:
        record = cls(**{k: task[k] for k in TASK_FIELDS})
        return {f.name: getattr(record, f.name) for f in fields(cls) if f.name not in RESULTS}

    @classmethod
    def of(cls, ud: Any) -> BinRecord:
        return cls(**{f.name: ud.get(f.name, f.default) for f in fields(cls)})

    def summary(self) -> dict[str, Any]:
        return {
            "bin": self.bin,
            "looks": self.looks,
            "picks": self.picks,
            "placed": len(self.placed),
            "dropped": self.dropped,
            "wanted": self.wanted,
            "cells": len(self.cells),
            "last_look": None if self.look is None else self.look.summary(),
            "placements": list(self.placed),
        }


#: what a bin task is given (its plan's ``for_machine``)
TASK_FIELDS = (
    "bin", "stand_at", "place_stand", "cells", "grid_yaw", "orientation", "wanted", "order",
)  # fmt: skip
RESULTS = ("look", "pick")
BIN_KEYS = tuple(f.name for f in fields(BinRecord))
BIN_START_KEYS = tuple(k for k in BIN_KEYS if k not in RESULTS)
