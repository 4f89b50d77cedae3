"""CBState: a state made from a plain function, fn(ud) or fn(ud, state)."""

from __future__ import annotations

import threading

import pytest

from top_app.engine import (
    CBState,
    EventLog,
    InvalidOutcomeError,
    StateMachine,
    UserData,
    UserDataError,
    cb_state,
)

from .helpers import Background, wait_for


def test_fn_of_ud_returns_the_outcome_and_uses_declared_keys():
    """``fn(ud)`` reads inputs, writes outputs and its return value is the outcome."""

    def double(ud):
        y = ud.x * 2
        ud.y = y
        return "ok" if y < 100 else "too_big"

    sm = StateMachine(["succeeded", "failed"], name="TOP", input_keys=["x"], output_keys=["y"])
    sm.add(
        "DOUBLE",
        CBState(double, outcomes=["ok", "too_big"], input_keys=["x"], output_keys=["y"]),
        {"ok": "succeeded", "too_big": "failed"},
    )
    ud = UserData(x=21)
    assert sm.execute(ud) == "succeeded" and ud.y == 42
    ud = UserData(x=70)
    assert sm.execute(ud) == "failed" and ud.y == 140


def test_fn_of_ud_and_state_receives_the_state_itself():
    """``fn(ud, state)`` gets the CBState, so it can use ``state.wait`` and see preemption."""
    entered = threading.Event()
    got = []

    def patient(ud, state):
        got.append(state)
        entered.set()
        return "preempted" if state.wait(5.0) else "ok"

    cb = CBState(patient, outcomes=["ok"])
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("WAIT", cb, {"ok": "succeeded"})
    run = Background(sm)
    wait_for(entered)
    sm.request_preempt()
    assert run.result() == "preempted"
    assert got == [cb] and cb.path == "TOP/WAIT"


def test_bound_method_with_ud_and_state():
    """A bound method ``obj.step(ud, state)`` also receives the state (``self`` is not counted)."""

    class Robot:
        def step(self, ud, state):
            return "ok" if state.label == "STEP" else "wrong"

    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("STEP", CBState(Robot().step, outcomes=["ok"]), {"ok": "succeeded"})
    assert sm.execute() == "succeeded"


def test_cb_state_decorator():
    """``@cb_state(outcomes=[...])`` turns a function into a CBState."""

    @cb_state(outcomes=["ok"], output_keys=["greeting"])
    def hello(ud):
        ud.greeting = "hi"
        return "ok"

    assert isinstance(hello, CBState)
    sm = StateMachine(["succeeded"], name="TOP", output_keys=["greeting"])
    sm.add("HELLO", hello, {"ok": "succeeded"})
    ud = UserData()
    sm.execute(ud)
    assert ud.greeting == "hi"


def test_cb_state_contract_is_enforced():
    """A CBState returning an undeclared outcome or writing an undeclared key raises."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("BAD", CBState(lambda ud: "nope", outcomes=["ok"]), {"ok": "succeeded"})
    with pytest.raises(InvalidOutcomeError) as info:
        sm.execute()
    assert (info.value.state, info.value.outcome) == ("TOP/BAD", "nope")

    def sneaky(ud):
        ud.secret = 1
        return "ok"

    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("SNEAKY", CBState(sneaky, outcomes=["ok"]), {"ok": "succeeded"})
    with pytest.raises(UserDataError, match="secret"):
        sm.execute()


def test_cb_state_needs_a_callable():
    """Passing something that is not callable is refused at construction."""
    with pytest.raises(TypeError):
        CBState("not a function", outcomes=["ok"])


def test_partials_and_callable_objects_can_receive_the_state():
    """The (ud, state) form is recognised from the signature, not only for plain functions."""
    import functools

    def waits(limit, ud, state):
        return "slept" if not state.wait(limit) else "preempted"

    class Caller:
        def __call__(self, ud, state):
            return "called" if isinstance(state, CBState) else "wrong"

    top = StateMachine(["succeeded"], name="TOP")
    top.add(
        "PARTIAL", CBState(functools.partial(waits, 0.0), outcomes=["slept"]), {"slept": "CALLABLE"}
    )
    top.add(
        "CALLABLE",
        CBState(Caller(), outcomes=["called", "wrong"]),
        {"called": "succeeded", "wrong": "succeeded"},
    )
    log = EventLog()
    top.add_transition_hook(log)
    assert top.execute() == "succeeded"
    assert [t[1] for t in log.transitions()] == ["slept", "called"]
