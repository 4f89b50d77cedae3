"""A state made from a plain function, for small glue steps that need no class."""

from __future__ import annotations

import inspect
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
        self._pass_self = _takes_two(cb)

    def execute(self, ud: Any) -> str:
        return self._cb(ud, self) if self._pass_self else self._cb(ud)

    def describe(self) -> dict[str, Any]:
        data = super().describe()
        data["callback"] = getattr(self._cb, "__qualname__", repr(self._cb))
        return data


def _takes_two(cb: Callable[..., str]) -> bool:
    """Whether ``cb`` accepts a second positional argument (functions, partials, objects)."""
    try:
        params = inspect.signature(cb).parameters.values()
    except (TypeError, ValueError):  # some built-ins have no signature: call with ud only
        return False
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    return len(positional) >= 2 or any(p.kind is p.VAR_POSITIONAL for p in params)


def cb_state(
    outcomes: Iterable[str], input_keys: Iterable[str] = (), output_keys: Iterable[str] = ()
) -> Callable[[Callable[..., str]], CBState]:
    """Decorator form: ``@cb_state(outcomes=["done"])`` turns a function into a CBState."""

    def wrap(fn: Callable[..., str]) -> CBState:
        return CBState(fn, outcomes, input_keys, output_keys)

    return wrap
