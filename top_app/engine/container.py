"""What every container shares: children, remapping, preemption forwarding, hooks, validation.

A container is a state, so containers nest to any depth. Each run gets a fresh local
blackboard into which the container's declared input keys are copied through its own view, and
from which its output keys are copied back, so remapping composes level by level and a
container entered again after a preempt starts clean.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from top_app.engine.errors import Problem, UserDataError, ValidationError
from top_app.engine.events import EventKind, Hook, MachineEvent
from top_app.engine.state import PREEMPTED, State
from top_app.engine.userdata import StateView, UserData


class Container(State):
    """Base class of StateMachine, Concurrence and Iterator; not used on its own."""

    def __init__(
        self,
        outcomes: Iterable[str],
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
        *,
        name: str | None = None,
        clock: Any = None,
    ) -> None:
        super().__init__(outcomes, input_keys, output_keys)
        if name is not None:
            if not isinstance(name, str) or not name or "/" in name:
                raise ValueError(
                    f"container name must be a non-empty string without '/', got {name!r}"
                )
            self._label = name
        self._clock = clock
        self._children: dict[str, State] = {}
        self._remappings: dict[str, dict[str, str]] = {}
        self._active: dict[str, State] = {}
        self._hooks: dict[str, list[Hook]] = {"start": [], "transition": [], "end": []}
        self._validated = False

    # -- building -------------------------------------------------------------------------------
    def _adopt(self, label: str, state: State, remapping: Mapping[str, str] | None) -> None:
        where = f"{self.path}: add({label!r})"
        if not isinstance(label, str) or not label or "/" in label:
            raise ValueError(f"{where}: a label must be a non-empty string without '/'")
        if label in self._children:
            raise ValueError(f"{where}: label already used in this container")
        if label in self.outcomes:
            raise ValueError(f"{where}: label equals one of the container's outcomes")
        if not isinstance(state, State):
            raise TypeError(f"{where}: expected a State, got {type(state).__name__}")
        if state._parent is not None or state is self:
            raise ValueError(f"{where}: this state instance already belongs to {state.path!r}")
        remap = dict(remapping or {})
        for k, v in remap.items():
            if not (isinstance(k, str) and isinstance(v, str) and k and v):
                raise ValueError(
                    f"{where}: remapping entries must be non-empty strings: {k!r}: {v!r}"
                )
        state._parent = self
        state._label = label
        self._children[label] = state
        self._remappings[label] = remap
        self._invalidate()

    def _invalidate(self) -> None:
        node: State | None = self
        while isinstance(node, Container):
            node._validated = False
            node = node._parent

    @property
    def children(self) -> dict[str, State]:
        """Children by label, in the order they were added (a copy)."""
        return dict(self._children)

    def remapping_of(self, label: str) -> dict[str, str]:
        return dict(self._remappings[label])

    # -- hooks --------------------------------------------------------------------------------
    def add_start_hook(self, hook: Hook) -> None:
        """``hook(event)`` when this container or any container inside it starts."""
        self._hooks["start"].append(hook)

    def add_transition_hook(self, hook: Hook) -> None:
        """``hook(event)`` on every transition here or in any nested container.

        Children of a Concurrence run in threads, so a hook may be called from them.
        """
        self._hooks["transition"].append(hook)

    def add_end_hook(self, hook: Hook) -> None:
        """``hook(event)`` when this container or any container inside it ends."""
        self._hooks["end"].append(hook)

    def add_hook(self, hook: Hook) -> None:
        """One hook for start, transition and end events alike."""
        for hooks in self._hooks.values():
            hooks.append(hook)

    def _emit(
        self,
        kind: EventKind,
        time: float,
        state: str | None = None,
        outcome: str | None = None,
        target: str | None = None,
    ) -> None:
        event = MachineEvent(kind, self.path, time, state, outcome, target)
        node: State | None = self
        while isinstance(node, Container):
            for hook in node._hooks[kind]:
                hook(event)  # an exception here propagates: hooks are never silently dropped
            node = node._parent

    # -- preemption -----------------------------------------------------------------------------
    def request_preempt(self) -> None:
        """Preempt this run and forward the request to the active children."""
        with self._lock:  # forwarding under the lock: a child that finished cannot be re-entered
            if not self._running:  # before the request reaches it, so no request goes stale
                return
            self._preempt.set()
            for child in self._active.values():
                child.request_preempt()
        self.on_preempt()

    def _enter_child(self, label: str) -> State | None:
        """Make ``label`` active unless a preempt is pending; None means: return preempted."""
        child = self._children[label]
        with self._lock:
            if self._preempt.is_set():
                return None
            self._active[label] = child
            child._begin()
        return child

    def _leave_child(self, label: str) -> None:
        with self._lock:
            self._active.pop(label, None)

    def _step(self, label: str, local: UserData) -> str:
        """Run child ``label`` once; ``preempted`` (with its event) if it did not run or was
        preempted. Containers that run children one at a time share this."""
        child = self._enter_child(label)
        if child is None:
            return PREEMPTED
        try:
            outcome = self._run_child(child, local)
        finally:
            self._leave_child(label)
        if outcome == PREEMPTED:
            self._emit("transition", self.clock.now(), label, outcome, PREEMPTED)
        return outcome

    def _run_child(self, child: State, local: UserData) -> str:
        view = StateView(
            local, child.path, child.input_keys, child.output_keys, self._remappings[child.label]
        )
        return child._run(view)

    # -- running --------------------------------------------------------------------------------
    def execute(self, ud: Any = None) -> str:
        """Validate, then run this container as the root, reading and writing ``ud``."""
        self.validate()
        store = UserData() if ud is None else ud
        missing = [k for k in self.input_keys if k not in store]
        if missing:
            raise UserDataError(
                f"{self.path}: userdata lacks input key(s) {missing} that the machine declares"
            )
        return self._run(StateView(store, self.path, self.input_keys, self.output_keys))

    def _body(self, ud: Any) -> str:
        local = UserData()
        for key in self.input_keys:
            if key in ud:
                local[key] = ud[key]
        clock = self.clock
        self._emit("start", clock.now())
        try:
            outcome = self._execute_children(local)
        except BaseException as exc:
            try:
                self._emit("end", clock.now())
            except BaseException as hook_error:  # keep the original error, report both
                exc.add_note(f"an end hook of {self.path!r} also raised: {hook_error!r}")
            raise
        for key in self.output_keys:
            if key in local:
                ud[key] = local[key]
        self._emit("end", clock.now(), outcome=outcome)
        return outcome

    def _execute_children(self, local: UserData) -> str:
        raise NotImplementedError

    # -- validation -------------------------------------------------------------------------------
    def validate(self) -> None:
        """Raise one ValidationError listing every problem in this container and below."""
        if self._validated:
            return
        problems = self.problems()
        if problems:
            raise ValidationError(problems)
        self._validated = True

    def problems(self) -> list[Problem]:
        """Every structural problem here and in nested containers, without raising."""
        found = self._own_problems()
        for label, child in self._children.items():
            declared = set(child.input_keys) | set(child.output_keys)
            for key in self._remappings[label]:
                if key not in declared:
                    found.append(
                        Problem(
                            "undeclared_remapping",
                            child.path,
                            f"remapping of {key!r}, which the state does not declare as an input "
                            f"or output key ({', '.join(sorted(declared)) or 'none declared'})",
                        )
                    )
            if isinstance(child, Container):
                found.extend(child.problems())
        return found

    def _own_problems(self) -> list[Problem]:
        raise NotImplementedError

    def _reads(self, label: str) -> set[str]:
        remap = self._remappings[label]
        return {remap.get(k, k) for k in self._children[label].input_keys}

    def _writes(self, label: str) -> set[str]:
        remap = self._remappings[label]
        return {remap.get(k, k) for k in self._children[label].output_keys}

    def _unwritten_outputs(self) -> list[Problem]:
        written = set(self.input_keys)
        for label in self._children:
            written |= self._writes(label)
        return [
            Problem(
                "unwritten_output",
                self.path,
                f"output key {key!r} is written by no child and is not an input key",
            )
            for key in self.output_keys
            if key not in written
        ]

    # -- introspection ---------------------------------------------------------------------------
    def _active_paths(self) -> list[str]:
        with self._lock:
            active = list(self._active.values())
            running = self._running
        paths = [p for child in active for p in child._active_paths()]
        return paths or ([self.path] if running else [])

    @property
    def active_states(self) -> list[str]:
        """Paths of the leaves running now (several inside a Concurrence)."""
        return self._active_paths()

    @property
    def active_path(self) -> str | None:
        """The path of the running leaf, such as ``TOP/PICK_OBJECT/DESCEND``, or None."""
        paths = self._active_paths()
        return paths[0] if paths else None

    def structure(self) -> dict[str, Any]:
        """The whole tree as plain data (states, transitions, nesting) for viewers and export."""
        return self.describe()

    def describe(self) -> dict[str, Any]:
        data = super().describe()
        data["label"] = self.label
        data["path"] = self.path
        data["children"] = {}
        for label, child in self._children.items():
            entry = child.describe()
            entry["label"] = label
            entry["path"] = child.path
            entry["remapping"] = dict(self._remappings[label])
            data["children"][label] = entry
        return data


__all__ = ["PREEMPTED", "Container"]
