"""The TOP machine's dataflow is checked before anything runs: each state declares the task
keys it reads and writes, and ``validate()`` reports a read that some path leaves unwritten.

The tests edit the shipped wiring (``states/top_machine.py``) one line at a time, as a user
extending the machine might, and build the edited machine: the mistake must be reported by
``validate()``, naming the state and the key, before a single worker runs.
"""

from __future__ import annotations

import types
from pathlib import Path

import pytest
from scripted import context, task

import states.top_machine
from states.find import FindObject
from states.task import START_KEYS, TASK_KEYS
from top_app.engine.errors import InputMutationError, UserDataError, ValidationError
from top_app.menu.runs import one_state_machine

SOURCE = Path(states.top_machine.__file__).read_text()
WIRING = [line for line in SOURCE.splitlines() if "remapping=" in line]


def edited(old: str, new: str = "") -> types.ModuleType:
    """``states/top_machine.py`` with the line ``old`` replaced by ``new`` (deleted if empty)."""
    lines = SOURCE.splitlines(keepends=True)
    hits = [i for i, line in enumerate(lines) if line.strip() == old.strip()]
    assert len(hits) == 1, f"{old!r} is not one line of the wiring"
    lines[hits[0]] = new + "\n" if new else ""
    module = types.ModuleType("edited_top_machine")
    exec(compile("".join(lines), "edited_top_machine.py", "exec"), module.__dict__)
    return module


def problems(module: types.ModuleType) -> list[str]:
    machine = module.build_mission_machine(context())
    with pytest.raises(ValidationError) as raised:
        machine.validate()
    return [str(p) for p in raised.value.problems]


def test_the_shipped_machines_pass_validation() -> None:
    for build in (
        states.top_machine.build_top_machine,
        states.top_machine.build_task_machine,
        states.top_machine.build_mission_machine,
    ):
        assert build(context()).problems() == []


@pytest.mark.parametrize("line", WIRING, ids=[w.split(":")[1].strip(' "},') for w in WIRING])
def test_deleting_a_remapping_line_is_reported_before_the_run(line: str) -> None:
    """Without its remapping, the state counts in ``retries``, which no task starts with."""
    found = problems(edited(line))
    assert len(found) == 1, found
    assert "reads 'retries', which is not written on every path that reaches it" in found[0]
    label = "PICK_OBJECT" if "pick_retries" in line else "MOVE_TO_LAST_VIEWPOINT"
    assert f"TOP/{label}" in found[0]


def test_a_pick_wired_before_any_find_is_reported_with_the_path() -> None:
    """A viewpoint reached straight into PICK_OBJECT: nothing has found an object to pick."""
    line = next(w for w in SOURCE.splitlines() if '"reached": "FIND_OBJECT",' in w)
    found = problems(edited(line, line.replace("FIND_OBJECT", "PICK_OBJECT")))
    pick = [p for p in found if "PICK_OBJECT" in p and "'find'" in p]
    assert pick and "MOVE_TO_NEXT_VIEWPOINT -reached-> PICK_OBJECT" in pick[0], found


def test_a_task_key_the_machine_does_not_start_with_is_reported() -> None:
    """The TOP machine starts from START_KEYS; with one dropped, its readers are named."""
    line = next(w for w in SOURCE.splitlines() if "input_keys=START_KEYS" in w)
    new = line.replace("input_keys=START_KEYS", 'input_keys=[k for k in START_KEYS if k != "then"]')
    found = problems(edited(line, new))
    readers = {p.split(":")[0].split("/")[-1] for p in found if "'then'" in p}
    assert {"FIND_OBJECT", "MOVE_TO_DROP_POINT"} <= readers, found


def test_keys_are_the_tasks_own() -> None:
    """Every key a TOP state reads or writes, after its remapping, is a key of the task."""
    top = states.top_machine.build_top_machine(context())
    for label, child in top.children.items():
        remap = top.remapping_of(label)
        used = {remap.get(k, k) for k in (*child.input_keys, *child.output_keys)}
        assert used <= set(TASK_KEYS), (label, used - set(TASK_KEYS))
    assert set(top.input_keys) == set(START_KEYS)


def test_a_state_that_changes_what_it_may_only_read_is_caught() -> None:
    """FIND_OBJECT may only read the places ruled out; a state that changed them in place
    is stopped at its exit, not left to change the task silently."""

    class Meddles(FindObject):
        def step(self, ud):
            ud.ruled_out.append((0.0, 0.0, 0.0))
            return "not_found"

    ud = task(ruled_out=[(1.0, 0.0, 0.7)])
    with pytest.raises(InputMutationError, match="'ruled_out', an input-only key"):
        one_state_machine("FIND_OBJECT", Meddles(context()), None).execute(ud)


def test_reading_an_undeclared_key_raises() -> None:
    """A state may read only what it declares: a stray read is an error, not a silent None."""

    class Peeks(FindObject):
        def step(self, ud):
            return "found" if ud.pick is None else "not_found"

    ud = task()
    with pytest.raises(UserDataError, match="'pick', which is not among its input keys"):
        one_state_machine("FIND_OBJECT", Peeks(context()), None).execute(ud)


def test_the_paths_a_mission_hook_tells_tasks_by_are_the_machines() -> None:
    """The report's hook knows a task's events by TASK_PATH, TOP_PATH and FILE_STATES."""
    mission = states.top_machine.build_mission_machine(context())
    task = mission.children["EACH_TASK"].children["TASK"]
    assert task.path == states.top_machine.TASK_PATH
    assert task.children["TOP"].path == states.top_machine.TOP_PATH
    assert task.children["BIN"].path == states.top_machine.BIN_PATH
    assert task.children["TWO_STAGE"].path == states.top_machine.TWO_STAGE_PATH
    machines = ("PREPARE", "TOP", "BIN", "TWO_STAGE")
    files = {label for label in task.children if label not in machines}
    assert files == states.top_machine.FILE_STATES
