"""The workers' outcome words, as enums: what a motion, a move, a pick, a lay-down or a
handover came to.

They are ``StrEnum``s, so each value is the word the reports always showed (a summary's JSON
does not change) and a member equals its word: a result-like object that carries the plain
word (a scripted test worker's) is read the same way. The states branch on these members,
never on a word's spelling. A worker that passes a failed motion on as its own outcome
(:func:`passed_on`) has every word a motion can end with.
"""

from __future__ import annotations

from enum import StrEnum
from typing import TypeVar

from top_app.robot.types import MotionStatus


class MotionOutcome(StrEnum):
    """How one planned or straight motion went (:class:`actions.motion.Motion`)."""

    SUCCEEDED = "succeeded"
    COLLISION = "collision"  # touched, or stopped for something in the way
    ABORTED = "aborted"  # a controller fault
    CANCELED = "canceled"  # preempted
    STOPPED = "stopped"  # the caller's own monitor stopped it (a seal, a touch)
    NO_PLAN = "no_plan"  # nothing moved: the planner's reason says why

    @staticmethod
    def of(status: MotionStatus) -> MotionOutcome:
        """The robot's motion status in the workers' words."""
        return _OF_STATUS[status]


_OF_STATUS = {
    MotionStatus.SUCCEEDED: MotionOutcome.SUCCEEDED,
    MotionStatus.COLLISION: MotionOutcome.COLLISION,
    MotionStatus.CONTROLLER_FAILURE: MotionOutcome.ABORTED,
    MotionStatus.CANCELED: MotionOutcome.CANCELED,
    MotionStatus.STOPPED: MotionOutcome.STOPPED,
}


class MoveOutcome(StrEnum):
    """A fold, a gaze or a drive (:class:`actions.neutral.MoveResult`): a motion's outcome, or
    ``blocked`` (a drive's way or goal is occupied in the planning scene)."""

    SUCCEEDED = "succeeded"
    COLLISION = "collision"
    ABORTED = "aborted"
    CANCELED = "canceled"
    STOPPED = "stopped"
    NO_PLAN = "no_plan"
    BLOCKED = "blocked"


class PickOutcome(StrEnum):
    """The pick (:class:`actions.pick.PickResult`)."""

    PICKED = "picked"  # the motion completed; the seal is Check_Pick's to judge
    NO_PLAN = "no_plan"  # no grasp had a plan
    NOT_THERE = "not_there"  # the hand camera saw no such object under the hover
    SLID = "slid"  # the bin pick slid its object towards the bin's middle and let it go
    COLLISION = "collision"
    ABORTED = "aborted"


class LayDownOutcome(StrEnum):
    """The lay-down (:class:`actions.lay_down.LayDownResult`)."""

    PLACED = "placed"
    NOTHING_HELD = "nothing_held"  # the pressure sensor read false before it began
    BOX_NOT_FOUND = "box_not_found"  # neither the marker nor the box's shape was seen
    NO_PLAN = "no_plan"
    STILL_ATTACHED = "still_attached"  # the object stayed on the cup
    COLLISION = "collision"
    ABORTED = "aborted"


class BinLookOutcome(StrEnum):
    """The look into a bin (:class:`actions.bin_look.BinLookResult`)."""

    SEEN = "seen"  # the bin located and something on its floor to pick
    EMPTY = "empty"  # the bin located and nothing above its floor
    BIN_NOT_FOUND = "bin_not_found"  # neither its marker nor its shape was seen


class PlaceOutcome(StrEnum):
    """Putting the held object down on a table (:class:`actions.place.PlaceResult`)."""

    PLACED = "placed"
    NOTHING_HELD = "nothing_held"
    NO_TABLE = "no_table"  # no table top seen under the cell
    NO_PLAN = "no_plan"
    STILL_ATTACHED = "still_attached"  # the residual vacuum held on past the wait
    COLLISION = "collision"
    ABORTED = "aborted"


class HandoverOutcome(StrEnum):
    """The handover (:class:`actions.handover.HandoverResult`): its own words, or the failed
    motion's, passed on."""

    HANDED_OVER = "handed_over"
    NOTHING_HELD = "nothing_held"  # the pressure sensor read false before it began
    TIMEOUT = "timeout"  # nobody took it (still holding)
    NO_PLAN = "no_plan"
    COLLISION = "collision"
    ABORTED = "aborted"
    CANCELED = "canceled"
    STOPPED = "stopped"


Passed = TypeVar("Passed", MoveOutcome, HandoverOutcome)


def passed_on(kind: type[Passed], motion: MotionOutcome) -> Passed:
    """A motion's outcome as a worker's own (the same word in the worker's enum)."""
    return kind(motion.value)
