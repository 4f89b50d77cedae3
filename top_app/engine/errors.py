"""The engine's exceptions. Each names the state (by its path) and the outcome or key at fault."""

from __future__ import annotations

from dataclasses import dataclass


class EngineError(Exception):
    """Base class of every error the engine raises on purpose."""


class InvalidOutcomeError(EngineError):
    """A state returned an outcome it did not declare."""

    def __init__(self, state: str, outcome: object, declared: tuple[str, ...]) -> None:
        self.state = state
        self.outcome = outcome
        self.declared = declared
        super().__init__(
            f"state {state!r} returned outcome {outcome!r}, which it does not declare "
            f"(declared: {', '.join(declared)})"
        )


class UserDataError(EngineError, KeyError):
    """Reading or writing a userdata key that was not declared, or not (yet) written."""

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0]) if self.args else ""


class InputMutationError(UserDataError):
    """A state changed the value of a key it may only read."""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a machine's structure, found by :meth:`StateMachine.validate`."""

    kind: str  # e.g. "unknown_target", "unmapped_outcome", "unwritten_input"
    path: str  # the state or container at fault, such as "TOP/PICK_OBJECT"
    message: str

    def __str__(self) -> str:
        return f"[{self.kind}] {self.path}: {self.message}"


class ValidationError(EngineError):
    """Every structural problem of a machine at once, not only the first."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = list(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{len(self.problems)} problem(s) in the state machine:\n{lines}")
