"""One two-stage task's userdata (seed 000): the keys the TWO_STAGE states read and write,
their start values, and the record a finished task files for the report.

A two-stage task is rounds of a blind grab from the bin released onto the work table, a scan
and a count of what lies there, and paths of the magnet through regions whose counts add up to
what is still wanted, each load dropped into the returnable box, until the box holds the
number asked for (by the wrist's weighing) or the bounds are spent. Like the BIN task's, the
values are immutable and the machine's ``validate()`` checks the wiring before it runs.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any


@dataclass(frozen=True)
class TwoStageRecord:
    bin: str  # the bin of parts (its model is the robot's: TopContext.bins)
    stand_at: str  # the waypoint the robot grabs from
    table_stand: str  # the waypoint it releases, scans, picks and drops from
    table: str  # the work table's name
    release_at: tuple[float, float]  # map x, y on the work table
    into: str  # the returnable box (a bin the robot knows)
    part: str  # the parts' type: its mass, height and single-part area the robot knows
    part_kg: float
    part_height_m: float
    single_area_m2: float  # the learnt single-part area (models/two_stage/)
    wanted: int
    grab_force_n: float
    release_height_m: float
    sweep_m: float
    #: what ``into`` is: a returnable box (seed 000) or a fixture a bolt a hole (seed 002)
    fills: str = "box"
    part_length_m: float = 0.0  # a bolt's, head's top to tip: how high it hangs
    heap_factor: float = 1.0  # a several-part region's area per part over the single area
    head_h_m: float = 0.0  # its head's height: the face's over the block when seated
    # -- written during the task
    bare_q: tuple[float, ...] | None = None  # the scan pose, from the first scan
    table_z: float | None = None  # the work table's top, as the head saw it at the first scan
    bare_rgb: Any = None  # the bare table's picture (the background)
    bare_frame: Any = None  # its camera frame (a fixture's task looks closer at bolts)
    empty_force: tuple[float, float, float] | None = None  # the empty hand's, face down
    grabs: int = 0
    missed_grabs: int = 0  # grabs in a row that came up with nothing
    grabbed: tuple[int, ...] = ()  # parts each grab came up with (by weight)
    released: tuple[int, ...] = ()  # parts each release left on the table (by weight)
    scans: tuple[dict, ...] = ()  # each scan's regions, their estimated counts
    on_table: int = 0  # the last scan's estimated parts on the table
    regions: tuple[dict, ...] = ()  # the last scan's regions (centre, area, count)
    path: dict | None = None  # the last path planned
    paths: int = 0
    #: a lone part's force, once a lone pick came up empty (None: the part model's first
    #: guess, ``single_force``): doubled after each such pick, up to the grab's force
    single_force_n: float | None = None
    #: regions' centres the magnet's path found no plan to (map x, y): left out of paths
    unreachable: tuple[tuple[float, float], ...] = ()
    held: int = 0  # parts on the magnet now (by weight)
    delivered: int = 0  # parts dropped into the box (by weight)
    returned: int = 0  # loads put back onto the table (more on the magnet than wanted)
    failure: str | None = None
    # -- a fixture's task (seed 002)
    bolts: tuple[dict, ...] = ()  # the last scan's single bolts (head, yaw), as found
    not_one_bolt: int = 0  # the last scan's regions that were not one bolt
    bolt: dict | None = None  # the bolt being picked
    picks: int = 0  # single-bolt picks off the table
    grasped: int = 0  # of them, those that came up with exactly one (by weight)
    spreads: int = 0  # regions of bolts lying together taken up and swept off again
    missed_at: tuple[tuple[float, float], ...] = ()  # where single-bolt picks came up empty
    standing: tuple[dict, ...] = ()  # the last scan's bolts standing on their heads
    topples: int = 0  # standing bolts pushed over
    toppled_at: tuple[tuple[float, float], ...] = ()  # where they stood
    fixture_q: tuple[float, ...] | None = None  # where the fixture's looks are taken from
    fixture_rgb: Any = None  # the bare fixture's picture (the first look)
    holes_unseen: tuple[int, ...] = ()  # holes the first look did not see open: never used
    holes_done: tuple[int, ...] = ()  # the holes the last look saw a seated bolt in
    holes_open: tuple[int, ...] = ()  # the holes the last look saw open
    holes_covered: tuple[int, ...] = ()  # the holes something else covers, as last seen
    inserts: tuple[dict, ...] = ()  # each insertion: its hole, seated, descents, released
    planning_wall_s: float = 0.0

    @property
    def still_wanted(self) -> int:
        return self.wanted - self.delivered

    @classmethod
    def start(cls, task: dict[str, Any]) -> dict[str, Any]:
        record = cls(**{k: task[k] for k in TASK_FIELDS if k in task or k not in TASK_DEFAULTS})
        return {f.name: getattr(record, f.name) for f in fields(cls)}

    @classmethod
    def of(cls, ud: Any) -> TwoStageRecord:
        return cls(**{f.name: ud.get(f.name, f.default) for f in fields(cls)})

    def summary(self) -> dict[str, Any]:
        return {
            "bin": self.bin,
            "into": self.into,
            "wanted": self.wanted,
            "delivered": self.delivered,
            "grabs": self.grabs,
            "grabbed": list(self.grabbed),
            "released": list(self.released),
            "scans": list(self.scans),
            "paths": self.paths,
            "returned": self.returned,
            "last_path": self.path,
            **(
                {"picks": self.picks, "grasped": self.grasped, "spreads": self.spreads,
                 "topples": self.topples,
                 "holes": list(self.holes_done), "holes_covered": list(self.holes_covered),
                 "inserts": list(self.inserts)}
                if self.fills == "fixture" else {}
            ),
        }  # fmt: skip


TWO_STAGE_KEYS = tuple(f.name for f in fields(TwoStageRecord))
#: what a two-stage task is given (its plan's ``for_machine``): the fields before the first
#: one its states write
TASK_FIELDS = TWO_STAGE_KEYS[: TWO_STAGE_KEYS.index("bare_q")]
#: the fields a task may leave out: a box's task the fixture's, any task the heap factor (a
#: part model learnt without it counts heaps as the single area does)
TASK_DEFAULTS = ("fills", "part_length_m", "head_h_m", "heap_factor")
