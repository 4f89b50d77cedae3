"""A room nobody tuned for, end to end (missions/living_room.yaml): the only viewpoint behind
a coffee table (the drive goes round it), two cards, one out of the first view and one deep
on the table beside a spam can, and the storage box with its marker turned away. Both cards
must end in the box, each task scored on the card it took, nothing else touched."""

from __future__ import annotations

from pathlib import Path

ROOM = Path(__file__).resolve().parents[2] / "missions" / "living_room.yaml"


def test_both_cards_go_into_the_box_round_the_table(mission_report):
    code, report = mission_report(ROOM)
    assert code == 0, [t["failure"] for t in report["tasks"]]
    first, second = report["tasks"]
    for task in (first, second):
        assert task["score"] == dict.fromkeys(
            ("found", "planned", "picked", "stable", "collision", "placed"), 1
        )
        assert task["truth"]["final_location"] == "in_box"
        assert task["place"]["located_by"] == "shape"  # the marker faces away
    assert {first["truth"]["target"], second["truth"]["target"]} == {"card", "card_2"}
    drives = [t for t in report["transitions"] if t["state"].endswith("MOVE_TO_NEXT_VIEWPOINT")]
    assert all(t["outcome"] == "reached" for t in drives)  # no viewpoint was blocked
