"""A state made from a plain function, for small glue steps that need no class."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from top_app.engine.state import State


class CBState(State):
    """``CBState(fn, outcomes=[...])``: ``fn(ud)`` returns the outcome.

    If ``fn`` takes a second parameter it receives the state itself, so it can check
    ``state.preempt_requested`` or ``state.wait(seconds)``.
    """

    def __init__(
        self,
        cb: Callable[..., str],
        outcomes: Iterable[str],
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
    ) -> None:
        super().__init__(outcomes, input_keys, output_keys)
        if not callable(cb):
            raise TypeError(f"CBState needs a callable, got {cb!r}")
        self._cb = cb
        code = getattr(cb, "__code__", None)
        self._pass_self = code is not None and code.co_argcount - (
            1 if hasattr(cb, "__self__") else 0
        ) >= 2

    def execute(self, ud: Any) -> str:
        return self._cb(ud, self) if self._pass_self else self._cb(ud)

    def describe(self) -> dict[str, Any]:
        data = super().describe()
        data["callback"] = getattr(self._cb, "__qualname__", repr(self._cb))
        return data


def cb_state(
    outcomes: Iterable[str], input_keys: Iterable[str] = (), output_keys: Iterable[str] = ()
) -> Callable[[Callable[..., str]], CBState]:
    """Decorator form: ``@cb_state(outcomes=["done"])`` turns a function into a CBState."""

    def wrap(fn: Callable[..., str]) -> CBState:
        return CBState(fn, outcomes, input_keys, output_keys)

    return wrap
