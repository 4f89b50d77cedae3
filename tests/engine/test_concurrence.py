"""Concurrence: children in threads, outcome_map, first finishers, exceptions, concurrent writes."""

from __future__ import annotations

import threading
import traceback

import pytest

from top_app.engine import Concurrence, EventLog, StateMachine, UserData, ValidationError

from .helpers import (
    BLOCK,
    LIVENESS_S,
    LoggedConcurrence,
    Raiser,
    Scripted,
    lifecycle_counts,
    wait_for,
)


def in_machine(con: Concurrence, transitions: dict[str, str], **kwargs) -> StateMachine:
    outcomes = sorted(set(transitions.values()))
    top = StateMachine(outcomes, name="TOP", **kwargs)
    top.add(con.label, con, transitions)
    return top


def test_children_run_at_the_same_time_and_outcome_map_picks_the_result():
    """Both children are running at once (a barrier proves it); both done -> mapped outcome."""
    log: list[str] = []
    both = threading.Barrier(2, timeout=LIVENESS_S)
    con = Concurrence(
        ["succeeded", "failed"],
        default_outcome="failed",
        outcome_map={"succeeded": {"ARM": "done", "BASE": "done"}},
        name="MOVE",
    )
    con.add("ARM", Scripted(log, do=lambda s, ud: (both.wait(), None)[1]))
    con.add("BASE", Scripted(log, do=lambda s, ud: (both.wait(), None)[1]))
    top = in_machine(con, {"succeeded": "succeeded", "failed": "failed"})
    assert top.execute() == "succeeded"
    enters, exits = lifecycle_counts(log)
    assert enters == exits == {"ARM": 1, "BASE": 1}
    assert "ARM.exit=done" in log and "BASE.exit=done" in log


def test_default_outcome_when_no_outcome_map_entry_matches():
    """If no outcome_map entry matches the children's outcomes, default_outcome is returned."""
    con = Concurrence(
        ["succeeded", "failed"],
        default_outcome="failed",
        outcome_map={"succeeded": {"ARM": "done", "BASE": "done"}},
        name="MOVE",
    )
    con.add("ARM", Scripted([], ["done"]))
    con.add("BASE", Scripted([], ["stuck"], outcomes=["done", "stuck"]))
    assert in_machine(con, {"succeeded": "succeeded", "failed": "failed"}).execute() == "failed"


def test_first_matching_outcome_map_entry_wins():
    """outcome_map entries are tried in order; the first whose conditions all hold is chosen."""
    con = Concurrence(
        ["both", "arm", "none"],
        default_outcome="none",
        outcome_map={"arm": {"ARM": "done"}, "both": {"ARM": "done", "BASE": "done"}},
        name="MOVE",
    )
    con.add("ARM", Scripted([]))
    con.add("BASE", Scripted([]))
    top = in_machine(con, {"both": "b", "arm": "a", "none": "n"})
    assert top.execute() == "a"


def test_first_finisher_monitor_detects_a_collision_and_preempts_the_motion():
    """MONITOR finishing with ``collision`` preempts MOTION; outcome_map turns it into collision."""
    log: list[str] = []
    events = EventLog()
    motion = Scripted(log, [BLOCK], outcomes=["arrived"])

    def sense(s, ud):
        wait_for(motion.entered, "MOTION to start")
        return "collision"

    con = Concurrence(
        ["arrived", "collision"],
        default_outcome="arrived",
        outcome_map={"collision": {"MONITOR": "collision"}},
        first_finisher=True,
        name="GUARDED_MOVE",
    )
    con.add("MOTION", motion)
    con.add("MONITOR", Scripted(log, outcomes=["collision", "clear"], do=sense))
    top = StateMachine(["succeeded", "recovered"], name="TOP")
    top.add("GUARDED_MOVE", con, {"arrived": "succeeded", "collision": "RECOVER"})
    top.add("RECOVER", Scripted(log), {"done": "recovered"})
    top.add_transition_hook(events)
    assert top.execute() == "recovered"
    assert "MOTION.exit=preempted" in log and "MONITOR.exit=collision" in log
    assert log[-3:] == ["RECOVER.enter", "RECOVER.execute", "RECOVER.exit=done"]
    assert events.transitions() == [  # a concurrence reports each child once all have ended
        ("TOP/GUARDED_MOVE/MOTION", "preempted", "collision"),
        ("TOP/GUARDED_MOVE/MONITOR", "collision", "collision"),
        ("TOP/GUARDED_MOVE", "collision", "RECOVER"),
        ("TOP/RECOVER", "done", "recovered"),
    ]


def test_a_child_preempted_by_a_first_finisher_starts_clean_when_entered_again():
    """After a collision the machine retries the concurrence; the old preempt does not linger."""
    log: list[str] = []
    motion = Scripted(
        log,
        [BLOCK, "arrived"],
        outcomes=["arrived"],
        do=lambda s, ud: "stale_preempt" if s.entries == 2 and s.preempt_requested else None,
    )

    def sense(s, ud):
        if s.entries == 1:
            wait_for(motion.entered, "MOTION to start")

    con = Concurrence(
        ["arrived", "collision"],
        default_outcome="arrived",
        outcome_map={"collision": {"MONITOR": "collision"}},
        first_finisher=True,
        name="GUARDED_MOVE",
    )
    con.add("MOTION", motion)
    con.add("MONITOR", Scripted(log, ["collision", BLOCK], outcomes=["collision"], do=sense))
    top = StateMachine(["succeeded"], name="TOP")
    top.add("GUARDED_MOVE", con, {"arrived": "succeeded", "collision": "RECOVER"})
    top.add("RECOVER", Scripted(log), {"done": "GUARDED_MOVE"})
    assert top.execute() == "succeeded"
    assert [e for e in log if e.startswith("MOTION.exit")] == [
        "MOTION.exit=preempted",
        "MOTION.exit=arrived",
    ]
    assert [e for e in log if e.startswith("MONITOR.exit")] == [
        "MONITOR.exit=collision",
        "MONITOR.exit=preempted",
    ]


def test_without_first_finisher_the_concurrence_waits_for_every_child():
    """With the default policy, one child finishing does not preempt the others."""
    log: list[str] = []
    release = threading.Event()
    slow = Scripted(log, do=lambda s, ud: (wait_for(release), None)[1])

    quick_thread: list[threading.Thread] = []

    def quick_then_release(s, ud):
        wait_for(slow.entered)
        quick_thread.append(threading.current_thread())
        return None

    quick = Scripted(log, do=quick_then_release)
    con = LoggedConcurrence(log, ["done"], default_outcome="done", name="CON")
    con.add("SLOW", slow)
    con.add("QUICK", quick)
    top = in_machine(con, {"done": "succeeded"})
    seen = {}

    def release_after_quick():
        wait_for(quick.exited)
        quick_thread[0].join(LIVENESS_S)  # QUICK's thread is done, any preempt it sends included
        seen["slow_preempted"] = slow.preempt_requested
        release.set()

    t = threading.Thread(target=release_after_quick)
    t.start()
    assert top.execute() == "succeeded"
    t.join(LIVENESS_S)
    assert seen == {"slow_preempted": False}
    assert "SLOW.exit=done" in log and log[-1] == "CON.exit=done"


def test_first_finisher_list_only_the_listed_children_end_the_concurrence():
    """With first_finisher=["MONITOR"], QUICK finishing preempts no one; MONITOR finishing does."""
    log: list[str] = []
    quick_thread: list[threading.Thread] = []
    checks = {}
    motion = Scripted(log, [BLOCK], outcomes=["arrived"])
    quick = Scripted(log, do=lambda s, ud: quick_thread.append(threading.current_thread()))

    def monitor(s, ud):
        wait_for(motion.entered, "MOTION to start")
        wait_for(quick.exited, "QUICK to finish")
        quick_thread[0].join(LIVENESS_S)  # QUICK's thread has fully finished, preempts included
        checks["motion_preempted_after_quick"] = motion.preempt_requested
        return "collision"

    con = Concurrence(
        ["arrived", "collision"],
        default_outcome="arrived",
        outcome_map={"collision": {"MONITOR": "collision"}},
        first_finisher=["MONITOR"],
        name="CON",
    )
    con.add("MOTION", motion)
    con.add("QUICK", quick)
    con.add("MONITOR", Scripted(log, outcomes=["collision"], do=monitor))
    assert in_machine(con, {"arrived": "a", "collision": "c"}).execute() == "c"
    assert checks == {"motion_preempted_after_quick": False}
    assert "MOTION.exit=preempted" in log and "QUICK.exit=done" in log


def test_child_termination_cb_decides_when_to_stop_the_others():
    """child_termination_cb(outcomes so far) returning True preempts the remaining children."""
    log: list[str] = []
    seen: list[dict[str, str]] = []
    motion = Scripted(log, [BLOCK], outcomes=["arrived"])

    def cb(results: dict[str, str]) -> bool:
        seen.append(dict(results))
        return results.get("SCAN") == "found"

    def scan(s, ud):
        wait_for(motion.entered)
        return "found"

    con = Concurrence(
        ["arrived", "found"],
        default_outcome="arrived",
        outcome_map={"found": {"SCAN": "found"}},
        child_termination_cb=cb,
        name="CON",
    )
    con.add("MOTION", motion)
    con.add("SCAN", Scripted(log, outcomes=["found", "nothing"], do=scan))
    assert in_machine(con, {"arrived": "a", "found": "f"}).execute() == "f"
    assert seen[0] == {"SCAN": "found"}  # called with the outcomes so far
    assert "MOTION.exit=preempted" in log


def test_child_exception_propagates_with_its_traceback_and_siblings_are_joined():
    """The original exception escapes, traceback through the child's frame; siblings preempted."""
    log: list[str] = []
    error = ValueError("gripper jammed")
    sibling = Scripted(log, [BLOCK], outcomes=["done"])
    con = LoggedConcurrence(log, ["done"], default_outcome="done", name="CON")
    con.add("SIBLING", sibling)
    con.add("BOOM", Raiser(log, error, wait_for=sibling.entered))
    top = in_machine(con, {"done": "succeeded"})
    before = set(threading.enumerate())
    with pytest.raises(ValueError) as info:
        top.execute()
    assert info.value is error
    frames = [f.name for f in traceback.extract_tb(info.value.__traceback__)]
    assert "explode" in frames and "execute" in frames
    assert any("TOP/CON/BOOM" in note for note in getattr(info.value, "__notes__", []))
    # the sibling was preempted and has finished its lifecycle before execute() raised
    assert "SIBLING.exit=preempted" in log and "BOOM.exit=None" in log
    assert log[-1] == "CON.exit=None"
    leftover = {t for t in threading.enumerate() if t not in before and t.is_alive()}
    assert leftover == set()


def test_when_two_children_raise_the_second_error_is_attached_to_the_first():
    """Nothing is dropped: the first exception propagates and notes the other one."""
    log: list[str] = []
    both = threading.Barrier(2)

    class Meet(Raiser):
        def execute(self, ud):
            both.wait(LIVENESS_S)
            return super().execute(ud)

    con = LoggedConcurrence(log, ["done"], default_outcome="done", name="CON")
    con.add("A", Meet(log, KeyError("a")))
    con.add("B", Meet(log, OSError("b")))
    with pytest.raises((KeyError, OSError)) as info:
        in_machine(con, {"done": "succeeded"}).execute()
    notes = " ".join(info.value.__notes__)
    other = "OSError('b')" if isinstance(info.value, KeyError) else "KeyError('a')"
    assert "another concurrent child also raised" in notes and other in notes


def test_concurrent_writes_to_the_same_key_are_a_validation_error():
    """Two children declaring the same output key is concurrent_write, naming the child and key."""
    con = Concurrence(["done"], default_outcome="done", output_keys=["pose"], name="CON")
    con.add("A", Scripted([], output_keys=["pose"]))
    con.add("B", Scripted([], output_keys=["pose"]))
    top = in_machine(con, {"done": "succeeded"})
    with pytest.raises(ValidationError) as info:
        top.execute()
    [p] = [p for p in info.value.problems if p.kind == "concurrent_write"]
    assert p.path == "TOP/CON/B" and "'pose'" in p.message and "'A'" in p.message


def test_concurrent_writes_through_remapping_are_caught_too():
    """Different child keys remapped onto one concurrence key also collide."""
    con = Concurrence(["done"], default_outcome="done", output_keys=["pose"], name="CON")
    con.add("A", Scripted([], output_keys=["a_pose"]), remapping={"a_pose": "pose"})
    con.add("B", Scripted([], output_keys=["b_pose"]), remapping={"b_pose": "pose"})
    con.add("C", Scripted([], output_keys=["c_pose"]))
    kinds = [(p.kind, p.path) for p in con.problems()]
    assert kinds == [("concurrent_write", "CON/B")]


def test_children_share_inputs_and_their_outputs_reach_the_parent():
    """Children read the concurrence's inputs and each writes its own output key back."""

    def arm(s, ud):
        ud.arm_at = f"arm->{ud.goal}"

    def base(s, ud):
        ud.base_at = f"base->{ud.target}"

    con = Concurrence(
        ["done"],
        default_outcome="done",
        input_keys=["goal"],
        output_keys=["arm_at", "base_at"],
        name="CON",
    )
    con.add("ARM", Scripted([], input_keys=["goal"], output_keys=["arm_at"], do=arm))
    con.add(
        "BASE",
        Scripted([], input_keys=["target"], output_keys=["base_at"], do=base),
        remapping={"target": "goal"},
    )
    top = in_machine(
        con, {"done": "succeeded"}, input_keys=["goal"], output_keys=["arm_at", "base_at"]
    )
    ud = UserData(goal="table")
    assert top.execute(ud) == "succeeded"
    assert (ud.arm_at, ud.base_at) == ("arm->table", "base->table")


def test_a_child_cannot_read_what_a_sibling_writes():
    """Siblings run at the same time, so a read must be an input of the concurrence."""
    con = Concurrence(["done"], default_outcome="done", name="CON")
    con.add("W", Scripted([], output_keys=["k"]))
    con.add("R", Scripted([], input_keys=["k"]))
    [p] = con.problems()
    assert (p.kind, p.path) == ("unwritten_input", "CON/R") and "'k'" in p.message


def test_concurrence_structural_problems():
    """Unknown children in outcome_map / first_finisher and unreached outcomes are reported."""
    con = Concurrence(
        ["done", "never"],
        default_outcome="done",
        outcome_map={"done": {"GHOST": "done", "A": "nope"}},
        first_finisher=["PHANTOM"],
        name="CON",
    )
    con.add("A", Scripted([]))
    found = sorted((p.kind, p.path) for p in con.problems())
    assert found == [
        ("unknown_outcome", "CON/A"),
        ("unknown_target", "CON"),
        ("unknown_target", "CON"),
        ("unreached_outcome", "CON"),
    ]
