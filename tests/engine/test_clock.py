"""Injectable clocks: ManualClock time moves only when advanced; events and waits use it."""

from __future__ import annotations

import threading

import pytest

from top_app.engine import (
    Clock,
    Concurrence,
    EventLog,
    ManualClock,
    StateMachine,
    SystemClock,
)

from .helpers import BLOCK, LIVENESS_S, Background, Scripted, WatchedClock, wait_for


def test_manual_clock_moves_only_when_advanced_or_set():
    """now() is frozen until advance() or set(); neither can go backwards."""
    clock = ManualClock(start=10.0)
    assert clock.now() == 10.0
    assert clock.now() == 10.0
    assert clock.advance(2.5) == 12.5
    clock.set(20.0)
    assert clock.now() == 20.0
    with pytest.raises(ValueError):
        clock.advance(-1.0)
    with pytest.raises(ValueError):
        clock.set(19.0)
    assert clock.now() == 20.0


def test_system_clock_is_monotonic_wall_time():
    """SystemClock.now() never decreases; wait() returns True at once for a set event."""
    clock = SystemClock()
    a = clock.now()
    b = clock.now()
    assert b >= a
    ready = threading.Event()
    ready.set()
    assert clock.wait(ready, LIVENESS_S) is True
    assert clock.wait(threading.Event(), 0.001) is False
    assert isinstance(clock, Clock)


def test_states_use_the_system_clock_unless_a_machine_has_one():
    """Without a clock argument every state runs on a SystemClock; with one, all descendants do."""
    plain = StateMachine(["succeeded"], name="TOP")
    leaf = plain.add("A", Scripted([]), {"done": "succeeded"})
    assert isinstance(leaf.clock, SystemClock)
    clock = ManualClock()
    sub = StateMachine(["ok"], name="SUB")
    deep = sub.add("DEEP", Scripted([]), {"done": "ok"})
    top = StateMachine(["succeeded"], name="TOP", clock=clock)
    top.add("SUB", sub, {"ok": "succeeded"})
    assert deep.clock is clock and sub.clock is clock and top.clock is clock


def test_event_times_come_from_the_machine_clock():
    """Start, transition and end events are stamped with ManualClock time, moved by the states."""
    clock = ManualClock(start=100.0)
    log = EventLog()
    sm = StateMachine(["succeeded"], name="TOP", clock=clock)
    sm.add("A", Scripted([], do=lambda s, ud: (clock.advance(1.5), None)[1]), {"done": "B"})
    sm.add("B", Scripted([], do=lambda s, ud: (clock.advance(2.0), None)[1]), {"done": "succeeded"})
    sm.add_hook(log)
    sm.execute()
    assert [(e.kind, e.state, e.time) for e in log.events] == [
        ("start", None, 100.0),
        ("transition", "A", 101.5),
        ("transition", "B", 103.5),
        ("end", None, 103.5),
    ]


def test_wait_under_a_manual_clock_returns_only_after_the_clock_is_advanced():
    """``state.wait(5.0)`` returns False exactly when another thread has advanced 5 s."""
    clock = WatchedClock()
    returned = threading.Event()
    results = []

    def settle(s, ud):
        results.append(s.wait(5.0))
        returned.set()

    sm = StateMachine(["succeeded"], name="TOP", clock=clock)
    sm.add("SETTLE", Scripted([], do=settle), {"done": "succeeded"})
    run = Background(sm)
    clock.wait_for_waiters(1)
    clock.advance(3.0)
    clock.advance(1.75)
    assert not returned.wait(0.05)  # 4.75 simulated seconds: still waiting, however long it takes
    clock.advance(0.25)
    assert run.result() == "succeeded"
    assert results == [False]
    assert clock.now() == 5.0


def test_wait_under_a_manual_clock_is_cut_short_by_a_preempt():
    """A preempt wakes a ManualClock wait without moving time; wait returns True."""
    clock = WatchedClock(start=7.0)
    sm = StateMachine(["succeeded"], name="TOP", clock=clock)
    sm.add("HOLD", Scripted([], [BLOCK], outcomes=["done"]), {"done": "succeeded"})
    run = Background(sm)
    clock.wait_for_waiters(1)
    sm.request_preempt()
    assert run.result() == "preempted"
    assert clock.now() == 7.0


def test_manual_clock_wakes_several_waiters_at_their_own_deadlines():
    """Two concurrent children waiting 1 s and 3 s wake in deadline order as time advances."""
    clock = WatchedClock()
    woke: list[tuple[str, float]] = []
    woke_short = threading.Event()

    def waiter(seconds):
        def do(s, ud):
            preempted = s.wait(seconds)
            woke.append((s.label, clock.now()))
            if seconds == 1.0:
                woke_short.set()
            return "preempted" if preempted else None

        return do

    con = Concurrence(["done"], default_outcome="done", name="CON", clock=clock)
    con.add("SHORT", Scripted([], do=waiter(1.0)))
    con.add("LONG", Scripted([], do=waiter(3.0)))
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("CON", con, {"done": "succeeded"})
    run = Background(sm)
    clock.wait_for_waiters(2)
    clock.advance(1.0)
    wait_for(woke_short, "SHORT to wake")
    assert woke == [("SHORT", 1.0)]
    clock.advance(2.0)
    assert run.result() == "succeeded"
    assert woke == [("SHORT", 1.0), ("LONG", 3.0)]


def test_clock_sleep_is_interruptible():
    """Clock.sleep returns True when the interrupt event cut it short, False when time ran out."""
    clock = ManualClock()
    stop = threading.Event()
    stop.set()
    assert clock.sleep(10.0, stop) is True
    assert clock.sleep(0.0) is False
    assert clock.now() == 0.0
