"""The leaf state: a declared contract (outcomes, input and output keys) and a lifecycle.

Lifecycle per entry: ``on_enter(ud)``, ``execute(ud) -> outcome``, ``on_exit(ud, outcome)``.
``on_exit`` runs exactly once per entry, also when the state is preempted or raises (then
``outcome`` is None). ``preempted`` is an implicit outcome of every state: preemption is one
protocol through the whole hierarchy, not an edge users must remember to draw.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from top_app.engine.clock import Clock, SystemClock
from top_app.engine.errors import InvalidOutcomeError

if TYPE_CHECKING:
    from top_app.engine.container import Container

PREEMPTED = "preempted"
_DEFAULT_CLOCK = SystemClock()


def _names(kind: str, values: Iterable[str]) -> tuple[str, ...]:
    values = tuple(values) if not isinstance(values, str) else (values,)
    for v in values:
        if not isinstance(v, str) or not v or "/" in v:
            raise ValueError(f"{kind} must be non-empty strings without '/', got {v!r}")
    if len(set(values)) != len(values):
        raise ValueError(f"{kind} has duplicates: {values}")
    return values


class State:
    """Subclass and override :meth:`execute` (and, if useful, ``on_enter`` and ``on_exit``)."""

    def __init__(
        self,
        outcomes: Iterable[str],
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
    ) -> None:
        declared = _names("outcomes", outcomes)
        if not declared:
            raise ValueError(f"{type(self).__name__} needs at least one outcome")
        self._outcomes = declared if PREEMPTED in declared else (*declared, PREEMPTED)
        self._input_keys = _names("input_keys", input_keys)
        self._output_keys = _names("output_keys", output_keys)
        self._preempt = threading.Event()
        self._lock = threading.Lock()
        self._running = False
        self._clock: Clock | None = None
        self._parent: Container | None = None
        self._label: str = type(self).__name__.upper()

    # -- the contract ---------------------------------------------------------------------
    @property
    def outcomes(self) -> tuple[str, ...]:
        """Declared outcomes plus the implicit ``preempted``."""
        return self._outcomes

    @property
    def input_keys(self) -> tuple[str, ...]:
        return self._input_keys

    @property
    def output_keys(self) -> tuple[str, ...]:
        return self._output_keys

    # -- overridable lifecycle ------------------------------------------------------------
    def on_enter(self, ud: Any) -> None:
        """Called once per entry, before :meth:`execute`."""

    def execute(self, ud: Any) -> str:
        """Do the work and return one of the declared outcomes."""
        raise NotImplementedError(f"{type(self).__name__}.execute is not implemented")

    def on_exit(self, ud: Any, outcome: str | None) -> None:
        """Called exactly once per entry; ``outcome`` is None when the state raised."""

    def on_preempt(self) -> None:
        """Called in the requesting thread on every preempt request (cancel a worker here)."""

    # -- preemption -------------------------------------------------------------------------
    def request_preempt(self) -> None:
        """Ask the running state to stop soon. Safe from any thread, any number of times.

        A request reaches only a run in progress: a state that is not running ignores it, so no
        stale request can preempt the next entry before it starts.
        """
        with self._lock:
            if not self._running:
                return
            self._preempt.set()
        self.on_preempt()

    @property
    def preempt_requested(self) -> bool:
        return self._preempt.is_set()

    def wait(self, seconds: float) -> bool:
        """Sleep on the engine clock; return True if a preempt request cut it short."""
        return self.clock.wait(self._preempt, seconds)

    # -- identity and time -------------------------------------------------------------------
    @property
    def label(self) -> str:
        return self._label

    @property
    def path(self) -> str:
        """Slash-separated labels from the root machine, such as ``TOP/PICK_OBJECT``."""
        return self._label if self._parent is None else f"{self._parent.path}/{self._label}"

    @property
    def clock(self) -> Clock:
        """The clock of the nearest ancestor that has one, else the system clock."""
        node: State | None = self
        while node is not None:
            if node._clock is not None:
                return node._clock
            node = node._parent
        return _DEFAULT_CLOCK

    @clock.setter
    def clock(self, clock: Clock) -> None:
        self._clock = clock

    # -- engine internals ---------------------------------------------------------------------
    def _begin(self) -> None:
        """Mark the state running, so preempt requests reach it (idempotent).

        A container calls this under its own lock before it hands control to the child, which
        closes the window in which a forwarded request could find the child not yet running.
        """
        with self._lock:
            self._running = True

    def _end(self) -> None:
        with self._lock:
            self._running = False
            self._preempt.clear()

    def _run(self, ud: Any) -> str:
        """One entry: the lifecycle, outcome check and input-mutation check."""
        self._begin()
        outcome: str | None = None
        try:
            self.on_enter(ud)
            result = self._body(ud)
            if result not in self._outcomes:
                raise InvalidOutcomeError(self.path, result, self._outcomes)
            outcome = result
        finally:
            try:
                self.on_exit(ud, outcome)
            finally:
                self._end()
        check = getattr(ud, "check_inputs", None)
        if check is not None:
            check()
        return outcome

    def _body(self, ud: Any) -> str:
        return self.execute(ud)

    def _active_paths(self) -> list[str]:
        return [self.path]

    def describe(self) -> dict[str, Any]:
        """Plain-data description for introspection and viewers."""
        return {
            "type": type(self).__name__,
            "outcomes": list(self._outcomes),
            "input_keys": list(self._input_keys),
            "output_keys": list(self._output_keys),
        }

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.path} outcomes={list(self._outcomes)}>"
