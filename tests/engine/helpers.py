"""Small scripted states and runners shared by the engine tests.

Every lifecycle call is appended to a shared ``log`` list as a short string, so a test can
assert the exact sequence: ``"A.enter"``, ``"A.execute"``, ``"A.exit=done"`` (``=None`` when the
entry raised). Nothing here sleeps: states hand-shake with the test through ``threading.Event``.
"""

from __future__ import annotations

import threading
from collections import Counter
from collections.abc import Callable, Iterable
from typing import Any

from top_app.engine import Concurrence, ManualClock, State, StateMachine

LIVENESS_S = 5.0  # generous wall-clock bound: a hang fails the test instead of blocking the run

BLOCK = "<block>"  # script step: wait on the engine clock until preempted, then return preempted


class Scripted(State):
    """Returns the outcomes of ``script`` in order, one per entry (the last one repeats).

    A ``BLOCK`` step waits (``self.wait``) until the state is preempted and returns
    ``"preempted"``; if no preempt comes within ``LIVENESS_S`` it returns the undeclared outcome
    ``"timed_out"``, so a missing preempt fails loudly instead of hanging. ``do(state, ud)`` runs
    at the start of every ``execute``; if it returns a string, that is the outcome.
    """

    def __init__(
        self,
        log: list[str],
        script: Iterable[str] = ("done",),
        outcomes: Iterable[str] | None = None,
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
        do: Callable[[Scripted, Any], str | None] | None = None,
    ) -> None:
        self.script = list(script)
        if outcomes is None:
            outcomes = list(dict.fromkeys(s for s in self.script if s != BLOCK)) or ["done"]
        super().__init__(outcomes, input_keys, output_keys)
        self.log = log
        self.do = do
        self.entries = 0
        self.entered = threading.Event()  # set when execute starts (clear it between runs)
        self.exited = threading.Event()  # set when on_exit has run

    def on_enter(self, ud: Any) -> None:
        self.log.append(f"{self.label}.enter")

    def execute(self, ud: Any) -> str:
        step = self.script[min(self.entries, len(self.script) - 1)]
        self.entries += 1
        self.log.append(f"{self.label}.execute")
        self.entered.set()
        if self.do is not None:
            result = self.do(self, ud)
            if result is not None:
                return result
        if step == BLOCK:
            return "preempted" if self.wait(LIVENESS_S) else "timed_out"
        return step

    def on_exit(self, ud: Any, outcome: str | None) -> None:
        self.log.append(f"{self.label}.exit={outcome}")
        self.exited.set()


class Raiser(State):
    """Raises ``error`` from execute (the frame is called ``explode`` for traceback checks)."""

    def __init__(
        self,
        log: list[str],
        error: BaseException,
        outcomes: Iterable[str] = ("done",),
        wait_for: threading.Event | None = None,
    ) -> None:
        super().__init__(outcomes)
        self.log = log
        self.error = error
        self.wait_for = wait_for

    def on_enter(self, ud: Any) -> None:
        self.log.append(f"{self.label}.enter")

    def execute(self, ud: Any) -> str:
        self.log.append(f"{self.label}.execute")
        if self.wait_for is not None:
            assert self.wait_for.wait(LIVENESS_S), "Raiser: the awaited event never came"
        self.explode()
        return "done"

    def explode(self) -> None:
        raise self.error

    def on_exit(self, ud: Any, outcome: str | None) -> None:
        self.log.append(f"{self.label}.exit={outcome}")


class _Logged:
    """Mixin: log a container's own on_enter / on_exit like a Scripted leaf does."""

    log: list[str]
    label: str

    def on_enter(self, ud: Any) -> None:
        self.log.append(f"{self.label}.enter")

    def on_exit(self, ud: Any, outcome: str | None) -> None:
        self.log.append(f"{self.label}.exit={outcome}")


class LoggedMachine(_Logged, StateMachine):
    def __init__(self, log: list[str], *args: Any, **kwargs: Any) -> None:
        self.log = log
        super().__init__(*args, **kwargs)


class LoggedConcurrence(_Logged, Concurrence):
    def __init__(self, log: list[str], *args: Any, **kwargs: Any) -> None:
        self.log = log
        super().__init__(*args, **kwargs)


class Background:
    """Run ``machine.execute(ud)`` in a thread; :meth:`result` joins (bounded) and returns it."""

    def __init__(self, machine: State, ud: Any = None) -> None:
        self._out: dict[str, Any] = {}
        self.thread = threading.Thread(target=self._run, args=(machine, ud), daemon=True)
        self.thread.start()

    def _run(self, machine: Any, ud: Any) -> None:
        try:
            self._out["result"] = machine.execute(ud)
        except BaseException as exc:
            self._out["error"] = exc

    def result(self, timeout: float = LIVENESS_S) -> str:
        self.thread.join(timeout)
        assert not self.thread.is_alive(), f"the machine did not finish within {timeout} s"
        if "error" in self._out:
            raise self._out["error"]
        return self._out["result"]


class WatchedClock(ManualClock):
    """A ManualClock that tells the test when waiters have fixed their deadlines.

    Each ``wait`` call announces itself while the clock's lock is held, before the waiter parks,
    so once :meth:`wait_for_waiters` returns, any ``advance()`` is measured from the waiters'
    start: no race and no sleeps.
    """

    def __init__(self, start: float = 0.0) -> None:
        super().__init__(start)
        self._announced = threading.Semaphore(0)

    def wait(self, event: threading.Event, timeout: float | None = None) -> bool:
        with self._cond:  # a Condition's lock is re-entrant: super().wait takes it again
            self._announced.release()
            return super().wait(event, timeout)

    def wait_for_waiters(self, n: int = 1) -> None:
        """Block until ``n`` more ``wait`` calls have fixed their deadlines (bounded)."""
        for i in range(n):
            assert self._announced.acquire(timeout=LIVENESS_S), f"only {i} of {n} waiters came"


def wait_for(event: threading.Event, what: str = "event") -> None:
    """Block until ``event`` is set, failing the test (not hanging it) after LIVENESS_S."""
    assert event.wait(LIVENESS_S), f"timed out waiting for {what}"


def lifecycle_counts(log: list[str]) -> tuple[Counter[str], Counter[str]]:
    """(entries per label, exits per label) counted from a log."""
    enters = Counter(e.split(".")[0] for e in log if e.endswith(".enter"))
    exits = Counter(e.split(".")[0] for e in log if ".exit=" in e)
    return enters, exits


def chain(log: list[str], *labels: str, name: str = "TOP", **kwargs: Any) -> StateMachine:
    """``A -done-> B -done-> ... -done-> succeeded`` built from Scripted states."""
    sm = StateMachine(["succeeded"], name=name, **kwargs)
    for i, label in enumerate(labels):
        target = labels[i + 1] if i + 1 < len(labels) else "succeeded"
        sm.add(label, Scripted(log), {"done": target})
    return sm
