"""One task's userdata: the keys the TOP states read and write, their start values, and the
record a finished task files for the report.

Each state declares the keys it reads and writes (``input_keys``/``output_keys``), the TOP
machine declares which it needs on entry, and ``validate()`` checks before anything runs that
every key a state reads is written on every path that reaches it. Values are immutable (tuples,
frozen results) and a state writes a new value rather than changing one in place, so the
engine's check of input-only keys catches a state that changes what it may only read.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import StrEnum
from typing import Any

from actions.find import FindResult, ObjectEstimate
from actions.pick import PickResult
from top_app.robot.types import AfterPick, Pose2D

Point = tuple[float, float, float]
#: a base pose a pick or a find suggested, with the map point to look at from there
Standpoint = tuple[Pose2D, Point]


class Miss(StrEnum):
    """Why a pick that was made did not hold an object: what the ending after the last find
    again says (a grasp that lost its seal, or a close look that found nothing there)."""

    NO_SEAL = "no_seal"
    NOT_THERE = "not_there"


@dataclass(frozen=True)
class TaskRecord:
    """One task's userdata, as a record: what it starts with (:meth:`start`) and what a
    finished task files for the report and the scoring (:meth:`of`)."""

    target: str  # the detector class to find: card, box or coin
    then: AfterPick
    # -- written during the task
    find: FindResult | None = None  # the last find: the estimate, its frame, the detection
    pick: PickResult | None = None  # the last pick's result
    place: dict[str, Any] | None = None  # how the lay-down or the handover went
    # -- the counters, lists and sums, at their start values
    failure: str | None = None  # why the task is failing, if it is (the last state's word)
    next_viewpoint: int = 0  # index into the map's viewpoints
    last_viewpoint: str | None = None  # where the object was last found from
    blocked: int = 0  # viewpoint moves that failed
    pick_retries: int = 0  # picks again after a collision stop or a controller fault
    find_again: int = 0  # returns to the viewpoint after a pick that did not hold
    ruled_out: tuple[Point, ...] = ()  # places the hand camera's close look found empty
    misses: tuple[Miss, ...] = ()  # a Miss per find again
    standpoints: tuple[Standpoint, ...] = ()  # to try before the map's next viewpoint
    standpoints_tried: int = 0
    #: the object a pick had no plan for, where it was seen: a find from the standpoint the
    #: pick suggested that does not see it again takes it from there (it did not move)
    known: ObjectEstimate | None = None
    planning_wall_s: float = 0.0
    detection_wall_s: float = 0.0

    @classmethod
    def start(cls, target: str, then: str) -> dict[str, Any]:
        """The userdata one task starts from: the task and every counter, list and sum at its
        start value (the TASK machine's PREPARE writes it; the menu keeps one)."""
        task = cls(target, AfterPick(then))
        return {f.name: getattr(task, f.name) for f in fields(cls) if f.name not in RESULTS}

    @classmethod
    def of(cls, ud: Any) -> TaskRecord:
        """The record of userdata ``ud`` (a view may lack what no state wrote, e.g. ``pick``)."""
        return cls(**{f.name: ud.get(f.name, f.default) for f in fields(cls)})


#: what the states write during a task (absent at its start)
RESULTS = ("find", "pick", "place")
#: every key of a task's userdata
TASK_KEYS = tuple(f.name for f in fields(TaskRecord))
#: the keys a task starts with: the TOP machine's input keys
START_KEYS = tuple(k for k in TASK_KEYS if k not in RESULTS)
