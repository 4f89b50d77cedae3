"""Structural validation: one ValidationError listing every problem, each naming its culprit."""

from __future__ import annotations

import pytest

from top_app.engine import Problem, StateMachine, ValidationError

from .helpers import Scripted, chain


def problems_of(machine) -> list[Problem]:
    with pytest.raises(ValidationError) as info:
        machine.validate()
    return info.value.problems


def only(problems: list[Problem], kind: str) -> Problem:
    found = [p for p in problems if p.kind == kind]
    assert len(found) == 1, f"expected one {kind} problem, got {problems}"
    return found[0]


def test_valid_machine_validates_silently():
    """A well-formed machine passes validate() and reports no problems."""
    sm = chain([], "A", "B")
    sm.validate()
    assert sm.problems() == []


def test_transition_to_unknown_label():
    """A transition to a label that is neither a state nor an outcome is unknown_target."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted([], outcomes=["done", "retry"]), {"done": "succeeded", "retry": "NOWHERE"})
    p = only(problems_of(sm), "unknown_target")
    assert p.path == "TOP/A"
    assert "'retry'" in p.message and "'NOWHERE'" in p.message


def test_child_outcome_mapped_nowhere():
    """A declared child outcome without a transition is unmapped_outcome naming the outcome."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted([], outcomes=["done", "failed"]), {"done": "succeeded"})
    p = only(problems_of(sm), "unmapped_outcome")
    assert p.path == "TOP/A"
    assert "'failed'" in p.message


def test_preempted_needs_no_transition():
    """The implicit ``preempted`` outcome is never reported as unmapped."""
    sm = chain([], "A")
    assert "preempted" in sm.children["A"].outcomes
    assert sm.problems() == []


def test_unreachable_state():
    """A state no path from the initial state reaches is unreachable_state."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted([]), {"done": "succeeded"})
    sm.add("ORPHAN", Scripted([]), {"done": "A"})
    p = only(problems_of(sm), "unreachable_state")
    assert p.path == "TOP/ORPHAN"


def test_container_outcome_no_path_reaches():
    """A container outcome that no transition leads to is unreached_outcome naming the outcome."""
    sm = StateMachine(["succeeded", "aborted"], name="TOP")
    sm.add("A", Scripted([]), {"done": "succeeded"})
    p = only(problems_of(sm), "unreached_outcome")
    assert p.path == "TOP"
    assert "'aborted'" in p.message


def test_remapping_of_an_undeclared_key():
    """Remapping a key the child declares neither as input nor output is undeclared_remapping."""
    sm = StateMachine(["succeeded"], name="TOP", input_keys=["pose"])
    sm.add(
        "A",
        Scripted([], input_keys=["goal"]),
        {"done": "succeeded"},
        remapping={"goal": "pose", "gaol": "pose"},
    )
    p = only(problems_of(sm), "undeclared_remapping")
    assert p.path == "TOP/A"
    assert "'gaol'" in p.message


def test_transition_for_an_outcome_the_child_does_not_declare():
    """A transition keyed by an outcome the child lacks is reported (unknown_outcome)."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted([]), {"done": "succeeded", "dnoe": "succeeded"})
    p = only(problems_of(sm), "unknown_outcome")
    assert p.path == "TOP/A" and "'dnoe'" in p.message


def test_empty_machine_and_unknown_initial():
    """A machine without states, or whose initial label is not a child, cannot validate."""
    assert only(problems_of(StateMachine(["succeeded"], name="TOP")), "empty").path == "TOP"
    sm = StateMachine(["succeeded"], name="TOP", initial="MISSING")
    sm.add("A", Scripted([]), {"done": "succeeded"})
    assert "'MISSING'" in only(problems_of(sm), "unknown_initial").message


def test_every_problem_is_reported_at_once():
    """One ValidationError lists all problems, of all kinds, not only the first one found."""
    sm = StateMachine(["succeeded", "aborted"], name="TOP")
    sm.add(
        "A",
        Scripted([], outcomes=["done", "fail", "odd"]),
        {"done": "B", "fail": "NOWHERE"},
        remapping={"ghost": "x"},
    )
    sm.add("B", Scripted([], input_keys=["pose"]), {"done": "succeeded"})
    sm.add("ORPHAN", Scripted([]), {"done": "succeeded"})
    with pytest.raises(ValidationError) as info:
        sm.validate()
    found = {(p.kind, p.path) for p in info.value.problems}
    assert found == {
        ("unknown_target", "TOP/A"),
        ("unmapped_outcome", "TOP/A"),
        ("undeclared_remapping", "TOP/A"),
        ("unreachable_state", "TOP/ORPHAN"),
        ("unreached_outcome", "TOP"),
        ("unwritten_input", "TOP/B"),
    }
    text = str(info.value)
    assert text.startswith("6 problem(s)")
    for p in info.value.problems:
        assert str(p) in text


def test_problems_in_nested_machines_carry_their_full_path():
    """A fault two levels down is reported with the full path, alongside the parent's faults."""
    grasp = StateMachine(["ok"], name="GRASP")
    grasp.add("SUCK", Scripted([], outcomes=["done", "lost"]), {"done": "ok"})
    pick = StateMachine(["picked"], name="PICK")
    pick.add("DESCEND", Scripted([]), {"done": "GRASP"})
    pick.add("GRASP", grasp, {"ok": "picked"})
    top = StateMachine(["succeeded"], name="TOP")
    top.add("PICK", pick, {"picked": "PLAEC"})
    found = {(p.kind, p.path) for p in problems_of(top)}
    assert found == {
        ("unmapped_outcome", "TOP/PICK/GRASP/SUCK"),
        ("unknown_target", "TOP/PICK"),
        ("unreached_outcome", "TOP"),
    }


def test_execute_validates_before_running_anything():
    """execute() on an invalid machine raises ValidationError and enters no state."""
    log: list[str] = []
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted(log), {"done": "B"})
    sm.add("B", Scripted(log, outcomes=["done", "fail"]), {"done": "succeeded"})
    with pytest.raises(ValidationError) as info:
        sm.execute()
    assert [(p.kind, p.path) for p in info.value.problems] == [("unmapped_outcome", "TOP/B")]
    assert log == []


def test_adding_a_state_later_invalidates_an_earlier_validation():
    """A machine that validated is checked again after a state is added, even to a nested one."""
    sub = StateMachine(["ok"], name="SUB")
    sub.add("X", Scripted([]), {"done": "ok"})
    top = StateMachine(["succeeded"], name="TOP")
    top.add("SUB", sub, {"ok": "succeeded"})
    top.validate()
    sub.add("STRAY", Scripted([]), {"done": "ok"})
    assert only(problems_of(top), "unreachable_state").path == "TOP/SUB/STRAY"
    with pytest.raises(ValidationError):
        top.execute()


def test_unwritten_output_key_of_a_machine():
    """A machine output key no child writes (and that is no input) is reported."""
    sm = StateMachine(["succeeded"], name="TOP", output_keys=["result"])
    sm.add("A", Scripted([]), {"done": "succeeded"})
    p = only(problems_of(sm), "unwritten_output")
    assert p.path == "TOP" and "'result'" in p.message
