"""Children that run at the same time, each in its own thread.

Typical use in TOP: a motion and a monitor side by side ("stop the arm when a collision is
sensed"). With a first-finisher policy, the child that finishes first preempts the others. An
exception in any child preempts the rest and is re-raised, with its own traceback, once all
threads have stopped: nothing is left running and nothing is swallowed.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from top_app.engine.container import Container
from top_app.engine.errors import Problem
from top_app.engine.state import PREEMPTED, State
from top_app.engine.userdata import UserData

TerminationCallback = Callable[[dict[str, str]], bool]


class Concurrence(Container):
    """``Concurrence(outcomes, default_outcome, outcome_map={outcome: {child: child_outcome}})``.

    After every child has ended, the first entry of ``outcome_map`` whose child outcomes all
    match gives the result; otherwise ``default_outcome``. A preempt of the Concurrence itself
    gives ``preempted``. ``first_finisher=True`` (or a collection of child labels) preempts the
    other children as soon as one (of those) ends; ``child_termination_cb(outcomes_so_far)``
    returning True does the same under any rule you like.
    """

    def __init__(
        self,
        outcomes: Iterable[str],
        default_outcome: str,
        outcome_map: Mapping[str, Mapping[str, str]] | None = None,
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
        *,
        first_finisher: bool | Iterable[str] = False,
        child_termination_cb: TerminationCallback | None = None,
        name: str = "CONCURRENCE",
        clock: Any = None,
    ) -> None:
        super().__init__(outcomes, input_keys, output_keys, name=name, clock=clock)
        self._default = default_outcome
        self._outcome_map = {k: dict(v) for k, v in (outcome_map or {}).items()}
        if isinstance(first_finisher, bool):
            self._finishers: frozenset[str] | None = None if first_finisher else frozenset()
        else:
            self._finishers = frozenset(first_finisher)
        self._termination_cb = child_termination_cb

    def add(self, label: str, state: State, remapping: Mapping[str, str] | None = None) -> State:
        self._adopt(label, state, remapping)
        return state

    # -- running --------------------------------------------------------------------------------
    def _preempt_children(self) -> None:
        with self._lock:
            for child in self._active.values():
                child.request_preempt()

    def _ends_all(self, label: str, outcome: str, results: dict[str, str]) -> bool:
        if outcome == PREEMPTED:
            return False
        if self._finishers is None or label in self._finishers:
            return True
        return bool(self._termination_cb and self._termination_cb(dict(results)))

    def _execute_children(self, local: UserData) -> str:
        results: dict[str, str] = {}
        errors: list[BaseException] = []
        guard = threading.Lock()
        started: list[tuple[str, State]] = []
        for label in self._children:
            child = self._enter_child(label)
            if child is None:
                break
            started.append((label, child))
        if len(started) < len(self._children):  # preempted while starting: start nothing
            for label, _ in started:
                self._leave_child(label)
                self._children[label]._end()
            return PREEMPTED

        def run(label: str, child: State) -> None:
            try:
                outcome = self._run_child(child, local)
            except BaseException as exc:
                exc.add_note(f"raised in concurrent child {child.path!r}")
                with guard:
                    errors.append(exc)
                self._leave_child(label)
                self._preempt_children()
                return
            self._leave_child(label)
            with guard:
                results[label] = outcome
                stop = self._ends_all(label, outcome, results)
            if stop:
                self._preempt_children()

        threads = [
            threading.Thread(target=run, args=(label, child), name=child.path, daemon=True)
            for label, child in started
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        if errors:
            first = errors[0]
            for other in errors[1:]:
                first.add_note(f"another concurrent child also raised: {other!r}")
            raise first
        preempted = self.preempt_requested
        outcome = PREEMPTED if preempted else self._resolve(results)
        now = self.clock.now()
        for label in self._children:
            self._emit("transition", now, label, results[label], outcome)
        return outcome

    def _resolve(self, results: Mapping[str, str]) -> str:
        for outcome, required in self._outcome_map.items():
            if all(results.get(label) == want for label, want in required.items()):
                return outcome
        return self._default

    # -- validation -------------------------------------------------------------------------------
    def _own_problems(self) -> list[Problem]:
        problems: list[Problem] = []
        if not self._children:
            problems.append(Problem("empty", self.path, "the concurrence has no children"))
        if self._default not in self._outcomes:
            problems.append(
                Problem(
                    "unknown_outcome",
                    self.path,
                    f"default outcome {self._default!r} is not declared",
                )
            )
        for outcome, required in self._outcome_map.items():
            if outcome not in self._outcomes:
                problems.append(
                    Problem(
                        "unknown_outcome", self.path, f"outcome_map key {outcome!r} is not declared"
                    )
                )
            for label, want in required.items():
                child = self._children.get(label)
                if child is None:
                    problems.append(
                        Problem(
                            "unknown_target",
                            self.path,
                            f"outcome_map[{outcome!r}] names unknown child {label!r}",
                        )
                    )
                elif want not in child.outcomes:
                    problems.append(
                        Problem(
                            "unknown_outcome",
                            child.path,
                            f"outcome_map[{outcome!r}] expects {want!r}, "
                            f"which the child does not declare",
                        )
                    )
        for label in self._finishers or ():
            if label not in self._children:
                problems.append(
                    Problem(
                        "unknown_target", self.path, f"first_finisher names unknown child {label!r}"
                    )
                )
        mapped = {self._default, *self._outcome_map}
        problems += [
            Problem("unreached_outcome", self.path, f"outcome {o!r} is reached by no rule")
            for o in self._outcomes
            if o != PREEMPTED and o not in mapped
        ]
        writers: dict[str, str] = {}
        for label, child in self._children.items():
            for key in sorted(self._reads(label) - set(self.input_keys)):
                problems.append(
                    Problem(
                        "unwritten_input",
                        child.path,
                        f"reads {key!r}, which is not an input key of the concurrence "
                        f"{self.path!r} (siblings run at the same time and cannot provide it)",
                    )
                )
            for key in sorted(self._writes(label)):
                if key in writers:
                    problems.append(
                        Problem(
                            "concurrent_write",
                            child.path,
                            f"writes {key!r}, which sibling {writers[key]!r} writes too",
                        )
                    )
                writers.setdefault(key, label)
        problems.extend(self._unwritten_outputs())
        return problems

    def describe(self) -> dict[str, Any]:
        data = super().describe()
        data["default_outcome"] = self._default
        data["outcome_map"] = {k: dict(v) for k, v in self._outcome_map.items()}
        data["first_finisher"] = (
            True if self._finishers is None else sorted(self._finishers) or False
        )
        return data
