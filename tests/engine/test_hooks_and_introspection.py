"""Hooks (plain-data MachineEvents that bubble up), structure(), active paths, EventLog, export."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import threading

import pytest

from top_app.engine import (
    Concurrence,
    EventLog,
    Iterator,
    MachineEvent,
    StateMachine,
    UserData,
    to_dot,
    to_mermaid,
)

from .helpers import LIVENESS_S, LoggedMachine, Scripted, wait_for


def pick_and_place(log: list[str], **kwargs) -> StateMachine:
    """TOP: PICK (DESCEND -done-> GRASP -done-> picked) -picked-> PLACE -done-> succeeded."""
    pick = StateMachine(["picked", "missed"], name="PICK")
    pick.add(
        "DESCEND",
        Scripted(log, outcomes=["done", "blocked"]),
        {"done": "GRASP", "blocked": "missed"},
    )
    pick.add("GRASP", Scripted(log), {"done": "picked"})
    top = StateMachine(["succeeded", "failed"], name="TOP", **kwargs)
    top.add("PICK", pick, {"picked": "PLACE", "missed": "failed"})
    top.add("PLACE", Scripted(log), {"done": "succeeded"})
    return top


def test_start_transition_and_end_hooks_receive_events_in_order():
    """Each hook kind gets its own events, as MachineEvents with machine, state, outcome, target."""
    starts, transitions, ends = EventLog(), EventLog(), EventLog()
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted([]), {"done": "B"})
    sm.add("B", Scripted([]), {"done": "succeeded"})
    sm.add_start_hook(starts)
    sm.add_transition_hook(transitions)
    sm.add_end_hook(ends)
    sm.execute()
    assert [(e.kind, e.machine) for e in starts.events] == [("start", "TOP")]
    assert [(e.kind, e.machine, e.state, e.outcome, e.target) for e in transitions.events] == [
        ("transition", "TOP", "A", "done", "B"),
        ("transition", "TOP", "B", "done", "succeeded"),
    ]
    assert [(e.kind, e.machine, e.outcome) for e in ends.events] == [("end", "TOP", "succeeded")]
    assert all(isinstance(e, MachineEvent) for e in starts.events + transitions.events)


def test_events_from_nested_machines_bubble_up_to_every_ancestor():
    """A hook on TOP sees PICK's events too; a hook on PICK sees only PICK's."""
    top_log, pick_log = EventLog(), EventLog()
    top = pick_and_place([])
    top.add_hook(top_log)
    top.children["PICK"].add_hook(pick_log)
    top.execute()
    assert [(e.kind, e.machine, e.state, e.outcome, e.target) for e in top_log.events] == [
        ("start", "TOP", None, None, None),
        ("start", "TOP/PICK", None, None, None),
        ("transition", "TOP/PICK", "DESCEND", "done", "GRASP"),
        ("transition", "TOP/PICK", "GRASP", "done", "picked"),
        ("end", "TOP/PICK", None, "picked", None),
        ("transition", "TOP", "PICK", "picked", "PLACE"),
        ("transition", "TOP", "PLACE", "done", "succeeded"),
        ("end", "TOP", None, "succeeded", None),
    ]
    assert pick_log.events == [e for e in top_log.events if e.machine == "TOP/PICK"]


def test_event_is_plain_data_with_a_state_path():
    """to_dict() is JSON-able and rebuilds an equal event; state_path joins machine/state."""
    log = EventLog()
    top = pick_and_place([])
    top.add_transition_hook(log)
    top.execute()
    first = log.events[0]
    assert first.state_path == "TOP/PICK/DESCEND"
    d = first.to_dict()
    assert set(d) == {"kind", "machine", "time", "state", "outcome", "target"}
    assert MachineEvent(**json.loads(json.dumps(d))) == first
    assert MachineEvent("start", "TOP", 0.0).state_path is None
    with pytest.raises(AttributeError):
        first.outcome = "tampered"  # events are frozen


def test_event_log_transitions_and_jsonl_round_trip(tmp_path):
    """EventLog.transitions() gives (path, outcome, target); write_jsonl round-trips via json."""
    log = EventLog()
    top = pick_and_place([])
    top.add_hook(log)
    top.execute()
    assert log.transitions() == [
        ("TOP/PICK/DESCEND", "done", "GRASP"),
        ("TOP/PICK/GRASP", "done", "picked"),
        ("TOP/PICK", "picked", "PLACE"),
        ("TOP/PLACE", "done", "succeeded"),
    ]
    path = log.write_jsonl(tmp_path / "events.jsonl")
    lines = path.read_text(encoding="utf-8").splitlines()
    assert [json.loads(line) for line in lines] == [e.to_dict() for e in log.events]
    assert [MachineEvent(**json.loads(line)) for line in lines] == log.events


def test_an_exception_in_a_transition_hook_is_raised_out_of_execute():
    """A failing hook is not logged and forgotten: its exception escapes execute()."""
    log: list[str] = []
    error = RuntimeError("viewer disconnected")

    def bad_hook(event):
        if event.state == "GRASP":
            raise error

    top = pick_and_place(log)
    top.add_transition_hook(bad_hook)
    with pytest.raises(RuntimeError) as info:
        top.execute()
    assert info.value is error
    assert "PLACE.enter" not in log  # the machine stopped where the hook failed


@pytest.mark.parametrize("add", ["add_start_hook", "add_end_hook"])
def test_an_exception_in_start_and_end_hooks_is_raised_out_of_execute(add):
    """Start and end hooks that raise make execute() raise; each entered state exits once."""
    log: list[str] = []
    pick = LoggedMachine(log, ["picked"], name="PICK")
    pick.add("GRASP", Scripted(log), {"done": "picked"})
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("PICK", pick, {"picked": "PLACE"})
    top.add("PLACE", Scripted(log), {"done": "succeeded"})
    error = ValueError(add)

    def bad_hook(event):
        raise error

    getattr(pick, add)(bad_hook)
    with pytest.raises(ValueError) as info:
        top.execute()
    assert info.value is error
    grasp = ["GRASP.enter", "GRASP.execute", "GRASP.exit=done"] if add == "add_end_hook" else []
    assert log == ["TOP.enter", "PICK.enter", *grasp, "PICK.exit=None", "TOP.exit=None"]


def test_a_hook_exception_inside_a_concurrence_child_propagates():
    """A hook raising in a nested machine that runs in a concurrence thread reaches the caller."""
    inner = StateMachine(["ok"], name="INNER")
    inner.add("STEP", Scripted([]), {"done": "ok"})
    con = Concurrence(["done"], default_outcome="done", name="CON")
    con.add("INNER", inner)
    con.add("OTHER", Scripted([]))
    top = StateMachine(["succeeded"], name="TOP")
    top.add("CON", con, {"done": "succeeded"})
    error = LookupError("hook failed")

    def bad_hook(event):
        if event.machine == "TOP/CON/INNER" and event.kind == "transition":
            raise error

    top.add_transition_hook(bad_hook)
    with pytest.raises(LookupError) as info:
        top.execute()
    assert info.value is error


def test_structure_describes_states_transitions_and_nesting_as_plain_data():
    """structure() is a JSON-able dict tree with types, outcomes, keys, transitions and children."""
    top = pick_and_place([], output_keys=[])
    s = top.structure()
    assert json.loads(json.dumps(s)) == s
    assert (s["type"], s["path"], s["initial"]) == ("StateMachine", "TOP", "PICK")
    assert list(s["children"]) == ["PICK", "PLACE"]
    pick = s["children"]["PICK"]
    assert pick["type"] == "StateMachine" and pick["path"] == "TOP/PICK"
    assert pick["transitions"] == {"picked": "PLACE", "missed": "failed"}
    assert pick["children"]["DESCEND"] == {
        "type": "Scripted",
        "outcomes": ["done", "blocked", "preempted"],
        "input_keys": [],
        "output_keys": [],
        "label": "DESCEND",
        "path": "TOP/PICK/DESCEND",
        "remapping": {},
        "transitions": {"done": "GRASP", "blocked": "missed"},
    }
    assert s["children"]["PLACE"]["transitions"] == {"done": "succeeded"}


def test_structure_of_concurrence_and_iterator():
    """Concurrence and Iterator nodes carry their own policies in structure()."""
    con = Concurrence(
        ["ok", "hit"],
        default_outcome="ok",
        outcome_map={"hit": {"MON": "hit"}},
        first_finisher=["MON"],
        name="CON",
    )
    con.add("MOVE", Scripted([]))
    con.add("MON", Scripted([], outcomes=["hit", "clear"]))
    it = Iterator(
        Scripted([], ["next"]),
        items_key="xs",
        item_key="x",
        outcomes=["all"],
        exhausted_outcome="all",
        loop_outcomes=["next"],
        name="EACH",
    )
    top = StateMachine(["succeeded"], name="TOP", input_keys=["xs"])
    top.add("CON", con, {"ok": "EACH", "hit": "succeeded"})
    top.add("EACH", it, {"all": "succeeded"})
    s = top.structure()
    c = s["children"]["CON"]
    assert (c["type"], c["default_outcome"], c["outcome_map"], c["first_finisher"]) == (
        "Concurrence",
        "ok",
        {"hit": {"MON": "hit"}},
        ["MON"],
    )
    assert list(c["children"]) == ["MOVE", "MON"]
    e = s["children"]["EACH"]
    assert (e["type"], e["items_key"], e["item_key"], e["loop_outcomes"]) == (
        "Iterator",
        "xs",
        "x",
        ["next"],
    )
    assert list(e["children"]) == ["BODY"]


def test_active_path_seen_from_inside_a_running_state():
    """While DESCEND runs, the root reports ``TOP/PICK/DESCEND``; when idle, nothing."""
    seen: list[object] = []
    top = pick_and_place([])
    descend = top.children["PICK"].children["DESCEND"]
    place = top.children["PLACE"]
    descend.do = lambda s, ud: seen.append((top.active_path, top.active_states))
    place.do = lambda s, ud: seen.append((top.active_path, top.active_states))
    assert top.active_path is None and top.active_states == []
    top.execute()
    assert seen == [
        ("TOP/PICK/DESCEND", ["TOP/PICK/DESCEND"]),
        ("TOP/PLACE", ["TOP/PLACE"]),
    ]
    assert top.active_path is None and top.active_states == []


def test_active_states_lists_every_running_child_of_a_concurrence():
    """Inside a concurrence, active_states has one path per running leaf."""
    both = threading.Barrier(3, timeout=LIVENESS_S)
    done = threading.Event()
    con = Concurrence(["ok"], default_outcome="ok", name="CON")

    def hold(s, ud):
        both.wait()
        wait_for(done)

    con.add("ARM", Scripted([], do=hold))
    con.add("BASE", Scripted([], do=hold))
    top = StateMachine(["succeeded"], name="TOP")
    top.add("CON", con, {"ok": "succeeded"})
    result = {}
    t = threading.Thread(target=lambda: result.setdefault("outcome", top.execute()))
    t.start()
    both.wait()
    active = sorted(top.active_states)
    done.set()
    t.join(LIVENESS_S)
    assert active == ["TOP/CON/ARM", "TOP/CON/BASE"]
    assert result == {"outcome": "succeeded"}


def export_machine() -> StateMachine:
    pick = StateMachine(["picked", "missed"], name="PICK")
    pick.add(
        "DESCEND",
        Scripted([], outcomes=["done", "blocked"]),
        {"done": "GRASP", "blocked": "missed"},
    )
    pick.add("GRASP", Scripted([]), {"done": "picked"})
    con = Concurrence(
        ["placed", "collision"],
        default_outcome="placed",
        outcome_map={"collision": {"MONITOR": "collision"}},
        first_finisher=True,
        name="PLACE",
    )
    con.add("MOVE", Scripted([]))
    con.add("MONITOR", Scripted([], outcomes=["collision", "clear"]))
    top = StateMachine(["succeeded", "failed"], name="TOP")
    top.add("PICK", pick, {"picked": "PLACE", "missed": "failed"})
    top.add("PLACE", con, {"placed": "succeeded", "collision": "RETREAT"})
    top.add("RETREAT", Scripted([]), {"done": "failed"})
    return top


def test_to_mermaid_contains_every_state_and_labelled_edge():
    """Mermaid text declares every state and every transition with its outcome as the label."""
    text = to_mermaid(export_machine())
    lines = [line.strip() for line in text.splitlines()]
    assert lines[0] == "stateDiagram-v2"
    for decl in [
        'state "TOP" as TOP {',
        'state "PICK" as TOP__PICK {',
        'state "DESCEND" as TOP__PICK__DESCEND',
        'state "GRASP" as TOP__PICK__GRASP',
        'state "PLACE" as TOP__PLACE {',
        'state "MOVE" as TOP__PLACE__MOVE',
        'state "MONITOR" as TOP__PLACE__MONITOR',
        'state "RETREAT" as TOP__RETREAT',
    ]:
        assert decl in lines, decl
    for edge in [
        "[*] --> TOP__PICK",
        "[*] --> TOP__PICK__DESCEND",
        "TOP__PICK__DESCEND --> TOP__PICK__GRASP : done",
        "TOP__PICK__DESCEND --> TOP__PICK__missed__out : blocked",
        "TOP__PICK__GRASP --> TOP__PICK__picked__out : done",
        "TOP__PICK --> TOP__PLACE : picked",
        "TOP__PICK --> TOP__failed__out : missed",
        "TOP__PLACE --> TOP__succeeded__out : placed",
        "TOP__PLACE --> TOP__RETREAT : collision",
        "TOP__RETREAT --> TOP__failed__out : done",
    ]:
        assert edge in lines, edge
    assert sum(" --> " in line and " : " in line for line in lines) == 8  # no extra edges
    assert text.count("{") == text.count("}")
    assert "preempted" not in text


def test_to_dot_contains_every_state_and_labelled_edge(tmp_path):
    """DOT text has a node per leaf, a cluster per container, a labelled edge per transition."""
    text = to_dot(export_machine())
    assert text.startswith("digraph state_machine {") and text.rstrip().endswith("}")
    assert text.count("{") == text.count("}")
    for leaf, label in [
        ("TOP/PICK/DESCEND", "DESCEND"),
        ("TOP/PICK/GRASP", "GRASP"),
        ("TOP/PLACE/MOVE", "MOVE"),
        ("TOP/PLACE/MONITOR", "MONITOR"),
        ("TOP/RETREAT", "RETREAT"),
    ]:
        assert f'"{leaf}" [label="{label}"];' in text
    for cluster in ["TOP", "TOP/PICK", "TOP/PLACE"]:
        assert f'subgraph "cluster_{cluster}" {{' in text
    edges = re.findall(r'^\s*("[^"]+") -> ("[^"]+") \[label="([^"]+)"', text, flags=re.M)
    assert sorted(edges) == sorted(
        [
            ('"TOP/PICK/DESCEND"', '"TOP/PICK/GRASP"', "done"),
            ('"TOP/PICK/DESCEND"', '"TOP/PICK/missed:out"', "blocked"),
            ('"TOP/PICK/GRASP"', '"TOP/PICK/picked:out"', "done"),
            ('"TOP/PICK/picked:out"', '"TOP/PLACE/MOVE"', "picked"),
            ('"TOP/PICK/missed:out"', '"TOP/failed:out"', "missed"),
            ('"TOP/PLACE/placed:out"', '"TOP/succeeded:out"', "placed"),
            ('"TOP/PLACE/collision:out"', '"TOP/RETREAT"', "collision"),
            ('"TOP/RETREAT"', '"TOP/failed:out"', "done"),
        ]
    )
    assert '"__start__" -> "TOP/PICK/DESCEND";' in text
    dot = shutil.which("dot")
    if dot is not None:  # where Graphviz is installed, it must accept the text
        out = tmp_path / "sm.svg"
        subprocess.run([dot, "-Tsvg", "-o", str(out)], input=text.encode(), check=True, timeout=30)
        assert out.read_text().lstrip().startswith("<")


def test_export_of_an_iterator_draws_the_loop_edge():
    """An Iterator's loop outcome is drawn as an edge from the body back to itself."""
    it = Iterator(
        Scripted([], ["next", "stop"]),
        items_key="xs",
        item_key="x",
        outcomes=["all", "stopped"],
        exhausted_outcome="all",
        loop_outcomes=["next"],
        break_outcomes={"stop": "stopped"},
        name="EACH",
    )
    top = StateMachine(["succeeded"], name="TOP", input_keys=["xs"])
    top.add("EACH", it, {"all": "succeeded", "stopped": "succeeded"})
    top.validate()
    lines = [line.strip() for line in to_mermaid(top).splitlines()]
    assert "TOP__EACH__BODY --> TOP__EACH__BODY : next" in lines
    assert "TOP__EACH__BODY --> TOP__EACH__stopped__out : stop" in lines
    assert '"TOP/EACH/BODY" -> "TOP/EACH/BODY" [label="next"];' in to_dot(top)
    top.execute(UserData(xs=[1, 2]))
