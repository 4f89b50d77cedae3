"""Userdata: declared keys are enforced, inputs are read-only, remapping composes level by level."""

from __future__ import annotations

import pytest

from top_app.engine import (
    InputMutationError,
    StateMachine,
    StateView,
    UserData,
    UserDataError,
)

from .helpers import Scripted


def one_state(state, **machine_kwargs) -> StateMachine:
    sm = StateMachine(["succeeded"], name="TOP", **machine_kwargs)
    sm.add("A", state, {"done": "succeeded"})
    return sm


def test_userdata_is_a_blackboard_with_item_and_attribute_access():
    """``ud["k"]`` and ``ud.k`` are the same; a missing key raises UserDataError (a KeyError)."""
    ud = UserData({"a": 1}, b=2)
    ud.c = 3
    assert (ud["a"], ud.b, ud["c"]) == (1, 2, 3)
    assert dict(ud) == {"a": 1, "b": 2, "c": 3}
    with pytest.raises(UserDataError) as info:
        ud["missing"]
    assert isinstance(info.value, KeyError)
    assert "'missing'" in str(info.value)


def test_reading_an_undeclared_key_raises():
    """A state reading a key it did not declare as input gets UserDataError naming state and key."""
    seen = []
    sm = one_state(Scripted([], do=lambda s, ud: seen.append(ud["secret"])), input_keys=["secret"])
    with pytest.raises(UserDataError) as info:
        sm.execute(UserData(secret=42))
    assert "'TOP/A'" in str(info.value) and "'secret'" in str(info.value)
    assert seen == []


def test_attribute_read_of_an_undeclared_key_raises_too():
    """``ud.secret`` is checked exactly like ``ud["secret"]``."""
    sm = one_state(Scripted([], do=lambda s, ud: ud.secret), input_keys=["secret"])
    with pytest.raises(UserDataError):
        sm.execute(UserData(secret=42))


def test_writing_an_undeclared_key_raises_instead_of_being_dropped():
    """A write to a key that is not an output key raises UserDataError naming state and key."""

    def write(s, ud):
        ud["result"] = 1

    sm = one_state(Scripted([], do=write))
    with pytest.raises(UserDataError) as info:
        sm.execute()
    assert "'TOP/A'" in str(info.value) and "'result'" in str(info.value)


def test_writing_an_input_only_key_raises():
    """A state cannot assign a key it only declared as input."""

    def write(s, ud):
        ud.pose = "elsewhere"

    ud = UserData(pose="here")
    sm = one_state(Scripted([], input_keys=["pose"], do=write), input_keys=["pose"])
    with pytest.raises(UserDataError, match="input-only"):
        sm.execute(ud)
    assert ud.pose == "here"


def test_in_place_mutation_of_an_input_only_list_is_detected_after_the_state_runs():
    """Appending to a list read as input-only raises InputMutationError once the state exited."""
    log: list[str] = []

    def mutate(s, ud):
        ud.cards.append("joker")

    sm = one_state(Scripted(log, input_keys=["cards"], do=mutate), input_keys=["cards"])
    with pytest.raises(InputMutationError) as info:
        sm.execute(UserData(cards=["ace"]))
    assert "'TOP/A'" in str(info.value) and "'cards'" in str(info.value)
    assert log == ["A.enter", "A.execute", "A.exit=done"]  # detected after the lifecycle ended


def test_in_place_mutation_of_a_declared_output_key_is_allowed():
    """A key declared as input and output may be changed in place."""

    def mutate(s, ud):
        ud.cards.append("joker")

    ud = UserData(cards=["ace"])
    sm = one_state(
        Scripted([], input_keys=["cards"], output_keys=["cards"], do=mutate),
        input_keys=["cards"],
        output_keys=["cards"],
    )
    assert sm.execute(ud) == "succeeded"
    assert ud.cards == ["ace", "joker"]


def test_reading_a_declared_key_nothing_wrote_raises_at_run_time():
    """A declared writer that did not write leaves the reader a clear UserDataError."""
    sm = StateMachine(["succeeded"], name="TOP")
    sm.add("LAZY", Scripted([], output_keys=["pose"]), {"done": "USE"})
    sm.add(
        "USE", Scripted([], input_keys=["pose"], do=lambda s, ud: ud.pose), {"done": "succeeded"}
    )
    with pytest.raises(UserDataError, match="nothing has written it yet"):
        sm.execute()


def test_get_and_contains_on_a_view():
    """``key in ud`` and ``ud.get`` see only declared input keys that have a value."""
    store = UserData(a=1, b=2)
    view = StateView(store, "TOP/A", input_keys=["a", "z"], output_keys=[])
    assert "a" in view and "b" not in view and "z" not in view
    assert view.get("a") == 1 and view.get("z", "dflt") == "dflt"


def test_execute_requires_the_root_input_keys():
    """Running a machine without a value for one of its input keys fails before any state runs."""
    log: list[str] = []
    sm = one_state(Scripted(log, input_keys=["pose"]), input_keys=["pose"])
    with pytest.raises(UserDataError, match="pose"):
        sm.execute(UserData())
    assert log == []


def test_remapping_composes_two_levels_deep_for_reads():
    """TOP's ``world_pose`` -> PICK's ``target`` -> DESCEND's ``goal``: the leaf reads the value."""
    seen = []
    descend = Scripted([], input_keys=["goal"], do=lambda s, ud: seen.append(ud.goal))
    pick = StateMachine(["ok"], name="PICK", input_keys=["target"])
    pick.add("DESCEND", descend, {"done": "ok"}, remapping={"goal": "target"})
    top = StateMachine(["succeeded"], name="TOP", input_keys=["world_pose"])
    top.add("PICK", pick, {"ok": "succeeded"}, remapping={"target": "world_pose"})
    assert top.execute(UserData(world_pose=(0.4, 0.1))) == "succeeded"
    assert seen == [(0.4, 0.1)]


def test_remapping_composes_two_levels_deep_for_writes():
    """SUCK's ``result`` -> PICK's ``grasp`` -> TOP's ``final_grasp``; no other name leaks out."""

    def write(s, ud):
        ud.result = "sealed"

    suck = Scripted([], output_keys=["result"], do=write)
    pick = StateMachine(["ok"], name="PICK", output_keys=["grasp"])
    pick.add("SUCK", suck, {"done": "ok"}, remapping={"result": "grasp"})
    top = StateMachine(["succeeded"], name="TOP", output_keys=["final_grasp"])
    top.add("PICK", pick, {"ok": "succeeded"}, remapping={"grasp": "final_grasp"})
    ud = UserData()
    assert top.execute(ud) == "succeeded"
    assert dict(ud) == {"final_grasp": "sealed"}


def test_remapping_three_levels_read_modify_write():
    """A counter read and written through three remapped levels arrives back in the root."""

    def bump(s, ud):
        ud.n = ud.n + 1

    inner = StateMachine(["ok"], name="INNER", input_keys=["k"], output_keys=["k"])
    inner.add(
        "BUMP",
        Scripted([], input_keys=["n"], output_keys=["n"], do=bump),
        {"done": "ok"},
        remapping={"n": "k"},
    )
    mid = StateMachine(["ok"], name="MID", input_keys=["m"], output_keys=["m"])
    mid.add("INNER", inner, {"ok": "ok"}, remapping={"k": "m"})
    top = StateMachine(["succeeded"], name="TOP", input_keys=["count"], output_keys=["count"])
    top.add("MID", mid, {"ok": "AGAIN"}, remapping={"m": "count"})
    top.add(
        "AGAIN",
        Scripted(
            [],
            input_keys=["count"],
            output_keys=["count"],
            do=lambda s, ud: setattr(ud, "count", ud.count * 10),
        ),
        {"done": "succeeded"},
    )
    ud = UserData(count=4)
    top.execute(ud)
    assert ud.count == 50


def test_nested_machine_output_keys_are_copied_back_to_the_parent():
    """A value written inside PICK, declared as PICK's output, is readable by TOP's next state."""
    seen = []
    pick = StateMachine(["ok"], name="PICK", output_keys=["grasp"])
    pick.add(
        "SUCK",
        Scripted([], output_keys=["grasp"], do=lambda s, ud: setattr(ud, "grasp", "firm")),
        {"done": "ok"},
    )
    top = StateMachine(["succeeded"], name="TOP")
    top.add("PICK", pick, {"ok": "PLACE"})
    top.add(
        "PLACE",
        Scripted([], input_keys=["grasp"], do=lambda s, ud: seen.append(ud.grasp)),
        {"done": "succeeded"},
    )
    top.execute()
    assert seen == ["firm"]


def test_nested_machine_internal_keys_do_not_leak_into_the_parent():
    """A key PICK writes internally (not an output) leaves the parent's same-named key untouched."""
    seen = []
    pick = StateMachine(["ok"], name="PICK", output_keys=["grasp"])
    pick.add(
        "PLAN",
        Scripted([], output_keys=["scratch"], do=lambda s, ud: setattr(ud, "scratch", "inner")),
        {"done": "SUCK"},
    )
    pick.add(
        "SUCK",
        Scripted(
            [],
            input_keys=["scratch"],
            output_keys=["grasp"],
            do=lambda s, ud: setattr(ud, "grasp", ud.scratch + "-grasp"),
        ),
        {"done": "ok"},
    )
    top = StateMachine(["succeeded"], name="TOP", input_keys=["scratch"], output_keys=["grasp"])
    top.add("PICK", pick, {"ok": "CHECK"})
    top.add(
        "CHECK",
        Scripted([], input_keys=["scratch"], do=lambda s, ud: seen.append(ud.scratch)),
        {"done": "succeeded"},
    )
    ud = UserData(scratch="outer")
    top.execute(ud)
    assert seen == ["outer"]
    assert dict(ud) == {"scratch": "outer", "grasp": "inner-grasp"}


def test_root_only_writes_back_its_output_keys():
    """Keys written inside the root machine but not declared as its outputs stay inside."""
    sm = StateMachine(["succeeded"], name="TOP", output_keys=["result"])
    sm.add(
        "A",
        Scripted([], output_keys=["tmp"], do=lambda s, ud: setattr(ud, "tmp", 1)),
        {"done": "B"},
    )
    sm.add(
        "B",
        Scripted(
            [],
            input_keys=["tmp"],
            output_keys=["result"],
            do=lambda s, ud: setattr(ud, "result", ud.tmp + 1),
        ),
        {"done": "succeeded"},
    )
    ud = UserData()
    sm.execute(ud)
    assert dict(ud) == {"result": 2}


def test_a_plain_dict_works_as_root_userdata():
    """execute() accepts any mutable mapping and writes the outputs into it."""
    sm = one_state(
        Scripted(
            [], input_keys=["x"], output_keys=["y"], do=lambda s, ud: setattr(ud, "y", ud.x * 2)
        ),
        input_keys=["x"],
        output_keys=["y"],
    )
    ud = {"x": 21}
    sm.execute(ud)
    assert ud == {"x": 21, "y": 42}
