"""Preemption: one request from any thread reaches the active leaf and unwinds every container.

Handshakes only: the test waits until a state reports it is running (``entered``) before it
sends the request, because a request sent to an idle machine is ignored by design.
"""

from __future__ import annotations

import threading
import time

import pytest

from top_app.engine import CBState, EventLog, StateMachine

from .helpers import (
    BLOCK,
    LIVENESS_S,
    Background,
    LoggedConcurrence,
    LoggedMachine,
    Scripted,
    lifecycle_counts,
    wait_for,
)


def blocking_machine(log: list[str], script=(BLOCK,)) -> tuple[StateMachine, Scripted]:
    """TOP: PREP -done-> WAIT (blocks until preempted) -done-> succeeded."""
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("PREP", Scripted(log), {"done": "WAIT"})
    wait = top.add("WAIT", Scripted(log, script, outcomes=["done"]), {"done": "succeeded"})
    return top, wait


def test_preempt_reaches_the_active_leaf_and_the_machine_returns_preempted():
    """The leaf sees the request, returns preempted, and the machine returns preempted."""
    log: list[str] = []
    top, wait = blocking_machine(log)
    run = Background(top)
    wait_for(wait.entered, "WAIT to start")
    top.request_preempt()
    assert run.result() == "preempted"
    assert log == [
        "TOP.enter",
        "PREP.enter",
        "PREP.execute",
        "PREP.exit=done",
        "WAIT.enter",
        "WAIT.execute",
        "WAIT.exit=preempted",
        "TOP.exit=preempted",
    ]


def test_two_preempt_requests_in_one_run_from_two_threads():
    """Requests from two threads at once preempt once: each state still exits exactly once."""
    log: list[str] = []
    top, wait = blocking_machine(log)
    run = Background(top)
    wait_for(wait.entered, "WAIT to start")
    go = threading.Barrier(2, timeout=LIVENESS_S)

    def preempt():
        go.wait()
        top.request_preempt()

    threads = [threading.Thread(target=preempt) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(LIVENESS_S)
    top.request_preempt()  # and a third one, for good measure, while it unwinds or after
    assert run.result() == "preempted"
    enters, exits = lifecycle_counts(log)
    assert enters == exits == {"TOP": 1, "PREP": 1, "WAIT": 1}


def test_a_second_run_can_be_preempted_again():
    """After a preempted run, the next run of the same machine is preempted by a new request."""
    log: list[str] = []
    top, wait = blocking_machine(log)
    for _ in range(2):
        wait.entered.clear()
        run = Background(top)
        wait_for(wait.entered, "WAIT to start")
        top.request_preempt()
        top.request_preempt()
        assert run.result() == "preempted"
    assert log.count("WAIT.exit=preempted") == 2
    assert log.count("TOP.exit=preempted") == 2
    enters, exits = lifecycle_counts(log)
    assert enters == exits == {"TOP": 2, "PREP": 2, "WAIT": 2}


def test_preempt_three_levels_deep_from_another_thread_returns_promptly():
    """A request from another thread unwinds TOP/L1/L2/LEAF fast, one on_exit per entered state."""
    log: list[str] = []
    l2 = LoggedMachine(log, ["ok"], name="L2")
    l2.add("STEP", Scripted(log), {"done": "LEAF"})
    leaf = l2.add("LEAF", Scripted(log, [BLOCK], outcomes=["done"]), {"done": "ok"})
    l1 = LoggedMachine(log, ["ok"], name="L1")
    l1.add("L2", l2, {"ok": "AFTER_L2"})
    l1.add("AFTER_L2", Scripted(log), {"done": "ok"})
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("BEFORE", Scripted(log), {"done": "L1"})
    top.add("L1", l1, {"ok": "AFTER_L1"})
    top.add("AFTER_L1", Scripted(log), {"done": "succeeded"})

    sent = {}

    def preempter():
        wait_for(leaf.entered, "LEAF to start")
        sent["active"] = top.active_path
        sent["at"] = time.monotonic()
        top.request_preempt()

    t = threading.Thread(target=preempter)
    t.start()
    outcome = top.execute()
    returned = time.monotonic()
    t.join(LIVENESS_S)
    assert sent["active"] == "TOP/L1/L2/LEAF"
    assert outcome == "preempted"
    assert returned - sent["at"] < 2.0  # the leaf would wait LIVENESS_S without the request
    enters, exits = lifecycle_counts(log)
    assert enters == exits == {"TOP": 1, "BEFORE": 1, "L1": 1, "L2": 1, "STEP": 1, "LEAF": 1}
    assert log[-4:] == [
        "LEAF.exit=preempted",
        "L2.exit=preempted",
        "L1.exit=preempted",
        "TOP.exit=preempted",
    ]
    assert "AFTER_L2.enter" not in log and "AFTER_L1.enter" not in log
    assert top.active_path is None


def test_preempt_during_a_concurrence_preempts_every_child():
    """Preempting a machine whose active state is a Concurrence stops all its children."""
    log: list[str] = []
    con = LoggedConcurrence(log, ["done"], default_outcome="done", name="PLACE")
    arm = con.add("ARM", Scripted(log, [BLOCK], outcomes=["done"]))
    base = con.add("BASE", Scripted(log, [BLOCK], outcomes=["done"]))
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("PLACE", con, {"done": "succeeded"})
    run = Background(top)
    wait_for(arm.entered, "ARM to start")
    wait_for(base.entered, "BASE to start")
    assert sorted(top.active_states) == ["TOP/PLACE/ARM", "TOP/PLACE/BASE"]
    top.request_preempt()
    assert run.result() == "preempted"
    assert "ARM.exit=preempted" in log and "BASE.exit=preempted" in log
    assert log[-2:] == ["PLACE.exit=preempted", "TOP.exit=preempted"]
    enters, exits = lifecycle_counts(log)
    assert enters == exits == {"TOP": 1, "PLACE": 1, "ARM": 1, "BASE": 1}


def test_re_entry_after_a_preempt_starts_clean_and_runs_to_success():
    """The same machine, run again after a preempt, runs every state normally to its outcome."""
    log: list[str] = []
    top, wait = blocking_machine(log, script=[BLOCK, "done"])
    run = Background(top)
    wait_for(wait.entered, "WAIT to start")
    top.request_preempt()
    assert run.result() == "preempted"
    assert not top.preempt_requested and not wait.preempt_requested
    log.clear()
    assert top.execute() == "succeeded"
    assert log == [
        "TOP.enter",
        "PREP.enter",
        "PREP.execute",
        "PREP.exit=done",
        "WAIT.enter",
        "WAIT.execute",
        "WAIT.exit=done",
        "TOP.exit=succeeded",
    ]


def test_on_exit_runs_once_per_entry_when_a_nested_leaf_raises():
    """An exception three levels down propagates out of execute; every entered state exits once."""
    log: list[str] = []
    boom = RuntimeError("vacuum lost")

    def explode(s, ud):
        raise boom

    l2 = LoggedMachine(log, ["ok"], name="L2")
    l2.add("FINE", Scripted(log), {"done": "BAD"})
    l2.add("BAD", Scripted(log, do=explode), {"done": "ok"})
    l1 = LoggedMachine(log, ["ok"], name="L1")
    l1.add("L2", l2, {"ok": "ok"})
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("L1", l1, {"ok": "NEVER"})
    top.add("NEVER", Scripted(log), {"done": "succeeded"})
    with pytest.raises(RuntimeError) as info:
        top.execute()
    assert info.value is boom
    enters, exits = lifecycle_counts(log)
    assert enters == exits == {"TOP": 1, "L1": 1, "L2": 1, "FINE": 1, "BAD": 1}
    assert log[-4:] == ["BAD.exit=None", "L2.exit=None", "L1.exit=None", "TOP.exit=None"]
    assert top.active_path is None
    # and the machine is usable again afterwards
    log.clear()
    top.children["L1"].children["L2"].children["BAD"].do = None
    assert top.execute() == "succeeded"


def test_a_preempt_request_while_idle_is_ignored():
    """Requests before a run, or after it ended, do not preempt the next run."""
    log: list[str] = []
    top, wait = blocking_machine(log, script=["done"])
    wait.do = lambda s, ud: "preempted" if s.preempt_requested else None  # a checking leaf
    top.request_preempt()
    wait.request_preempt()
    assert not top.preempt_requested and not wait.preempt_requested
    assert top.execute() == "succeeded"
    top.request_preempt()
    assert not top.preempt_requested
    assert top.execute() == "succeeded"
    assert log.count("WAIT.exit=done") == 2


def test_preempt_while_a_non_checking_leaf_runs_stops_before_the_next_state():
    """A leaf that ignores the request finishes normally, but the machine does not start NEXT."""
    log: list[str] = []
    release = threading.Event()
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    busy = top.add(
        "BUSY", Scripted(log, do=lambda s, ud: (wait_for(release), None)[1]), {"done": "NEXT"}
    )
    top.add("NEXT", Scripted(log), {"done": "succeeded"})
    run = Background(top)
    wait_for(busy.entered, "BUSY to start")
    top.request_preempt()
    release.set()
    assert run.result() == "preempted"
    assert log == [
        "TOP.enter",
        "BUSY.enter",
        "BUSY.execute",
        "BUSY.exit=done",
        "TOP.exit=preempted",
    ]


def test_the_transition_event_of_a_stop_between_states_names_preempted_not_next():
    """A viewer following transitions never sees NEXT as active when NEXT never started."""
    log: list[str] = []
    release = threading.Event()
    events = EventLog()
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    busy = top.add(
        "BUSY", Scripted(log, do=lambda s, ud: (wait_for(release), None)[1]), {"done": "NEXT"}
    )
    top.add("NEXT", Scripted(log), {"done": "succeeded"})
    top.add_transition_hook(events)
    run = Background(top)
    wait_for(busy.entered, "BUSY to start")
    top.request_preempt()
    release.set()
    assert run.result() == "preempted"
    assert events.transitions() == [("TOP/BUSY", "done", "preempted")]


def test_preempt_while_a_nested_non_checking_leaf_runs_stops_the_parent_too():
    """The nested machine may finish its last state normally; the parent still stops there."""
    log: list[str] = []
    release = threading.Event()
    sub = LoggedMachine(log, ["ok"], name="SUB")
    busy = sub.add(
        "BUSY", Scripted(log, do=lambda s, ud: (wait_for(release), None)[1]), {"done": "SUB_NEXT"}
    )
    sub.add("SUB_NEXT", Scripted(log), {"done": "ok"})
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("SUB", sub, {"ok": "NEXT"})
    top.add("NEXT", Scripted(log), {"done": "succeeded"})
    run = Background(top)
    wait_for(busy.entered, "BUSY to start")
    top.request_preempt()
    release.set()
    assert run.result() == "preempted"
    assert "SUB_NEXT.enter" not in log and "NEXT.enter" not in log
    assert log[-3:] == ["BUSY.exit=done", "SUB.exit=preempted", "TOP.exit=preempted"]


def test_a_state_preempting_its_own_machine_stops_it_after_the_state():
    """A request made from inside execute (same thread) takes effect at the next transition."""
    log: list[str] = []
    top = LoggedMachine(log, ["succeeded"], name="TOP")
    top.add("ABORT", Scripted(log, do=lambda s, ud: top.request_preempt()), {"done": "NEXT"})
    top.add("NEXT", Scripted(log), {"done": "succeeded"})
    assert top.execute() == "preempted"
    assert "NEXT.enter" not in log


def test_a_preempt_before_the_first_child_starts_enters_no_child():
    """A request that arrives as the machine starts (in its on_enter) means no child is entered."""
    log: list[str] = []

    class SelfStopping(LoggedMachine):
        def on_enter(self, ud):
            super().on_enter(ud)
            self.request_preempt()

    top = SelfStopping(log, ["succeeded"], name="TOP")
    top.add("A", Scripted(log), {"done": "succeeded"})
    assert top.execute() == "preempted"
    assert log == ["TOP.enter", "TOP.exit=preempted"]
    log.clear()

    class SelfStoppingConcurrence(LoggedConcurrence):
        def on_enter(self, ud):
            super().on_enter(ud)
            self.request_preempt()

    con = SelfStoppingConcurrence(log, ["done"], default_outcome="done", name="CON")
    con.add("X", Scripted(log))
    con.add("Y", Scripted(log))
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("CON", con, {"done": "succeeded"})
    assert sm.execute() == "preempted"
    assert log == ["CON.enter", "CON.exit=preempted"]
    assert sm.execute() == "preempted"  # children released: a second run behaves the same


def test_wait_returns_true_when_preempted_and_false_when_the_time_is_up():
    """``self.wait(s)`` is an interruptible sleep: True if preempted, False after s seconds."""
    results = []

    def short(ud, state):
        results.append(state.wait(0.001))
        return "done"

    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("SHORT", CBState(short, outcomes=["done"]), {"done": "LONG"})
    entered = threading.Event()

    def long(ud, state):
        entered.set()
        results.append(state.wait(LIVENESS_S))
        return "preempted" if state.preempt_requested else "done"

    sm.add("LONG", CBState(long, outcomes=["done"]), {"done": "succeeded"})
    run = Background(sm)
    wait_for(entered)
    sm.request_preempt()
    assert run.result() == "preempted"
    assert results == [False, True]


def test_preempt_requested_flag_and_on_preempt_callback():
    """on_preempt runs in the requesting thread; the leaf then sees ``preempt_requested``."""
    log: list[str] = []
    poked = threading.Event()
    callers = []

    class Polling(Scripted):
        def on_preempt(self):
            callers.append(threading.current_thread().name)
            poked.set()

        def execute(self, ud):
            self.log.append(f"{self.label}.execute")
            seen_before = self.preempt_requested
            self.entered.set()
            wait_for(poked, "the preempt request")
            assert not seen_before
            return "preempted" if self.preempt_requested else "done"

    top = StateMachine(["succeeded"], name="TOP")
    leaf = top.add("POLL", Polling(log), {"done": "succeeded"})
    run = Background(top)
    wait_for(leaf.entered)
    top.request_preempt()
    assert run.result() == "preempted"
    assert callers == [threading.current_thread().name]


def test_when_preempted_leaves_what_the_run_knew_in_the_output_keys():
    """A task machine preempted mid-run still files its record: ``when_preempted`` sees the
    machine's blackboard and what it writes there to an output key reaches the caller; a run
    that ends normally never calls it."""
    from top_app.engine import UserData

    calls: list[dict] = []

    def file_it(local) -> None:
        calls.append(dict(local))
        local["filed"] = {"known": local["known"], "outcome": "preempted"}

    def build() -> tuple[StateMachine, Scripted]:
        log: list[str] = []
        sm = StateMachine(["succeeded"], output_keys=["filed"], when_preempted=file_it)
        sm.add("LEARN", CBState(lambda ud: setattr(ud, "known", 42) or "ok", ["ok"], [], ["known"]),
               {"ok": "WAIT"})  # fmt: skip
        wait = sm.add("WAIT", Scripted(log, (BLOCK,), outcomes=["done"]), {"done": "FILE"})
        sm.add("FILE", CBState(lambda ud: setattr(ud, "filed", {"outcome": "done"}) or "ok",
               ["ok"], [], ["filed"]), {"ok": "succeeded"})  # fmt: skip
        return sm, wait

    sm, wait = build()
    ud = UserData()
    run = Background(sm, ud)
    wait_for(wait.entered, "WAIT to start")
    sm.request_preempt()
    assert run.result() == "preempted"
    assert ud["filed"] == {"known": 42, "outcome": "preempted"}
    assert calls and calls[0]["known"] == 42

    sm, wait = build()
    wait.script = ["done"]
    ud = UserData()
    assert sm.execute(ud) == "succeeded" and ud["filed"] == {"outcome": "done"}
    assert len(calls) == 1
