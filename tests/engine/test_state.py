"""Leaf states and sequential machines: the lifecycle, outcomes, initial states, nesting."""

from __future__ import annotations

import pytest

import top_app.engine as engine
from top_app.engine import (
    CBState,
    Concurrence,
    InvalidOutcomeError,
    Iterator,
    State,
    StateMachine,
    UserData,
    ValidationError,
)

from .helpers import LoggedMachine, Scripted, chain


def test_contract_names_are_importable_and_exported():
    """The names outside code imports exist and are part of the package's public API."""
    contract = [
        State,
        StateMachine,
        Concurrence,
        Iterator,
        CBState,
        UserData,
        ValidationError,
        InvalidOutcomeError,
    ]
    for obj in contract:
        assert obj.__name__ in engine.__all__
    assert issubclass(ValidationError, Exception)
    assert issubclass(InvalidOutcomeError, Exception)


def test_preempted_is_an_implicit_outcome_of_every_state():
    """A state's outcomes are the declared ones plus ``preempted``, declared keys kept in order."""
    s = State(outcomes=["done", "failed"], input_keys=["a"], output_keys=["b", "c"])
    assert s.outcomes == ("done", "failed", "preempted")
    assert s.input_keys == ("a",)
    assert s.output_keys == ("b", "c")


def test_state_needs_outcomes_and_rejects_bad_names():
    """A state without outcomes, or with duplicate or slashed names, is refused at construction."""
    with pytest.raises(ValueError):
        State(outcomes=[])
    with pytest.raises(ValueError):
        State(outcomes=["done", "done"])
    with pytest.raises(ValueError):
        State(outcomes=["a/b"])


def test_one_state_lifecycle_is_enter_execute_exit():
    """A single entry calls on_enter, execute, on_exit(outcome) once each, in that order."""
    log: list[str] = []
    sm = chain(log, "A")
    assert sm.execute() == "succeeded"
    assert log == ["A.enter", "A.execute", "A.exit=done"]


def test_states_run_in_transition_order_tick_by_tick():
    """Each outcome selects the next state; a container outcome ends the machine."""
    log: list[str] = []
    sm = StateMachine(["succeeded", "failed"], name="TOP")
    sm.add("A", Scripted(log, ["done"]), {"done": "B"})
    sm.add("B", Scripted(log, ["fail"], outcomes=["ok", "fail"]), {"ok": "succeeded", "fail": "C"})
    sm.add("C", Scripted(log, ["done"]), {"done": "failed"})
    assert sm.execute() == "failed"
    assert log == [
        "A.enter",
        "A.execute",
        "A.exit=done",
        "B.enter",
        "B.execute",
        "B.exit=fail",
        "C.enter",
        "C.execute",
        "C.exit=done",
    ]


def test_a_loop_re_enters_a_state_with_a_full_lifecycle_each_time():
    """A transition back to the same state runs on_enter/execute/on_exit again per entry."""
    log: list[str] = []
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("TRY", Scripted(log, ["again", "again", "done"]), {"again": "TRY", "done": "succeeded"})
    assert sm.execute() == "succeeded"
    assert log == [
        "TRY.enter",
        "TRY.execute",
        "TRY.exit=again",
        "TRY.enter",
        "TRY.execute",
        "TRY.exit=again",
        "TRY.enter",
        "TRY.execute",
        "TRY.exit=done",
    ]


def test_undeclared_outcome_raises_naming_state_path_and_outcome():
    """Returning an undeclared outcome raises InvalidOutcomeError with the full path and outcome."""
    log: list[str] = []
    top = StateMachine(["succeeded"], name="TOP")
    pick = StateMachine(["done"], name="PICK")
    pick.add("DESCEND", Scripted(log, ["bogus"], outcomes=["done"]), {"done": "done"})
    top.add("PICK", pick, {"done": "succeeded"})
    with pytest.raises(InvalidOutcomeError) as info:
        top.execute()
    err = info.value
    assert err.state == "TOP/PICK/DESCEND"
    assert err.outcome == "bogus"
    assert "TOP/PICK/DESCEND" in str(err) and "'bogus'" in str(err)
    assert log == ["DESCEND.enter", "DESCEND.execute", "DESCEND.exit=None"]


def test_returning_none_is_an_invalid_outcome():
    """A state that forgets to return anything gets InvalidOutcomeError, not a silent None."""

    class Forgetful(State):
        def execute(self, ud):
            pass

    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("F", Forgetful(outcomes=["done"]), {"done": "succeeded"})
    with pytest.raises(InvalidOutcomeError) as info:
        sm.execute()
    assert info.value.state == "TOP/F" and info.value.outcome is None


def test_first_state_added_is_initial():
    """Without ``initial=``, the machine starts at the first state added."""
    log: list[str] = []
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted(log), {"done": "B"})
    sm.add("B", Scripted(log), {"done": "succeeded"})
    assert sm.initial == "A"
    sm.execute()
    assert [e for e in log if e.endswith(".enter")] == ["A.enter", "B.enter"]


def test_initial_given_to_the_constructor():
    """``StateMachine(..., initial="B")`` starts at B even though A was added first."""
    log: list[str] = []
    sm = StateMachine(["succeeded"], name="TOP", initial="B")
    sm.add("A", Scripted(log), {"done": "succeeded"})
    sm.add("B", Scripted(log), {"done": "A"})
    assert sm.initial == "B"
    sm.execute()
    assert [e for e in log if e.endswith(".enter")] == ["B.enter", "A.enter"]


def test_initial_true_in_add():
    """``sm.add(..., initial=True)`` makes that state the initial one."""
    log: list[str] = []
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", Scripted(log), {"done": "succeeded"})
    sm.add("B", Scripted(log), {"done": "A"}, initial=True)
    assert sm.initial == "B"
    sm.execute()
    assert [e for e in log if e.endswith(".enter")] == ["B.enter", "A.enter"]


def test_machines_nest_to_any_depth():
    """Four nested machines run their leaves in order and map outcomes level by level."""
    log: list[str] = []
    l3 = LoggedMachine(log, ["ok3"], name="L3")
    l3.add("LEAF", Scripted(log), {"done": "ok3"})
    l2 = LoggedMachine(log, ["ok2"], name="L2")
    l2.add("L3", l3, {"ok3": "ok2"})
    l1 = LoggedMachine(log, ["ok1"], name="L1")
    l1.add("PRE", Scripted(log), {"done": "L2"})
    l1.add("L2", l2, {"ok2": "ok1"})
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("L1", l1, {"ok1": "POST"})
    top.add("POST", Scripted(log), {"done": "succeeded"})
    assert top.execute() == "succeeded"
    assert l3.children["LEAF"].path == "TOP/L1/L2/L3/LEAF"
    assert log == [
        "TOP.enter",
        "L1.enter",
        "PRE.enter",
        "PRE.execute",
        "PRE.exit=done",
        "L2.enter",
        "L3.enter",
        "LEAF.enter",
        "LEAF.execute",
        "LEAF.exit=done",
        "L3.exit=ok3",
        "L2.exit=ok2",
        "L1.exit=ok1",
        "POST.enter",
        "POST.execute",
        "POST.exit=done",
        "TOP.exit=succeeded",
    ]


def test_exception_in_on_enter_still_calls_on_exit_and_propagates():
    """An on_enter that raises skips execute, still runs on_exit(None), and the error escapes."""
    log: list[str] = []

    class BadEnter(Scripted):
        def on_enter(self, ud):
            super().on_enter(ud)
            raise KeyError("no gripper")

    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("A", BadEnter(log), {"done": "succeeded"})
    with pytest.raises(KeyError, match="no gripper"):
        sm.execute()
    assert log == ["A.enter", "A.exit=None"]


def test_add_rejects_bad_children():
    """Duplicate labels, a label equal to an outcome, a reused state, mapping preempted: refused."""
    sm = StateMachine(["succeeded"], name="TOP")
    a = sm.add("A", Scripted([]), {"done": "succeeded"})
    with pytest.raises(ValueError):
        sm.add("A", Scripted([]), {"done": "succeeded"})
    with pytest.raises(ValueError):
        sm.add("succeeded", Scripted([]), {"done": "succeeded"})
    with pytest.raises(ValueError):
        sm.add("B", a, {"done": "succeeded"})
    with pytest.raises(ValueError):
        sm.add("C", Scripted([]), {"done": "succeeded", "preempted": "succeeded"})
    with pytest.raises(TypeError):
        sm.add("D", object(), {})
