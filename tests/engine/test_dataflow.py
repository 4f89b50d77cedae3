"""Static dataflow: an input key must be written on every path that reaches its reader."""

from __future__ import annotations

import pytest

from top_app.engine import Problem, StateMachine, UserData, ValidationError

from .helpers import Scripted


def unwritten(machine) -> list[Problem]:
    return [p for p in machine.problems() if p.kind == "unwritten_input"]


def branching(left_writes: bool, right_writes: bool) -> StateMachine:
    """SENSE -left-> LEFT / -right-> RIGHT, both -> USE, which reads ``pose``."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("SENSE", Scripted([], outcomes=["left", "right"]), {"left": "LEFT", "right": "RIGHT"})
    sm.add("LEFT", Scripted([], output_keys=["pose"] if left_writes else []), {"done": "USE"})
    sm.add("RIGHT", Scripted([], output_keys=["pose"] if right_writes else []), {"done": "USE"})
    sm.add("USE", Scripted([], input_keys=["pose"]), {"done": "succeeded"})
    return sm


def test_key_written_on_one_branch_only_is_an_error_naming_state_and_key():
    """Written on LEFT but not on RIGHT: USE's read of ``pose`` is unwritten_input, with a path."""
    sm = branching(left_writes=True, right_writes=False)
    [p] = unwritten(sm)
    assert p.path == "TOP/USE"
    assert "'pose'" in p.message
    assert "SENSE -right-> RIGHT -done-> USE" in p.message  # the path on which it is missing
    with pytest.raises(ValidationError):
        sm.validate()


def test_key_written_on_the_other_branch_only_is_also_an_error():
    """The check is symmetric: written on RIGHT only, the LEFT path is the witness."""
    [p] = unwritten(branching(left_writes=False, right_writes=True))
    assert p.path == "TOP/USE" and "SENSE -left-> LEFT -done-> USE" in p.message


def test_key_written_on_both_branches_is_ok():
    """Written on every path into the reader: no problem."""
    branching(left_writes=True, right_writes=True).validate()


def test_key_written_on_neither_branch_blames_the_reader():
    """Written nowhere: still exactly one problem, at the reader."""
    [p] = unwritten(branching(left_writes=False, right_writes=False))
    assert p.path == "TOP/USE"


def test_key_written_before_the_branch_is_ok():
    """A write that dominates the branch covers both paths."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("SENSE", Scripted([], outcomes=["l", "r"], output_keys=["pose"]), {"l": "L", "r": "R"})
    sm.add("L", Scripted([]), {"done": "USE"})
    sm.add("R", Scripted([]), {"done": "USE"})
    sm.add("USE", Scripted([], input_keys=["pose"]), {"done": "succeeded"})
    sm.validate()


def test_machine_input_key_counts_as_written_at_the_start():
    """A key the machine declares as input is available to every state inside it."""
    sm = StateMachine(["succeeded"], name="TOP", input_keys=["pose"])
    sm.add("USE", Scripted([], input_keys=["pose"]), {"done": "succeeded"})
    sm.validate()
    assert sm.execute(UserData(pose=(1, 2))) == "succeeded"


def test_initial_state_reading_an_unwritten_key_is_an_error():
    """The initial state can only read the machine's input keys."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("USE", Scripted([], input_keys=["pose"]), {"done": "succeeded"})
    [p] = unwritten(sm)
    assert p.path == "TOP/USE" and "'pose'" in p.message and "initial" in p.message


def test_loop_whose_writer_comes_after_the_reader_is_an_error():
    """In READ -> WRITE -> READ, the first entry of READ has nothing written yet."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("START", Scripted([]), {"done": "READ"})
    sm.add(
        "READ",
        Scripted([], input_keys=["count"], outcomes=["more", "enough"]),
        {"more": "WRITE", "enough": "succeeded"},
    )
    sm.add("WRITE", Scripted([], output_keys=["count"]), {"done": "READ"})
    [p] = unwritten(sm)
    assert p.path == "TOP/READ" and "'count'" in p.message
    assert "START -done-> READ" in p.message


def test_loop_whose_writer_comes_before_the_loop_is_ok():
    """WRITE -> READ <-> STEP: every path into READ passes WRITE."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("WRITE", Scripted([], output_keys=["count"]), {"done": "READ"})
    sm.add(
        "READ",
        Scripted([], input_keys=["count"], outcomes=["more", "enough"]),
        {"more": "STEP", "enough": "succeeded"},
    )
    sm.add("STEP", Scripted([]), {"done": "READ"})
    sm.validate()


def test_loop_back_to_the_initial_state_that_writes_is_ok():
    """A loop back to an initial writer keeps the key written for the states after it."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("SCAN", Scripted([], output_keys=["cards"]), {"done": "PICK"})
    sm.add(
        "PICK",
        Scripted([], input_keys=["cards"], outcomes=["next", "done"]),
        {"next": "SCAN", "done": "succeeded"},
    )
    sm.validate()


def test_nested_machine_input_keys_must_be_written_in_the_parent():
    """A nested machine reads its input keys: the parent must write them on every path first."""
    sub = StateMachine(["ok"], name="PICK", input_keys=["target"])
    sub.add("DESCEND", Scripted([], input_keys=["target"]), {"done": "ok"})
    top = StateMachine(["succeeded"], name="TOP")
    top.add("SENSE", Scripted([], outcomes=["seen", "blind"]), {"seen": "LOCATE", "blind": "GUESS"})
    top.add("LOCATE", Scripted([], output_keys=["target"]), {"done": "PICK"})
    top.add("GUESS", Scripted([]), {"done": "PICK"})
    top.add("PICK", sub, {"ok": "succeeded"})
    [p] = unwritten(top)
    assert p.path == "TOP/PICK" and "'target'" in p.message
    assert "SENSE -blind-> GUESS -done-> PICK" in p.message


def test_inside_a_nested_machine_only_its_input_keys_are_available():
    """A parent's key does not flow into a nested machine unless it declares it as input."""
    sub = StateMachine(["ok"], name="PICK")
    sub.add("DESCEND", Scripted([], input_keys=["target"]), {"done": "ok"})
    top = StateMachine(["succeeded"], name="TOP")
    top.add("SENSE", Scripted([], output_keys=["target"]), {"done": "PICK"})
    top.add("PICK", sub, {"ok": "succeeded"})
    [p] = unwritten(top)
    assert p.path == "TOP/PICK/DESCEND" and "'target'" in p.message


def test_nested_machine_output_keys_count_as_writes_in_the_parent():
    """A nested machine's output key is written for the parent's next states."""
    sub = StateMachine(["ok"], name="PICK", output_keys=["grasp"])
    sub.add("SUCK", Scripted([], output_keys=["grasp"]), {"done": "ok"})
    top = StateMachine(["succeeded"], name="TOP")
    top.add("PICK", sub, {"ok": "PLACE"})
    top.add("PLACE", Scripted([], input_keys=["grasp"]), {"done": "succeeded"})
    top.validate()


def test_remapped_read_is_checked_against_the_parent_key():
    """A read of ``goal`` remapped to ``pose`` needs ``pose`` written; the problem names both."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("SENSE", Scripted([], outcomes=["l", "r"]), {"l": "L", "r": "R"})
    sm.add("L", Scripted([], output_keys=["pose"]), {"done": "MOVE"})
    sm.add("R", Scripted([], output_keys=["goal"]), {"done": "MOVE"})  # the wrong parent key
    sm.add(
        "MOVE", Scripted([], input_keys=["goal"]), {"done": "succeeded"}, remapping={"goal": "pose"}
    )
    [p] = unwritten(sm)
    assert p.path == "TOP/MOVE"
    assert "'goal' (remapped to 'pose')" in p.message


def test_remapped_write_satisfies_a_read_of_the_parent_key():
    """A child writing ``out`` remapped to ``pose`` provides ``pose`` to a later reader."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("SENSE", Scripted([], output_keys=["out"]), {"done": "MOVE"}, remapping={"out": "pose"})
    sm.add("MOVE", Scripted([], input_keys=["pose"]), {"done": "succeeded"})
    sm.validate()
    # Without the remapping the same machine is rejected: the remapping is what makes it valid.
    bare = StateMachine(["succeeded"], name="TOP")
    bare.add("SENSE", Scripted([], output_keys=["out"]), {"done": "MOVE"})
    bare.add("MOVE", Scripted([], input_keys=["pose"]), {"done": "succeeded"})
    assert [p.path for p in unwritten(bare)] == ["TOP/MOVE"]
