"""The TWO_STAGE machine (seeds 000 and 002): shiny parts from a bin into a returnable box,
an exact number of them, through a work table; or bolts, a bolt a hole, into a fixture.

MOVE_TO_TABLE -> SCAN_TABLE (the bare table, the background) -> MOVE_TO_BIN -> GRAB_FROM_BIN
-> MOVE_TO_RELEASE -> RELEASE_ON_TABLE -> SCAN_TABLE (regions and counts) -> PLAN_PICK_PATH ->
PICK_ALONG_PATH -> CHECK_LOAD -> DROP_INTO_BOX -> DELIVERED, and round again until the box
holds what was asked. The error paths: a grab that came up empty grabs again; too few parts on
the table, or none whose counts add up, is another grab; a load heavier than still wanted goes
back onto the table (PUT_BACK) and is counted again; a load of fewer is dropped and the rest
picked after a new scan (the seed's own remedy). A fixture's task (seed 002) goes from the
scan (ROUTE) to FIND_BOLT -> PICK_BOLT -> INSERT_BOLT -> LOOK_AT_FIXTURE -> FILLED instead, a
scan between bolts, a bolt standing on its head pushed over first (TOPPLE_BOLT)
(:mod:`states.fixture_states`); its bare scan is followed by a first look at
the fixture (:mod:`states.fixture_look`). It runs inside the mission's TASK machine
beside TOP and BIN (:mod:`states.top_machine`), wired the same way.
"""

from __future__ import annotations

from states.bin_states import MoveToStand
from states.context import TopContext
from states.fixture_look import LookAtFixture
from states.fixture_states import (
    FindBolt,
    InsertBolt,
    PickBolt,
    SpreadBolts,
    ToppleBolt,
    fixture_filled,
    route_scan,
)
from states.two_stage_baseline import FROM_PILE, PickFromPile
from states.two_stage_states import (
    DropIntoBox,
    FoldedToStand,
    GrabFromBin,
    NearStand,
    PickAlongPath,
    PlanPickPath,
    ReleaseOnTable,
    ScanTable,
    check_load,
    count_return,
    delivered_all,
)
from states.two_stage_task import TWO_STAGE_KEYS
from top_app.engine import CBState, StateMachine

TWO_STAGE_OUTCOMES = ("succeeded", "failed", "aborted")
TWO_STAGE_FIRST_STATE = "MOVE_TO_TABLE"


def build_two_stage_machine(ctx: TopContext) -> StateMachine:
    """The machine; with ``two_stage_pick: from_pile`` (the baseline) GRAB_FROM_BIN picks one
    part from the pile's depth and the work table is never used."""
    sm = StateMachine(TWO_STAGE_OUTCOMES, input_keys=TWO_STAGE_KEYS, output_keys=TWO_STAGE_KEYS,
                      name="TWO_STAGE")  # fmt: skip
    ab = {"aborted": "aborted"}
    settings = getattr(ctx.tools, "settings", None)  # none where only drawn (top graph)
    if getattr(settings, "two_stage_pick", "") == FROM_PILE:
        _single_stage(sm, ctx)
        return sm
    sm.add(
        TWO_STAGE_FIRST_STATE,
        MoveToStand(ctx, "table_stand"),
        {"reached": "SCAN_TABLE", "blocked": "failed", **ab},
    )
    sm.add(
        "SCAN_TABLE",
        ScanTable(ctx),
        {"bare": "ROUTE_BARE", "counted": "ROUTE", "failed": "failed", **ab},
    )
    sm.add("ROUTE_BARE", CBState(route_scan, ["box", "fixture"], ["fills"]),
           {"box": "MOVE_TO_BIN", "fixture": "LOOK_AT_FIXTURE"})  # fmt: skip
    sm.add("ROUTE", CBState(route_scan, ["box", "fixture"], ["fills"]),
           {"box": "PLAN_PICK_PATH", "fixture": "FIND_BOLT"})  # fmt: skip
    _fixture_stage(sm, ctx)
    sm.add(
        "MOVE_TO_BIN",
        FoldedToStand(ctx, "stand_at"),
        {"reached": "GRAB_FROM_BIN", "blocked": "failed", **ab},
    )
    sm.add(
        "GRAB_FROM_BIN",
        GrabFromBin(ctx),
        {"grabbed": "MOVE_TO_RELEASE", "missed": "GRAB_FROM_BIN", "failed": "failed", **ab},
    )
    sm.add(
        "MOVE_TO_RELEASE",
        NearStand(ctx, "table_stand"),
        {"reached": "RELEASE_ON_TABLE", "blocked": "failed", **ab},
    )
    sm.add(
        "RELEASE_ON_TABLE",
        ReleaseOnTable(ctx),
        {"released": "SCAN_TABLE", "failed": "failed", **ab},
    )
    sm.add(
        "PLAN_PICK_PATH",
        PlanPickPath(ctx),
        {"path": "PICK_ALONG_PATH", "more_parts": "MOVE_TO_BIN", "failed": "failed", **ab},
    )
    sm.add(
        "PICK_ALONG_PATH",
        PickAlongPath(ctx),
        {"picked": "CHECK_LOAD", "unreachable": "PLAN_PICK_PATH", "failed": "failed", **ab},
    )
    sm.add(
        "CHECK_LOAD",
        CBState(check_load, ["drop", "put_back", "rescan"], ["held", "wanted", "delivered"]),
        {"drop": "DROP_INTO_BOX", "put_back": "PUT_BACK", "rescan": "SCAN_TABLE"},
    )
    sm.add("PUT_BACK", ReleaseOnTable(ctx), {"released": "COUNT_RETURN", "failed": "failed", **ab})
    sm.add(
        "COUNT_RETURN",
        CBState(count_return, ["ok"], ["returned"], ["returned"]),
        {"ok": "SCAN_TABLE"},
    )
    sm.add(
        "DROP_INTO_BOX",
        DropIntoBox(ctx),
        {"dropped": "DELIVERED", "failed": "failed", **ab},
    )
    sm.add(
        "DELIVERED",
        CBState(delivered_all, ["done", "more", "over"], ["delivered", "wanted"], ["failure"]),
        {"done": "succeeded", "more": "SCAN_TABLE", "over": "failed"},
    )
    return sm


def _fixture_stage(sm: StateMachine, ctx: TopContext) -> None:
    """Seed 002's second stage (:mod:`states.fixture_states`): a bolt at a time off the table
    into the fixture's next free hole; a bolt that found no hole goes back onto the table."""
    ab = {"aborted": "aborted"}
    found = {"bolt": "PICK_BOLT", "spread": "SPREAD", "more_parts": "MOVE_TO_BIN",
             "standing": "TOPPLE_BOLT"}  # fmt: skip
    sm.add("FIND_BOLT", FindBolt(ctx), {**found, "failed": "failed", **ab})
    toppled = {"toppled": "SCAN_TABLE", "unreachable": "FIND_BOLT", "failed": "failed"}
    sm.add("TOPPLE_BOLT", ToppleBolt(ctx), {**toppled, **ab})
    sm.add("SPREAD", SpreadBolts(ctx),
           {"picked": "PUT_BACK", "missed": "SCAN_TABLE", "unreachable": "FIND_BOLT",
            "failed": "failed", **ab})  # fmt: skip
    sm.add(
        "PICK_BOLT",
        PickBolt(ctx),
        {"picked": "INSERT_BOLT", "missed": "SCAN_TABLE", "several": "PUT_BACK",
         "unreachable": "FIND_BOLT", "failed": "failed", **ab},
    )  # fmt: skip
    sm.add("INSERT_BOLT", InsertBolt(ctx),
           {"inserted": "LOOK_AT_FIXTURE", "lost": "LOOK_AT_FIXTURE", "missed_hole": "PUT_BACK",
            "failed": "failed", **ab})  # fmt: skip
    sm.add("LOOK_AT_FIXTURE", LookAtFixture(ctx),
           {"bare": "MOVE_TO_BIN", "checked": "FILLED", "failed": "failed", **ab})  # fmt: skip
    sm.add("FILLED", CBState(fixture_filled, ["done", "more", "full"],
                             ["delivered", "wanted", "holes_open", "holes_covered"],
                             ["failure"]),
           {"done": "succeeded", "more": "SCAN_TABLE", "full": "failed"})  # fmt: skip


def _single_stage(sm: StateMachine, ctx: TopContext) -> None:
    """The baseline's states: the bare scan (where the returnable box is located, the arm
    folded, as in the two-stage task), then to the bin, a pick from the pile, the load
    weighed and dropped into the box, round again; the work table is never used."""
    ab = {"aborted": "aborted"}
    sm.add(TWO_STAGE_FIRST_STATE, MoveToStand(ctx, "table_stand"),
           {"reached": "SCAN_TABLE", "blocked": "failed", **ab})  # fmt: skip
    sm.add("SCAN_TABLE", ScanTable(ctx),
           {"bare": "MOVE_TO_BIN", "counted": "MOVE_TO_BIN", "failed": "failed", **ab})  # fmt: skip
    sm.add("MOVE_TO_BIN", FoldedToStand(ctx, "stand_at"),
           {"reached": "GRAB_FROM_BIN", "blocked": "failed", **ab})  # fmt: skip
    picked = {"picked": "MOVE_TO_BOX", "missed": "GRAB_FROM_BIN", "failed": "failed"}
    sm.add("GRAB_FROM_BIN", PickFromPile(ctx), {**picked, **ab})
    sm.add("MOVE_TO_BOX", NearStand(ctx, "table_stand"),
           {"reached": "DROP_INTO_BOX", "blocked": "failed", **ab})  # fmt: skip
    sm.add("DROP_INTO_BOX", DropIntoBox(ctx), {"dropped": "DELIVERED", "failed": "failed", **ab})
    sm.add(
        "DELIVERED",
        CBState(delivered_all, ["done", "more", "over"], ["delivered", "wanted"], ["failure"]),
        {"done": "succeeded", "more": "MOVE_TO_BIN", "over": "failed"},
    )


__all__ = ["TWO_STAGE_FIRST_STATE", "TWO_STAGE_OUTCOMES", "build_two_stage_machine"]
