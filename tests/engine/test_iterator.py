"""Iterator: run one body per item of a userdata list, with loop and break outcomes."""

from __future__ import annotations

import threading

import pytest

from top_app.engine import EventLog, Iterator, StateMachine, UserData, ValidationError

from .helpers import BLOCK, Background, LoggedMachine, Scripted, wait_for


def picker(log: list[str], script=("next",), **kwargs) -> Scripted:
    """A body that records the item (and index) it was given."""

    def record(s, ud):
        seen = f"{s.label}.item={ud.card}"
        if "i" in ud:
            seen += f"@{ud.i}"
        s.log.append(seen)

    return Scripted(
        log,
        script,
        outcomes=["next", "found", "failed"],
        input_keys=["card", "i"],
        do=record,
        **kwargs,
    )


def iterate(body, **kwargs) -> Iterator:
    defaults = dict(
        items_key="cards",
        item_key="card",
        outcomes=["all_done", "found", "failed"],
        exhausted_outcome="all_done",
        loop_outcomes=["next"],
        break_outcomes={"found": "found", "failed": "failed"},
        index_key="i",
        name="EACH",
    )
    defaults.update(kwargs)
    return Iterator(body, **defaults)


def machine(it: Iterator) -> StateMachine:
    top = StateMachine(["succeeded", "found", "failed"], name="TOP", input_keys=["cards"])
    top.add("EACH", it, {"all_done": "succeeded", "found": "found", "failed": "failed"})
    return top


def test_runs_the_body_once_per_item_in_order_then_exhausted():
    """Each item (and its index) is given to the body; after the last, exhausted_outcome."""
    log: list[str] = []
    top = machine(iterate(picker(log)))
    assert top.execute(UserData(cards=["ace", "king", "queen"])) == "succeeded"
    assert log == [
        "BODY.enter",
        "BODY.execute",
        "BODY.item=ace@0",
        "BODY.exit=next",
        "BODY.enter",
        "BODY.execute",
        "BODY.item=king@1",
        "BODY.exit=next",
        "BODY.enter",
        "BODY.execute",
        "BODY.item=queen@2",
        "BODY.exit=next",
    ]


def test_empty_list_gives_exhausted_without_entering_the_body():
    """No items: the body never runs and the iterator returns exhausted_outcome."""
    log: list[str] = []
    assert machine(iterate(picker(log))).execute(UserData(cards=[])) == "succeeded"
    assert log == []


def test_break_outcome_ends_the_iteration_with_the_mapped_outcome():
    """A body outcome in break_outcomes stops at that item and maps to the iterator's outcome."""
    log: list[str] = []
    events = EventLog()
    top = machine(iterate(picker(log, script=["next", "found"])))
    top.add_transition_hook(events)
    assert top.execute(UserData(cards=["ace", "king", "queen"])) == "found"
    assert [e for e in log if ".item=" in e] == ["BODY.item=ace@0", "BODY.item=king@1"]
    assert events.transitions() == [
        ("TOP/EACH/BODY", "next", "BODY"),
        ("TOP/EACH/BODY", "found", "found"),
        ("TOP/EACH", "found", "found"),
    ]


def test_items_key_is_an_input_key_and_index_key_is_optional():
    """items_key is an input of the iterator by construction; the index exists only if asked for."""
    reads_index = Scripted([], ["next"], input_keys=["card", "i"])
    it = iterate(reads_index, index_key=None, outcomes=["all_done"], break_outcomes={})
    assert it.input_keys == ("cards",)
    [p] = it.problems()
    assert (p.kind, p.path) == ("unwritten_input", "EACH/BODY") and "'i'" in p.message
    with_index = iterate(
        Scripted([], ["next"], input_keys=["card", "i"]),
        index_key="i",
        outcomes=["all_done"],
        break_outcomes={},
    )
    assert with_index.problems() == []


def test_body_can_be_a_nested_machine_with_remapping():
    """A StateMachine body reads the item through a remapping and writes a result per item."""
    log: list[str] = []

    def grab(s, ud):
        ud.last = f"picked {ud.target}"

    body = StateMachine(["next"], name="PICK", input_keys=["target"], output_keys=["last"])
    body.add(
        "GRAB",
        Scripted(log, input_keys=["target"], output_keys=["last"], do=grab),
        {"done": "next"},
    )
    it = Iterator(
        body,
        items_key="cards",
        item_key="card",
        outcomes=["all_done"],
        exhausted_outcome="all_done",
        loop_outcomes=["next"],
        remapping={"target": "card"},
        output_keys=["last"],
        name="EACH",
    )
    top = StateMachine(["succeeded"], name="TOP", input_keys=["cards"], output_keys=["last"])
    top.add("EACH", it, {"all_done": "succeeded"})
    ud = UserData(cards=["ace", "king"])
    assert top.execute(ud) == "succeeded"
    assert ud.last == "picked king"
    assert log.count("GRAB.exit=done") == 2
    assert body.path == "TOP/EACH/BODY"


def test_preempt_during_an_iteration_stops_it_and_skips_the_remaining_items():
    """A preempted body makes the iterator (and its parent) return preempted at once."""
    log: list[str] = []
    second = threading.Event()
    body = Scripted(
        log,
        ["next", BLOCK],
        outcomes=["next"],
        do=lambda s, ud: second.set() if s.entries == 2 else None,
    )
    it = Iterator(
        body,
        items_key="cards",
        item_key="card",
        outcomes=["all_done"],
        exhausted_outcome="all_done",
        loop_outcomes=["next"],
        name="EACH",
    )
    top = LoggedMachine(log, ["succeeded"], name="TOP", input_keys=["cards"])
    top.add("EACH", it, {"all_done": "succeeded"})
    run = Background(top, UserData(cards=["a", "b", "c", "d"]))
    wait_for(second, "the body's second entry")
    top.request_preempt()
    assert run.result() == "preempted"
    assert log.count("BODY.enter") == 2
    assert log[-2:] == ["BODY.exit=preempted", "TOP.exit=preempted"]


def test_iterator_validation_problems():
    """A body outcome that neither loops nor breaks, and a read of an unknown key, are reported."""
    body = Scripted([], outcomes=["next", "weird"], input_keys=["card", "pose"])
    it = Iterator(
        body,
        items_key="cards",
        item_key="card",
        outcomes=["all_done", "stopped"],
        exhausted_outcome="all_done",
        loop_outcomes=["next"],
        break_outcomes={"next": "stopped", "ghost": "nowhere"},
        name="EACH",
    )
    found = sorted((p.kind, p.path) for p in it.problems())
    assert found == [
        ("unknown_outcome", "EACH/BODY"),  # break on 'ghost', which the body lacks
        ("unknown_target", "EACH/BODY"),  # 'ghost' -> 'nowhere'
        ("unmapped_outcome", "EACH/BODY"),  # 'weird'
        ("unwritten_input", "EACH/BODY"),  # 'pose'
    ]
    with pytest.raises(ValidationError):
        machine(it).execute(UserData(cards=[]))


def test_the_last_loop_transition_points_at_the_exhausted_outcome():
    """Events read as the iterator ran: BODY -> BODY per item, then BODY -> exhausted."""
    log: list[str] = []
    events = EventLog()
    top = machine(iterate(picker(log)))
    top.add_transition_hook(events)
    top.execute(UserData(cards=["ace", "king"]))
    assert events.transitions() == [
        ("TOP/EACH/BODY", "next", "BODY"),
        ("TOP/EACH/BODY", "next", "all_done"),
        ("TOP/EACH", "all_done", "succeeded"),
    ]
