"""The BIN machine (seeds 001 and 003): the pile's objects one by one into a grid on a table.

MOVE_TO_BIN -> LOOK_INTO_BIN -> PICK_FROM_BIN -> CHECK_BIN_PICK -> GO_TO_NEUTRAL ->
MOVE_TO_PLACE -> PLACE_ON_TABLE -> NEXT_OBJECT, and round again until the count is met, the
grid is full or the bin is empty. The error paths: a pick point with no plan gives way to the
next of the same look, and where none of a look's points has a plan from near the stand but
one has from farther (the bench's far side), STEP_ROUND drives there and looks again; an
object the cup can seal only off its centre (or whose top the near wall's shadow cut) is slid
towards the bin's middle, and one standing on a narrow top whose pick missed is tipped over
about its foot, let go and looked at again (``Bounds.bin_slides`` in a row); a stop, a lost
seal, a fold with no plan (the object put back into the bin), an object lost on the way
to the table or a look's points all tried lead to a new look (the pile may have moved), which
tries the objects of those misses last; ``Bounds.bin_misses`` such misses in a row end the
task. It runs inside the mission's TASK machine beside TOP (:mod:`states.top_machine`), wired
the same way.
"""

from __future__ import annotations

from states.bin_states import (
    CheckBinPick,
    FoldHolding,
    LookIntoBin,
    MoveToStand,
    PickFromBin,
    PlaceOnTable,
    StepRound,
    empty_bin,
    more_to_do,
)
from states.bin_task import BIN_KEYS, BIN_START_KEYS
from states.context import TopContext
from top_app.engine import CBState, StateMachine

BIN_OUTCOMES = ("succeeded", "failed", "aborted")
BIN_FIRST_STATE = "MOVE_TO_BIN"


def build_bin_machine(ctx: TopContext) -> StateMachine:
    sm = StateMachine(BIN_OUTCOMES, input_keys=BIN_START_KEYS, output_keys=BIN_KEYS, name="BIN")
    ab = {"aborted": "aborted"}
    to_bin = MoveToStand(ctx, "stand_at")
    sm.add(BIN_FIRST_STATE, to_bin, {"reached": "LOOK_INTO_BIN", "blocked": "failed", **ab})
    sm.add(
        "LOOK_INTO_BIN",
        LookIntoBin(ctx),
        {"seen": "PICK_FROM_BIN", "empty": "BIN_EMPTY", "failed": "failed", **ab},
    )
    sm.add(
        "BIN_EMPTY",
        CBState(empty_bin, ["done", "short"], ["wanted", "placed"], ["failure"]),
        {"done": "succeeded", "short": "failed"},
    )
    sm.add(
        "PICK_FROM_BIN",
        PickFromBin(ctx),
        {
            "picked": "CHECK_BIN_PICK",
            "next": "PICK_FROM_BIN",
            "step_round": "STEP_ROUND",
            "slid": "LOOK_INTO_BIN",
            "look_again": "LOOK_INTO_BIN",
            "failed": "failed",
            **ab,
        },
    )
    sm.add(
        "STEP_ROUND",
        StepRound(ctx),
        {"reached": "LOOK_INTO_BIN", "blocked": "LOOK_INTO_BIN", **ab},
    )
    sm.add(
        "CHECK_BIN_PICK",
        CheckBinPick(ctx),
        {"holding": "GO_TO_NEUTRAL", "lost": "LOOK_INTO_BIN", "failed": "failed", **ab},
    )
    sm.add(
        "GO_TO_NEUTRAL",
        FoldHolding(ctx),
        {"done": "MOVE_TO_PLACE", "dropped": "LOOK_INTO_BIN", "failed": "failed", **ab},
    )
    sm.add(
        "MOVE_TO_PLACE",
        MoveToStand(ctx, "place_stand"),
        {"reached": "PLACE_ON_TABLE", "blocked": "failed", **ab},
    )
    sm.add(
        "PLACE_ON_TABLE",
        PlaceOnTable(ctx),
        {"placed": "NEXT_OBJECT", "dropped": BIN_FIRST_STATE, "failed": "failed", **ab},
    )
    sm.add(
        "NEXT_OBJECT",
        CBState(more_to_do, ["more", "done"], ["wanted", "placed", "cells", "next_cell"]),
        {"more": BIN_FIRST_STATE, "done": "succeeded"},
    )
    return sm
