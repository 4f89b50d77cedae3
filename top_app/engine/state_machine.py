"""The hierarchical state machine: labelled children connected by outcome transitions."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from top_app.engine.container import Container
from top_app.engine.dataflow import describe_path, must_written, witness_path
from top_app.engine.errors import Problem
from top_app.engine.state import PREEMPTED, State
from top_app.engine.userdata import UserData


class StateMachine(Container):
    """``sm.add(label, state, transitions={outcome: target}, remapping={child_key: key})``.

    A target is a sibling's label or one of this machine's outcomes. The first state added is
    the initial one unless ``initial=`` (here or in :meth:`add`) says otherwise. ``preempted``
    needs no transition: a preempted child always makes the machine return ``preempted``.

    ``when_preempted(local)``, if given, is called with the machine's own blackboard when it is
    preempted, before it returns: what a preempted run knew (a task's record) can be left in
    its output keys, which are copied out as on any return. It is not a state: it must be
    quick, it is not itself preempted, and nothing maps its result.
    """

    def __init__(
        self,
        outcomes: Iterable[str],
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
        *,
        initial: str | None = None,
        name: str = "SM",
        clock: Any = None,
        when_preempted: Callable[[UserData], None] | None = None,
    ) -> None:
        super().__init__(outcomes, input_keys, output_keys, name=name, clock=clock)
        self._initial = initial
        self._when_preempted = when_preempted
        self._transitions: dict[str, dict[str, str]] = {}

    def add(
        self,
        label: str,
        state: State,
        transitions: Mapping[str, str] | None = None,
        remapping: Mapping[str, str] | None = None,
        *,
        initial: bool = False,
    ) -> State:
        """Add a child; returns it so a caller can keep a handle."""
        trans = dict(transitions or {})
        if PREEMPTED in trans:
            raise ValueError(
                f"{self.path}: add({label!r}): 'preempted' cannot be mapped; it always "
                f"propagates to the container"
            )
        self._adopt(label, state, remapping)
        self._transitions[label] = trans
        if initial or self._initial is None:
            self._initial = label
        return state

    @property
    def initial(self) -> str | None:
        return self._initial

    @property
    def transitions(self) -> dict[str, dict[str, str]]:
        return {label: dict(t) for label, t in self._transitions.items()}

    # -- running --------------------------------------------------------------------------------
    def _execute_children(self, local: UserData) -> str:
        outcome = self._run_children(local)
        if outcome == PREEMPTED and self._when_preempted is not None:
            self._when_preempted(local)
        return outcome

    def _run_children(self, local: UserData) -> str:
        clock = self.clock
        label = self._initial
        assert label is not None  # validate() guarantees it
        while True:
            outcome = self._step(label, local)
            if outcome == PREEMPTED:
                return PREEMPTED
            target = self._transitions[label][outcome]
            if target not in self._outcomes and self.preempt_requested:
                # preempted between states: the next state never starts, and the event says so
                self._emit("transition", clock.now(), label, outcome, PREEMPTED)
                return PREEMPTED
            self._emit("transition", clock.now(), label, outcome, target)
            if target in self._outcomes:
                return target
            label = target

    # -- validation -------------------------------------------------------------------------------
    def _edges(self) -> list[tuple[str, str, str]]:
        return [
            (label, outcome, target)
            for label, trans in self._transitions.items()
            for outcome, target in trans.items()
            if target in self._children
        ]

    def _own_problems(self) -> list[Problem]:
        problems: list[Problem] = []
        if not self._children:
            return [Problem("empty", self.path, "the machine has no states")]
        if self._initial not in self._children:
            problems.append(
                Problem(
                    "unknown_initial", self.path, f"initial state {self._initial!r} is not a child"
                )
            )
            return problems
        for label, child in self._children.items():
            trans = self._transitions[label]
            for outcome in child.outcomes:
                if outcome != PREEMPTED and outcome not in trans:
                    problems.append(
                        Problem(
                            "unmapped_outcome",
                            child.path,
                            f"outcome {outcome!r} is mapped nowhere (add it to the transitions)",
                        )
                    )
            for outcome, target in trans.items():
                if outcome not in child.outcomes:
                    problems.append(
                        Problem(
                            "unknown_outcome",
                            child.path,
                            f"transition for {outcome!r}, which the state does not declare "
                            f"(declared: {', '.join(child.outcomes)})",
                        )
                    )
                if target not in self._children and target not in self._outcomes:
                    problems.append(
                        Problem(
                            "unknown_target",
                            child.path,
                            f"outcome {outcome!r} goes to {target!r}, which is neither a state "
                            f"label here nor an outcome of {self.path!r}",
                        )
                    )
        problems.extend(self._reachability_problems())
        problems.extend(self._dataflow_problems())
        problems.extend(self._unwritten_outputs())
        return problems

    def _reachability_problems(self) -> list[Problem]:
        seen = {self._initial}
        reached_outcomes: set[str] = set()
        queue = deque([self._initial])
        while queue:
            label = queue.popleft()
            for target in self._transitions[label].values():
                if target in self._children and target not in seen:
                    seen.add(target)
                    queue.append(target)
                elif target in self._outcomes:
                    reached_outcomes.add(target)
        problems = [
            Problem(
                "unreachable_state",
                child.path,
                f"no path from the initial state {self._initial!r} reaches it",
            )
            for label, child in self._children.items()
            if label not in seen
        ]
        problems += [
            Problem(
                "unreached_outcome",
                self.path,
                f"container outcome {outcome!r} is reached by no path",
            )
            for outcome in self._outcomes
            if outcome != PREEMPTED and outcome not in reached_outcomes
        ]
        return problems

    def _dataflow_problems(self) -> list[Problem]:
        writes = {label: self._writes(label) for label in self._children}
        edges = self._edges()
        avail = must_written(self._initial, edges, writes, set(self.input_keys))
        problems = []
        for label, child in self._children.items():
            for key in sorted(self._reads(label) - avail[label]):
                path = witness_path(self._initial, label, key, edges, writes)
                local = next((k for k, v in self._remappings[label].items() if v == key), key)
                shown = repr(local) if local == key else f"{local!r} (remapped to {key!r})"
                problems.append(
                    Problem(
                        "unwritten_input",
                        child.path,
                        f"reads {shown}, which is not written on every path that reaches it, "
                        f"e.g. {describe_path(self._initial, path)}; write it in an earlier "
                        f"state or declare it an input key of {self.path!r}",
                    )
                )
        return problems

    def describe(self) -> dict[str, Any]:
        data = super().describe()
        data["initial"] = self._initial
        for label, entry in data["children"].items():
            entry["transitions"] = dict(self._transitions[label])
        return data
